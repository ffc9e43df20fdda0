"""Scenarios, the in-process runner, the demo and the venv launcher."""

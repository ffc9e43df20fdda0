"""Benchmarks: each module here exposes run() -> list of result rows; `make bench` runs them all."""

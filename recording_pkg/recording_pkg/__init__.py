"""MCAP recorder, replay and analysis of simulator runs."""

"""The replay node: a run file republished with its timing and QoS (settings: its parameters)."""

from recording_pkg.replay.settings import REPLAY_PARAMETERS

__all__ = ["REPLAY_PARAMETERS"]

"""The recorder node: topics of the live graph into one run file (settings: its parameters)."""

from recording_pkg.recorder.settings import RECORDER_PARAMETERS, TopicSelection

__all__ = ["RECORDER_PARAMETERS", "TopicSelection"]

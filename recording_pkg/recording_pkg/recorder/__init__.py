"""The recorder node: topics of the live graph into one run file (settings: its parameters)."""

from recording_pkg.recorder.recorder_status import (
    STATUS_TOPIC,
    recorded_counts,
    recorded_selection,
    status_values,
)
from recording_pkg.recorder.settings import RECORDER_PARAMETERS, TopicSelection

__all__ = [
    "RECORDER_PARAMETERS",
    "STATUS_TOPIC",
    "TopicSelection",
    "recorded_counts",
    "recorded_selection",
    "status_values",
]

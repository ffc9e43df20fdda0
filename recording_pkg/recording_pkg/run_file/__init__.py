"""The run file: MCAP written and read by the mcap library, in rosbag2's layout.

writer (RunWriter), reader (open_run, iter_messages), columns (load_topics: numpy
arrays by field path), recovery (`recover` a file cut short; the command's module,
not imported here so that `python -m` runs it cleanly), rosbag2_layout (what
rosbag2's MCAP storage adds: QoS metadata, the rosbag2 record), message_types
(definitions, hashes and CDR from rosbags' typestore), tf_synthesis (/tf from the
state), run_metadata (the run's parameters and versions), synthetic_run (closed-form
runs for checks and benchmarks).
"""

from recording_pkg.run_file.columns import load_topics
from recording_pkg.run_file.reader import RunFile, RunFileError, iter_messages, open_run
from recording_pkg.run_file.writer import RunWriteError, RunWriter

__all__ = [
    "RunFile",
    "RunFileError",
    "RunWriteError",
    "RunWriter",
    "iter_messages",
    "load_topics",
    "open_run",
]

"""Recording, replay and analysis of simulator runs, one MCAP file per run.

- `run_file`: the file itself, through the mcap library and rosbags' typestore
  (writer, reader, columnar arrays, recovery, rosbag2's layout, /tf synthesis);
- `recorder`, `replay`: the nodes;
- `analysis`: metrics and the report (`analyze`).
"""

from recording_pkg.run_file import (
    RunFile,
    RunFileError,
    RunWriteError,
    RunWriter,
    iter_messages,
    load_topics,
    open_run,
)

__all__ = [
    "RunFile",
    "RunFileError",
    "RunWriteError",
    "RunWriter",
    "iter_messages",
    "load_topics",
    "open_run",
]

"""analyze shows its progress on a terminal and stays quiet in a pipe."""

import os
import pty
import subprocess
import sys
from pathlib import Path

LEGACY = Path(__file__).parent / "fixtures" / "legacy_writer_run.mcap"


def _argv(tmp_path):
    return [
        sys.executable,
        "-m",
        "recording_pkg.analysis.command",
        str(LEGACY),
        str(LEGACY),
        "--labels",
        "a",
        "b",
        "-o",
        str(tmp_path / "report"),
    ]


def test_progress_on_a_terminal(tmp_path):
    leader, follower = pty.openpty()
    process = subprocess.Popen(_argv(tmp_path), stdout=subprocess.DEVNULL, stderr=follower)
    os.close(follower)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # EIO: the process has closed the terminal
            break
        if not chunk:
            break
        seen += chunk
    os.close(leader)
    assert process.wait(timeout=300) == 0
    assert b"analyze: reading run 2/2" in seen and b"read 2 run(s)" in seen


def test_quiet_in_a_pipe(tmp_path):
    result = subprocess.run(_argv(tmp_path), capture_output=True, timeout=300)
    assert result.returncode == 0
    assert b"reading run" not in result.stderr and b"\r" not in result.stderr

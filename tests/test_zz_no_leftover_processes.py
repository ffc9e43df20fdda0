"""Runs last (file order): nothing this test run started is still alive."""

import os
from pathlib import Path

from conftest import RUN_TOKEN, started_pids


def _processes_with_token():
    me = os.getpid()
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == me:
            continue
        try:
            environ = (entry / "environ").read_bytes().split(b"\0")
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if f"SHIPSIM_TEST_RUN={RUN_TOKEN}".encode() in environ:
            found.append((int(entry.name), cmdline))
    return found


def test_no_process_group_started_by_this_run_survives():
    alive = []
    for pgid in started_pids():
        try:
            os.killpg(pgid, 0)
            alive.append(pgid)
        except ProcessLookupError:
            pass
    assert alive == []


def test_no_process_inherited_this_runs_token():
    assert _processes_with_token() == []

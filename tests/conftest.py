"""Test isolation shared by every test (issue: workspace, point 7).

- The whole run gets its own ROS_DOMAIN_ID (unless ROS_DOMAIN_ID is already set) and
  stays on loopback, so parallel runs on one machine do not hear each other.
- The working tree's packages come first on sys.path and on the PYTHONPATH of spawned
  nodes, so tests exercise the sources; the installed launchers are tested separately.
- `spawn` starts a process in its own process group and kills the group at teardown.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = [
    "shipsim_common",
    "ship_motion_pkg",
    "arm_dynamics_pkg",
    "controllers_pkg",
    "recording_pkg",
    "bringup_scripts",
]
SOURCE_ROOTS = [str(ROOT / p) for p in PACKAGES]
MSS_DATA = ROOT.parent / "shared" / "data" / "mss"

sys.path[:0] = SOURCE_ROOTS
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["PYTHONPATH"] = os.pathsep.join(
    SOURCE_ROOTS + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
)
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
os.environ["PYTHONUNBUFFERED"] = "1"
# Every process this run starts inherits the token, so a test can find leftovers.
RUN_TOKEN = os.environ.setdefault("SHIPSIM_TEST_RUN", f"{os.getpid()}-{time.time_ns()}")

_started = []


class Spawned:
    """A process started by `spawn`: its Popen and where its output goes."""

    def __init__(self, popen, log_path):
        self.popen = popen
        self.log_path = log_path

    def output(self):
        return Path(self.log_path).read_text(errors="replace")

    def wait(self, timeout):
        return self.popen.wait(timeout=timeout)

    def stop(self, sig=signal.SIGINT, timeout=10.0):
        """Signal the group; escalate to SIGKILL after `timeout`; return the status."""
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
                return self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.popen.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        return self.popen.wait()


@pytest.fixture
def spawn(tmp_path):
    """spawn(argv, name=...) -> Spawned, in a new process group, killed at teardown."""
    mine = []

    def start(argv, name="proc", env=None, cwd=None):
        log_path = tmp_path / f"{name}-{len(mine)}.log"
        log = open(log_path, "wb")
        popen = subprocess.Popen(
            [str(a) for a in argv],
            stdout=log,
            stderr=subprocess.STDOUT,
            cwd=cwd,
            env={**os.environ, **(env or {})},
            start_new_session=True,
        )
        proc = Spawned(popen, log_path)
        mine.append(proc)
        _started.append(popen.pid)
        return proc

    yield start
    for proc in mine:
        if proc.popen.poll() is None:
            try:
                os.killpg(proc.popen.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.popen.wait()


@pytest.fixture
def ros_node():
    """(node, executor) in a context of this test's own: a probe for the nodes it starts."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("test_probe", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def python_module(module, *args):
    """argv that runs `python -m module args` with the test interpreter."""
    return [sys.executable, "-m", module, *args]


def wait_for(predicate, timeout, interval=0.05):
    """Poll `predicate` until true or `timeout` s; return its last value."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(interval)


def started_pids():
    """Process-group leaders every `spawn` of this run has started."""
    return list(_started)

"""Test isolation shared by every test, and what the test tree shares.

- The whole run gets its own ROS_DOMAIN_ID (unless ROS_DOMAIN_ID is already set) and
  stays on loopback, so parallel runs on one machine do not hear each other.
- The working tree's packages come first on sys.path and on the PYTHONPATH of spawned
  nodes, so tests exercise the sources; the installed launchers are tested separately.
- `spawn` starts a process in its own process group and kills the group at teardown;
  at the end of the session nothing this run started may still be alive.
- Tests are grouped by package (tests/ship_motion, arm_dynamics, controllers, recording,
  bringup, common); helpers shared between them
  (arm_deck_samples, ros_graph, workspace_layout) sit here beside this file, which
  puts this folder on sys.path.
- Markers: `graph` for a test that starts processes (set here for every test that uses
  `spawn` or calls subprocess), `slow` for a long one; `make test-fast` leaves both out.
- Fixture data from outside the repository: the MSS vessel files (`MSS_DATA`, the
  `shared/data/mss` folder beside the repository) and the offline stock `ros2` command
  (`shared/vendor/ros2-cli-kit`, tests/bringup/bringup_helpers.KIT); the tests that use
  them skip, saying why, when they are absent.
"""

import inspect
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
# Property tests (hypothesis): a bounded number of examples, no per-example deadline (a
# loaded machine), derandomized so every run tries the same examples (HYPOTHESIS_PROFILE
# =explore for a random search of more).
try:
    from hypothesis import settings as _hypothesis_settings

    _hypothesis_settings.register_profile(
        "shipsim", max_examples=60, deadline=None, derandomize=True, database=None
    )
    _hypothesis_settings.register_profile("explore", max_examples=2000, deadline=None)
    _hypothesis_settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "shipsim"))
except ImportError:  # hypothesis is a pinned test dependency; without it those tests fail to import
    pass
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


def streamed_counts(path):
    """/counter values the library's non-seeking reader gets before the first unreadable byte."""
    values = []
    from mcap.reader import NonSeekingReader

    with open(path, "rb") as handle:
        try:
            for _, channel, message in NonSeekingReader(handle).iter_messages(log_time_order=False):
                if channel.topic == "/counter":
                    values.append(int.from_bytes(message.data[4:8], "little"))
        except Exception:  # the cut: whatever the library raises on the open chunk's partial bytes
            pass
    return values


# --- markers and the end of the session -------------------------------------------------
# `graph` (a test that starts processes) and `slow` are registered in pytest.ini, which
# runs with --strict-markers; `make test-fast` leaves both out. A test that uses `spawn`
# or calls subprocess itself is a graph test whether or not its file marks it (the
# recording tests are not marked by hand yet).


def _starts_processes(item):
    if "spawn" in getattr(item, "fixturenames", ()):
        return True
    try:
        return "subprocess." in inspect.getsource(item.function)
    except (AttributeError, OSError, TypeError):
        return False


def pytest_collection_modifyitems(config, items):
    for item in items:
        if _starts_processes(item):
            item.add_marker(pytest.mark.graph)


def _processes_with_token():
    """(pid, command line) of every live process that inherited this run's token."""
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


def _surviving_groups():
    alive = []
    for pgid in started_pids():
        try:
            os.killpg(pgid, 0)
            alive.append(pgid)
        except ProcessLookupError:
            pass
    return alive


def pytest_sessionfinish(session, exitstatus):
    """Nothing this run started may outlive it: every `spawn` group is killed at its
    test's teardown, so a survivor is a leak, and the run fails naming it."""
    # A group killed at teardown may take a moment to be gone from /proc.
    if wait_for(lambda: not _surviving_groups() and not _processes_with_token(), timeout=5.0):
        return
    groups, processes = _surviving_groups(), _processes_with_token()
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(
            f"processes this test run started are still alive: groups {groups}, {processes}", red=True
        )
    session.exitstatus = pytest.ExitCode.TESTS_FAILED

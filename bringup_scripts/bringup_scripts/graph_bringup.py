"""Background bringup: every node its own process and process group, a log file per node.

The processes are started through `lib/<pkg>/<exe>` exactly as `ros2 run` would start
them, each with `--ros-args --params-file <scenario>`, so a run through this module is a
run through the real node graph.
"""

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from bringup_scripts.run_command import ament_environment, find_executable


@dataclass
class NodeProcess:
    name: str
    popen: subprocess.Popen
    log_path: Path


@dataclass
class GraphProcesses:
    """The started nodes; `stop()` ends them all (SIGINT, then SIGKILL after a grace)."""

    log_dir: Path
    nodes: list = field(default_factory=list)

    def start(self, package, executable, name, params_file=None, extra_ros_args=(), arguments=()):
        env = ament_environment(os.environ)
        env["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), env.get("PATH", "")])
        env["PYTHONUNBUFFERED"] = "1"
        path = find_executable(package, executable, env)
        ros_args = ["--ros-args", "-r", f"__node:={name}"]
        if params_file is not None:
            ros_args += ["--params-file", str(params_file)]
        ros_args += list(extra_ros_args)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log_path = self.log_dir / f"{name}.log"
        with open(log_path, "wb") as log:
            popen = subprocess.Popen(
                [path, *arguments, *ros_args],
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                start_new_session=True,
            )
        self.nodes.append(NodeProcess(name, popen, log_path))
        return self.nodes[-1]

    def dead(self):
        """Nodes that have exited, as (name, status, last lines of the log)."""
        return [
            (n.name, n.popen.returncode, _tail(n.log_path)) for n in self.nodes if n.popen.poll() is not None
        ]

    def wait_for_exit(self, name, timeout):
        """Wait up to `timeout` s for the node `name` to exit on its own; its status, or
        None while it still runs."""
        node = next(node for node in self.nodes if node.name == name)
        try:
            return node.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, grace=10.0, last=(), drained=None):
        """SIGINT every group, wait up to `grace` s, SIGKILL the rest; return {name: status}.

        The nodes named in `last` (a recorder) are stopped after the others, once
        `drained()` returns (it waits for them to have taken in what was sent).
        """
        first = [node for node in self.nodes if node.name not in last]
        _stop(first, grace)
        if drained is not None:
            drained()
        _stop([node for node in self.nodes if node.name in last], grace)
        return {node.name: node.popen.returncode for node in self.nodes}


def _stop(nodes, grace):
    for node in nodes:
        _signal_group(node.popen, signal.SIGINT)
    deadline = time.monotonic() + grace
    for node in nodes:
        try:
            node.popen.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            _signal_group(node.popen, signal.SIGKILL)
            node.popen.wait()


def _signal_group(popen, sig):
    if popen.poll() is None:
        try:
            os.killpg(popen.pid, sig)
        except ProcessLookupError:
            pass


def _tail(path, lines=5):
    try:
        return "\n".join(Path(path).read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return ""


RECORDER_QUIET = 2.5  # [s] wall the recording must not grow before the recorder is stopped


def wait_until_unchanged(path, quiet=RECORDER_QUIET, limit=30.0):
    """Return once `path` has not grown for `quiet` s wall, or after `limit` s (the recorder
    closes a chunk at least every chunk_period, 1 s, while messages come: a still file
    means it has written what it was sent)."""
    deadline = time.monotonic() + limit
    size, since = -1, time.monotonic()
    while time.monotonic() < deadline:
        now_size = path.stat().st_size if path.exists() else 0
        if now_size != size:
            size, since = now_size, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return
        time.sleep(0.1)

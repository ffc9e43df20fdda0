"""Recorder faults: SIGKILL, existing output, unwritable folder, full disk, bad parameters."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest
import rclpy
from conftest import python_module, streamed_counts, wait_for
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rosbags.rosbag2 import Reader as RosbagsReader
from shipsim_common.qos import STATE
from std_msgs.msg import UInt32

from recording_pkg.run_file.recovery import recover
from recording_pkg.run_file.reader import iter_messages, open_run

RATE = 200.0


class Counter:
    """A publisher of consecutive numbers on /counter (in this process), counting what it sent.

    New for each test: a reliable reader that joins a writer which has already published
    gets its first samples only after the writer's next heartbeat, which a short test
    would not wait for.
    """

    def __init__(self, context):
        self.node = rclpy.create_node("counter", context=context)
        self.publisher = self.node.create_publisher(UInt32, "/counter", STATE)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        threading.Thread(target=self.executor.spin, daemon=True).start()
        self.sent = 0

    def wait_subscribed(self, process, timeout=15.0):
        """Until the recorder named after `process` subscribes (a killed one lingers in the graph)."""

        def subscribed():
            names = {i.node_name for i in self.node.get_subscriptions_info_by_topic("/counter")}
            return process.popen.poll() is not None or process.node_name in names

        return wait_for(subscribed, timeout) and process.popen.poll() is None

    def publish_for(self, seconds, until=None):
        """Publish at RATE for `seconds` or until `until()`; return the wall time of each message."""
        start, times = time.monotonic(), []
        while time.monotonic() - start < seconds and not (until and until()):
            self.publisher.publish(UInt32(data=self.sent))
            self.sent += 1
            times.append(time.monotonic())
            time.sleep(max(0.0, start + len(times) / RATE - time.monotonic()))
        return times

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture
def counter():
    context = Context()
    rclpy.init(context=context)
    made = Counter(context)
    yield made
    made.close()
    rclpy.shutdown(context=context)


@pytest.fixture
def counter_elsewhere():
    """A Counter on a DDS domain of its own: a participant killed there (SIGKILL) lingers in
    the graph until its lease ends and slows delivery to readers that join after it, which
    must not reach other tests of the run."""
    domain = (int(os.environ["ROS_DOMAIN_ID"]) + 100) % 230
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    made = Counter(context)
    made.domain = domain
    yield made
    made.close()
    rclpy.shutdown(context=context)


def recorded_counts(path):
    return [int.from_bytes(data[4:8], "little") for _, _, _, data in iter_messages(open_run(path))]


_names = iter(range(1000))


def recorder_argv(path, *args):
    """argv of a recorder of /counter with a node name of its own (see Counter.wait_subscribed)."""
    name = f"recorder_{next(_names)}"
    argv = python_module(
        "recording_pkg.recorder.recorder_node",
        "-o",
        path,
        "--topics",
        "/counter",
        "--no-tf",
        *args,
        "--ros-args",
        "-r",
        f"__node:={name}",
    )
    return argv, name


def start(spawn, path, *args, name="recorder", env=None):
    argv, node_name = recorder_argv(path, *args)
    process = spawn(argv, name=name, env=env)
    process.node_name = node_name
    return process


def test_existing_output_refused_unless_overwrite(spawn, counter, tmp_path):
    path = tmp_path / "run.mcap"
    path.write_bytes(b"precious")
    refused = start(spawn, path, name="refused")
    assert refused.wait(30) == 2
    lines = refused.output().strip().splitlines()
    assert (
        lines[-1]
        == f"recorder_node.py: {path} exists; give --overwrite (overwrite=True from Python) to replace it"
    )
    assert path.read_bytes() == b"precious"
    recorder = start(spawn, path, "--overwrite")
    assert counter.wait_subscribed(recorder), recorder.output()
    first = counter.sent
    counter.publish_for(0.3)
    time.sleep(0.5)
    assert recorder.stop(signal.SIGINT) == 0
    assert open_run(path).truncated is None
    assert recorded_counts(path) == list(range(first, counter.sent)), recorder.output()


def unwritable_folder(tmp_path):
    if os.geteuid() != 0:
        folder = tmp_path / "locked"
        folder.mkdir(mode=0o500)
        return folder
    # root may write anywhere on a normal file system; sysfs refuses new files even to root.
    return "/sys"


def test_unwritable_folder_is_a_clear_error(spawn, tmp_path):
    path = os.path.join(unwritable_folder(tmp_path), "run.mcap")
    process = start(spawn, path)
    assert process.wait(30) == 2
    assert (
        process.output().strip().splitlines()[-1]
        == f"recorder_node.py: cannot create {path}: Permission denied"
    )


def test_full_disk_stops_with_one_line_and_keeps_the_chunks(spawn, counter, tmp_path):
    """RLIMIT_FSIZE makes writes past 40 kB fail as a full disk would (EFBIG instead of ENOSPC)."""
    path = tmp_path / "run.mcap"
    launcher = (
        "import resource, runpy, sys; resource.setrlimit(resource.RLIMIT_FSIZE, (40000, 40000)); "
        "sys.argv = sys.argv[1:]; runpy.run_module('recording_pkg.recorder.recorder_node', run_name='__main__')"
    )
    argv, name = recorder_argv(path, "--chunk-size", "4096", "--compression", "none")
    recorder = spawn([sys.executable, "-c", launcher, "recorder", *argv[3:]], name="recorder")
    recorder.node_name = name
    assert counter.wait_subscribed(recorder), recorder.output()
    first = counter.sent
    counter.publish_for(20.0, until=lambda: recorder.popen.poll() is not None)
    assert recorder.wait(15) == 1, recorder.output()
    last = recorder.output().strip().splitlines()[-1]
    assert (
        last.startswith(f"recorder: cannot write {path}: File too large; the file keeps ")
        and "chunks" in last
    ), recorder.output()
    values = recorded_counts(path)
    assert len(values) > 100 and values == list(range(first, first + len(values)))


@pytest.mark.parametrize(
    "args, message",
    [
        (["--chunk-size", "10"], "parameter 'chunk_size': 10 outside the allowed range"),
        (["--regex", "[unclosed"], "parameter 'regex': '[unclosed' is not a regular expression"),
        (["--compression", "gzip"], "argument --compression: invalid choice: 'gzip'"),
    ],
)
def test_bad_settings_are_refused_with_one_line(tmp_path, args, message):
    result = subprocess.run(
        recorder_argv(tmp_path / "run.mcap", *args)[0], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2
    assert message in result.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "run.mcap").exists()


def test_missing_output_and_help(tmp_path):
    result = subprocess.run(
        python_module("recording_pkg.recorder.recorder_node"), capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2 and "parameter 'output': required" in result.stderr
    result = subprocess.run(
        python_module("recording_pkg.recorder.recorder_node", "--help"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0 and "--overwrite" in result.stdout and "--ros-args" in result.stdout


def test_sigkill_keeps_every_closed_chunk(spawn, counter_elsewhere, tmp_path):
    counter = counter_elsewhere
    path = tmp_path / "run.mcap"
    # chunk_period 0.2 s: a chunk closes at least every 0.2 s (plus its 0.1 s check).
    recorder = start(
        spawn,
        path,
        "--chunk-size",
        "4096",
        "--chunk-period",
        "0.2",
        env={"ROS_DOMAIN_ID": str(counter.domain)},
    )
    assert counter.wait_subscribed(recorder), recorder.output()
    first = counter.sent
    times = counter.publish_for(2.0)
    os.killpg(recorder.popen.pid, signal.SIGKILL)
    recorder.popen.wait()
    killed_at = time.monotonic()
    run = open_run(path)
    assert run.truncated and str(path) in run.truncated
    values = recorded_counts(path)
    assert values == list(range(first, first + len(values)))  # nothing lost before the cut
    # Everything published more than one second before the kill was in a closed chunk
    # (the bound is chunk_period + its check; one second leaves room for a loaded machine).
    assert len(values) >= sum(1 for t in times if t < killed_at - 1.0) > 0
    # The library's own non-seeking reader gets every closed chunk too.
    assert streamed_counts(path) == values
    fixed = tmp_path / "recovered.mcap"
    copied = recover(path, fixed)
    with RosbagsReader(fixed) as bag:
        assert bag.message_count == len(values) == copied["/counter"]

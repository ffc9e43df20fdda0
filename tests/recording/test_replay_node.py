"""The replay node: what it publishes, when, with which QoS; /clock; bad files."""

import signal
import subprocess
import sys
import threading
import time

import pytest
import rclpy
from conftest import python_module, wait_for
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from shipsim_common.qos import CLOCK, SHIP_MOTION, STATE
from shipsim_common.stamps import ns_to_time
from std_msgs.msg import UInt32

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.replay.settings import window
from recording_pkg.run_file.reader import iter_messages, open_run
from recording_pkg.run_file.writer import RunWriter

# These tests wait on DDS discovery between processes, which a loaded 2-core machine
# can delay past any fixed wait; a rerun (same assertions) separates that from a bug.
pytestmark = pytest.mark.flaky(reruns=2)

STEP_NS = 10_000_000  # the file's messages are 10 ms apart in log time
DELAY = "2.5"  # s for discovery before the first message (generous: 2 loaded cores)


def counter_cdr(k):
    return b"\x00\x01\x00\x00" + k.to_bytes(4, "little")


def odometry_cdr(stamp_ns):
    sec, nanosec = divmod(stamp_ns, 10**9)
    return message_types.serialize(
        message_types.build(
            "nav_msgs/msg/Odometry",
            {"header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "world"}},
        )
    )


def make_run(path, counters=100, odometry=0, chunk_size=1 << 20):
    volatile = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile()])
    latched = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile(durability="transient_local")])
    with RunWriter(path, chunk_size=chunk_size, compression="none") as writer:
        writer.add_topic("/counter", "std_msgs/msg/UInt32", volatile)
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock", volatile)
        if odometry:
            writer.add_topic("/ship/odom", "nav_msgs/msg/Odometry", latched)
        for k in range(max(counters, odometry)):
            log = k * STEP_NS
            writer.write(
                "/clock",
                b"\x00\x01\x00\x00"
                + (log // 10**9).to_bytes(4, "little")
                + (log % 10**9).to_bytes(4, "little"),
                log,
            )
            if k < counters:
                writer.write("/counter", counter_cdr(k), log)
            if k < odometry:
                writer.write("/ship/odom", odometry_cdr(log), log, log)
    return path


@pytest.fixture(scope="module")
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


class Listener:
    """Subscriptions in this process; records (wall time, data) per topic."""

    def __init__(self, name="listener", sim_time=False):
        self.node = rclpy.create_node(name, parameter_overrides=[Parameter("use_sim_time", value=sim_time)])
        self.received = {}
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        threading.Thread(target=self.executor.spin, daemon=True).start()

    def listen(self, topic, message_type, qos):
        def store(data):
            self.received.setdefault(topic, []).append((time.monotonic(), data))

        return self.node.create_subscription(message_type, topic, store, qos, raw=True)

    def values(self, topic):
        return [int.from_bytes(d[4:8], "little") for _, d in self.received.get(topic, [])]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture
def listener(ros):
    made = Listener()
    yield made
    made.close()


def replay(spawn, path, *args):
    return spawn(
        python_module("recording_pkg.replay.replay_node", path, "--delay", DELAY, *args), name="replay"
    )


def test_republishes_the_recorded_bytes_with_their_timing(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap")
    listener.listen("/counter", UInt32, STATE)
    process = replay(spawn, path)
    assert process.wait(30) == 0, process.output()
    assert wait_for(lambda: len(listener.values("/counter")) == 100, 5), process.output()
    received = listener.received["/counter"]
    assert [d for _, d in received] == [counter_cdr(k) for k in range(100)]
    # 99 gaps of 10 ms: paced, not dumped (the lower bound only; upper bounds are for benchmarks).
    assert received[-1][0] - received[0][0] >= 0.8 * 0.99
    assert "replay: published /counter 100, /clock 100" in process.output()


def test_window_and_topic_selection(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap")
    listener.listen("/counter", UInt32, STATE)
    listener.listen("/clock", Clock, CLOCK)
    process = replay(
        spawn, path, "--start-offset", "0.5", "--duration", "0.2", "--exclude", "/clock", "--rate", "2"
    )
    assert process.wait(30) == 0, process.output()
    wait_for(lambda: listener.values("/counter") == list(range(50, 70)), 2.0)
    assert listener.values("/counter") == list(range(50, 70)) and "/clock" not in listener.received


def test_transient_local_history_reaches_a_late_subscriber(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap", counters=0, odometry=400)  # 4 s of ship motion
    process = replay(spawn, path, "--topics", "/ship/odom", "--loop")
    time.sleep(float(DELAY) + 1.5)  # 1.5 s of it already published
    joined = time.monotonic()
    listener.listen("/ship/odom", Odometry, SHIP_MOTION)
    assert wait_for(lambda: len(listener.received.get("/ship/odom", [])) > 150, 5), process.output()
    stamps = [message_types.stamp_ns(d) for t, d in listener.received["/ship/odom"] if t < joined + 1.0]
    assert stamps[0] == 0  # published before this subscription existed
    assert stamps == sorted(stamps)
    assert process.stop(signal.SIGINT) == 0


def test_clock_from_the_log_drives_a_sim_time_node(spawn, ros, tmp_path):
    path = make_run(tmp_path / "run.mcap")
    follower = Listener("sim_time_follower", sim_time=True)
    try:
        process = replay(spawn, path, "--clock", "50")
        assert process.wait(30) == 0, process.output()
        # The last /clock is the end of the window: the last message's log time.
        assert wait_for(lambda: follower.node.get_clock().now().nanoseconds == 99 * STEP_NS, 5), (
            follower.node.get_clock().now()
        )
    finally:
        follower.close()


def test_follow_clock_paces_by_the_live_clock(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap")
    listener.listen("/counter", UInt32, STATE)
    clock = listener.node.create_publisher(Clock, "/clock", CLOCK)
    process = replay(spawn, path, "--follow-clock", "--topics", "/counter")
    assert wait_for(lambda: listener.node.count_subscribers("/clock") > 0, 15), process.output()
    time.sleep(float(DELAY))
    clock.publish(Clock(clock=ns_to_time(30 * STEP_NS)))
    assert wait_for(lambda: len(listener.values("/counter")) == 31, 5)
    time.sleep(0.3)
    assert listener.values("/counter") == list(range(31))  # nothing logged after the live clock
    clock.publish(Clock(clock=ns_to_time(10**9)))
    assert process.wait(30) == 0 and wait_for(lambda: listener.values("/counter") == list(range(100)), 5)


def test_truncated_file_replays_what_it_holds(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap", chunk_size=600)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    held = [
        int.from_bytes(d[4:8], "little")
        for c, _, _, d in iter_messages(open_run(cut))
        if c.topic == "/counter"
    ]
    listener.listen("/counter", UInt32, STATE)
    process = replay(spawn, cut, "--rate", "4")
    assert process.wait(30) == 0, process.output()
    assert f"{cut}: truncated at byte" in process.output()
    assert wait_for(lambda: listener.values("/counter") == held, 5) and 0 < len(held) < 100


@pytest.mark.parametrize(
    "content, message",
    [(b"", "empty file, not an MCAP run"), (b"not a run at all", "not an MCAP file"), (None, "no such file")],
)
def test_unusable_file_is_one_line_naming_it(tmp_path, content, message):
    path = tmp_path / "bad.mcap"
    if content is not None:
        path.write_bytes(content)
    result = subprocess.run(
        python_module("recording_pkg.replay.replay_node", path), capture_output=True, text=True, timeout=60
    )
    last = result.stderr.strip().splitlines()[-1]
    assert result.returncode == 2 and last.startswith(f"replay_node.py: {path}: ") and message in last


@pytest.mark.parametrize(
    "args, message",
    [
        (["--clock", "--follow-clock"], "parameter 'clock': cannot publish /clock while following"),
        (["--rate", "0"], "parameter 'rate': 0.0 outside the allowed range"),
        (["--topics", "/nope"], "parameter 'topics': /nope not in the file"),
    ],
)
def test_bad_settings_are_refused_with_one_line(tmp_path, args, message):
    path = make_run(tmp_path / "run.mcap", counters=3)
    result = subprocess.run(
        python_module("recording_pkg.replay.replay_node", path, *args),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2 and message in result.stderr.strip().splitlines()[-1]


def test_reliable_transient_qos_comes_from_the_file(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap", counters=0, odometry=5)
    process = replay(spawn, path, "--topics", "/ship/odom", "--loop")
    try:
        assert wait_for(lambda: listener.node.get_publishers_info_by_topic("/ship/odom"), 15), (
            process.output()
        )
        qos = listener.node.get_publishers_info_by_topic("/ship/odom")[0].qos_profile
        assert (
            qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
            and qos.reliability == ReliabilityPolicy.RELIABLE
        )
    finally:
        assert process.stop(signal.SIGINT) == 0


def test_start_offset_past_the_end_is_refused_with_the_file_span(tmp_path):
    path = make_run(tmp_path / "run.mcap")  # 100 messages, log times 0 to 0.99 s
    result = subprocess.run(
        python_module("recording_pkg.replay.replay_node", path, "--start-offset", "5"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    last = result.stderr.strip().splitlines()[-1]
    assert result.returncode == 2 and last.endswith(
        "parameter 'start_offset': 5 s is past the end of the file, whose messages span 0.990 s of log time "
        "(0.000 s to 0.990 s); give at most 0.990"
    ), result.stderr
    assert window(0, 990_000_000, 0.99, 0.0) == (990_000_000, 990_000_001)  # the last message alone: kept


def test_a_failure_while_playing_ends_with_one_line_and_status_1(tmp_path):
    """Whatever stops the worker (here a read error from the disk) reaches the exit status."""
    path = make_run(tmp_path / "run.mcap", counters=3)
    script = (
        "import sys, recording_pkg.replay.replay_node as replay\n"
        "def unreadable(*args, **kwargs):\n"
        "    raise OSError(5, 'Input/output error')\n"
        "replay.iter_messages = unreadable\n"
        f"sys.exit(replay.main(['replay', {str(path)!r}, '--delay', '0']))\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1, result.stderr
    assert (
        result.stderr.strip().splitlines()[-1]
        == f"replay: {path}: replay stopped after 0 messages: OSError: [Errno 5] Input/output error"
    )
    assert "Traceback" not in result.stderr and "Exception in thread" not in result.stderr


def test_a_damaged_message_index_replays_every_message(spawn, listener, tmp_path):
    path = make_run(tmp_path / "run.mcap", chunk_size=600)
    data = bytearray(path.read_bytes())
    run = open_run(path)
    first = run.chunks[0]
    # The chunk's first message index entry (after the record prefix, channel id and byte
    # length): its offset field, as XORed bytes leave it.
    at = min(first.index_offsets.values()) + 9 + 2 + 4 + 8
    data[at : at + 8] = (0xB7F3_0000_0000_1234).to_bytes(8, "little")
    path.write_bytes(bytes(data))
    listener.listen("/counter", UInt32, STATE)
    process = replay(spawn, path, "--rate", "4")
    assert process.wait(30) == 0, process.output()
    # The library's iterator walks each chunk's records: the damaged index costs nothing.
    assert wait_for(lambda: listener.values("/counter") == list(range(100)), 5), process.output()

"""The recorder node against synthetic publishers of the contract topics (this test process).

The recorded file is checked with the `mcap` + `mcap-ros2-support` readers and with
`rosbags` (independent of this package): every message published is there, decoded
equal, with its offered QoS; /tf is compared with closed-form transforms of a two-link
URDF; SIGINT and SIGTERM both finalise the file.
"""

import signal
import threading
import time

import numpy as np
import pytest
import rclpy
from conftest import python_module, wait_for
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from shipsim_common.qos import CLOCK, LATCHED, SHIP_MOTION, STATE
from shipsim_common.stamps import ns_to_time
from std_msgs.msg import String

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
STEP_NS = 5_000_000  # 200 Hz
URDF = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link"/>
  <link name="link1"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="link2"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="1"/></joint>
</robot>
"""
TOPICS = {
    "/clock": (Clock, CLOCK),
    "/joint_states": (JointState, STATE),
    "/arm/tip_pose": (PoseStamped, STATE),
    "/ship/odom": (Odometry, SHIP_MOTION),
    "/arm/active_controller": (String, LATCHED),
    "/robot_description": (String, LATCHED),
    "/diagnostics": (DiagnosticArray, STATE),
}


class GraphStub:
    """Publishers of the contract topics in this process, and what they published."""

    def __init__(self, name="graph_stub", topics=TOPICS):
        self.node = rclpy.create_node(name)
        self.publishers = {t: self.node.create_publisher(cls, t, qos) for t, (cls, qos) in topics.items()}
        self.published = {t: [] for t in topics}
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def publish(self, topic, message):
        self.publishers[topic].publish(message)
        self.published[topic].append(message)

    def wait_subscribed(self, topics, timeout=15.0):
        return wait_for(lambda: all(self.node.count_subscribers(t) > 0 for t in topics), timeout)

    def step(self, k):
        """One 200 Hz step: /clock first, then the state stamped with it."""
        stamp = ns_to_time(k * STEP_NS)
        self.publish("/clock", Clock(clock=stamp))
        state = JointState(
            name=["shoulder", "elbow"],
            position=[0.01 * k, -0.02 * k],
            velocity=[0.1, 0.2],
            effort=[float(k), 1.0],
        )
        state.header.stamp = stamp
        self.publish("/joint_states", state)
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "deck"
        pose.pose.position.x, pose.pose.orientation.w = 1.0 + 1e-3 * k, 1.0
        self.publish("/arm/tip_pose", pose)
        odom = Odometry(child_frame_id="deck")
        odom.header.stamp, odom.header.frame_id = stamp, "world"
        odom.pose.pose.position.z = 0.5 * np.sin(0.01 * k)
        odom.pose.pose.orientation.w = 1.0
        self.publish("/ship/odom", odom)
        if k % 20 == 0:
            diagnostics = DiagnosticArray(
                status=[DiagnosticStatus(level=b"\x01", name="watchdog", message=f"step {k}")]
            )
            diagnostics.header.stamp = stamp
            self.publish("/diagnostics", diagnostics)

    def run(self, steps, period=STEP_NS / 1e9):
        start = time.monotonic()
        for k in range(steps):
            self.step(k)
            delay = start + (k + 1) * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(scope="module")
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


@pytest.fixture
def graph(ros):
    stub = GraphStub()
    yield stub
    stub.close()


def start_recorder(spawn, path, *args, ros_args=("-p", "use_sim_time:=true")):
    return spawn(
        python_module("recording_pkg.recorder.recorder_node", "-o", path, *args, "--ros-args", *ros_args),
        name="recorder",
    )


def record(spawn, graph, path, steps, stop=signal.SIGINT, *args):
    recorder = start_recorder(spawn, path, *args)
    graph.publish("/robot_description", String(data=URDF))
    graph.publish("/arm/active_controller", String(data="pd"))
    assert graph.wait_subscribed(TOPICS), recorder.output()
    graph.run(steps)
    graph.publish("/arm/active_controller", String(data="rlc"))
    time.sleep(0.5)
    assert recorder.stop(stop, timeout=15) == 0, recorder.output()
    return recorder


def decoded_messages(path):
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages = {}
        for _schema, channel, message, ros_message in reader.iter_decoded_messages():
            messages.setdefault(channel.topic, []).append((message, ros_message))
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    return summary, messages, metadata


def test_the_recorder_reports_what_it_wrote_on_its_status_and_does_not_record_it(spawn, graph, tmp_path):
    from recording_pkg.recorder import recorded_counts

    statuses = []
    graph.node.create_subscription(DiagnosticArray, "/recorder/status", statuses.append, LATCHED)
    path = tmp_path / "run.mcap"
    recorder = start_recorder(spawn, path)
    assert graph.wait_subscribed(["/joint_states", "/clock"]), recorder.output()
    graph.run(50)

    def written():
        last = statuses[-1].status[0] if statuses else None
        return {} if last is None else recorded_counts((kv.key, kv.value) for kv in last.values)

    assert wait_for(lambda: written().get("/joint_states") == 50, 10), (written(), recorder.output())
    status = statuses[-1].status[0]
    assert status.name == "recorder" and status.message == f"recording into {path}", status
    assert written()["/clock"] == 50 and "/recorder/status" not in written()
    assert recorder.stop(signal.SIGINT, timeout=15) == 0, recorder.output()
    _, messages, _ = decoded_messages(path)
    assert len(messages["/joint_states"]) == 50 and "/recorder/status" not in messages


def test_recording_is_complete_and_read_by_mcap_and_rosbags(spawn, graph, tmp_path):
    path = tmp_path / "run.mcap"
    steps = 600  # 3 s at 200 Hz, four state topics
    recorder = record(spawn, graph, path, steps)
    summary, messages, metadata = decoded_messages(path)
    assert summary is not None and summary.statistics.message_count > 4 * steps
    published = graph.published
    for topic in (
        "/clock",
        "/joint_states",
        "/arm/tip_pose",
        "/ship/odom",
        "/diagnostics",
        "/arm/active_controller",
    ):
        assert len(messages[topic]) == len(published[topic]), (topic, recorder.output())
    assert [list(m.position) for _, m in messages["/joint_states"]] == [
        list(p.position) for p in published["/joint_states"]
    ]
    assert [m.pose.position.x for _, m in messages["/arm/tip_pose"]] == [
        p.pose.position.x for p in published["/arm/tip_pose"]
    ]
    assert [m.pose.pose.position.z for _, m in messages["/ship/odom"]] == [
        p.pose.pose.position.z for p in published["/ship/odom"]
    ]
    assert [m.status[0].message for _, m in messages["/diagnostics"]] == [
        p.status[0].message for p in published["/diagnostics"]
    ]
    assert [m.data for _, m in messages["/arm/active_controller"]] == ["pd", "rlc"]
    assert messages["/robot_description"][0][1].data == URDF
    # publish time = header stamp; log time = the recorder's latest /clock when it arrived.
    for record_, ros_message in messages["/joint_states"]:
        stamp = ros_message.header.stamp.sec * 10**9 + ros_message.header.stamp.nanosec
        assert record_.publish_time == stamp
        assert abs(record_.log_time - stamp) <= 10 * STEP_NS
    clock_logs = [r.log_time for r, _ in messages["/clock"]]
    assert clock_logs == [c.clock.sec * 10**9 + c.clock.nanosec for c in published["/clock"]]
    channels = {c.topic: c for c in summary.channels.values()}
    assert "durability: transient_local" in channels["/ship/odom"].metadata["offered_qos_profiles"]
    assert channels["/ship/odom"].metadata["topic_type_hash"] == TYPESTORE.hash_rihs01(
        "nav_msgs/msg/Odometry"
    )
    run = metadata["shipsim_run"]
    assert str(path) in run["command_line"] and run["package_versions"]
    assert "rosbag2" in metadata
    with RosbagsReader(path) as bag:
        connections = {c.topic: c for c in bag.connections}
        assert connections["/ship/odom"].ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"
        assert connections["/joint_states"].ext.offered_qos_profiles[0].durability.name == "VOLATILE"
        assert (
            connections["/arm/active_controller"].ext.offered_qos_profiles[0].reliability.name == "RELIABLE"
        )
        counts = {}
        for connection, _, raw in bag.messages():
            TYPESTORE.deserialize_cdr(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    assert counts["/joint_states"] == steps and counts["/tf"] == len(messages["/tf"])
    # rosbags' high-level reader decodes every message too, as published.
    with AnyReader([path]) as any_reader:
        decoded = {}
        for connection, _, raw in any_reader.messages():
            decoded.setdefault(connection.topic, []).append(any_reader.deserialize(raw, connection.msgtype))
    assert {t: len(v) for t, v in decoded.items()} == {t: len(v) for t, v in messages.items()}
    assert [list(m.position) for m in decoded["/joint_states"]] == [
        list(p.position) for p in published["/joint_states"]
    ]


def test_tf_from_odometry_and_urdf_forward_kinematics(spawn, graph, tmp_path):
    path = tmp_path / "run.mcap"
    record(spawn, graph, path, 200, signal.SIGINT, "--tf-rate", "20")
    _, messages, _ = decoded_messages(path)
    odom = {(m.header.stamp.sec, m.header.stamp.nanosec): m for _, m in messages["/ship/odom"]}
    states = {(m.header.stamp.sec, m.header.stamp.nanosec): m for _, m in messages["/joint_states"]}
    arm, ship = 0, 0
    for _, tf in messages["/tf"]:
        for transform in tf.transforms:
            key = (transform.header.stamp.sec, transform.header.stamp.nanosec)
            pair = (transform.header.frame_id, transform.child_frame_id)
            t, r = transform.transform.translation, transform.transform.rotation
            if pair == ("world", "deck"):
                ship += 1
                assert t.z == odom[key].pose.pose.position.z and r.w == 1.0
            elif pair in (("base_link", "link1"), ("link1", "link2")):
                arm += 1
                # Revolute about y by q: rotation (0, sin q/2, 0, cos q/2); origin from the URDF.
                q = states[key].position[0 if pair[1] == "link1" else 1]
                assert (t.x, t.y, t.z) == pytest.approx(
                    (0, 0, 0.3) if pair[1] == "link1" else (1, 0, 0), abs=1e-12
                )
                expected = np.array([0, np.sin(q / 2), 0, np.cos(q / 2)])
                got = np.array([r.x, r.y, r.z, r.w])
                assert np.allclose(
                    got, expected * np.sign(got @ expected), atol=1e-12
                )  # q and -q: one rotation
            else:
                assert pair == ("deck", "base_link") and (t.x, t.y, t.z, r.w) == (0, 0, 0, 1)
    # 200 steps of 5 ms = 1 s of stamps at 20 Hz per source.
    assert ship == 20 and arm == 2 * 20


def test_sigterm_finalises_the_file(spawn, graph, tmp_path):
    path = tmp_path / "run.mcap"
    record(spawn, graph, path, 100, signal.SIGTERM)
    summary, messages, _ = decoded_messages(path)
    assert summary.statistics.channel_message_counts and len(messages["/joint_states"]) == 100
    with RosbagsReader(path) as bag:
        assert bag.message_count == summary.statistics.message_count


def test_topic_list_regex_and_topics_that_appear_later(spawn, ros, tmp_path):
    path = tmp_path / "run.mcap"
    recorder = start_recorder(spawn, path, "--topics", "/a", "--regex", "^/ship/", "--no-tf")
    time.sleep(2.0)  # the recorder is up before any of these exist
    late = GraphStub(
        "late", {"/a": (String, STATE), "/ship/odom": (Odometry, SHIP_MOTION), "/b": (String, STATE)}
    )
    try:
        assert late.wait_subscribed(["/a", "/ship/odom"]), recorder.output()
        for k in range(20):
            late.publish("/a", String(data=str(k)))
            late.publish("/b", String(data=str(k)))
            late.publish("/ship/odom", Odometry())
        time.sleep(0.5)
        assert late.node.count_subscribers("/b") == 0
    finally:
        late.close()
    assert recorder.stop(signal.SIGINT) == 0
    _, messages, _ = decoded_messages(path)
    assert set(messages) == {"/a", "/ship/odom"}
    assert [m.data for _, m in messages["/a"]] == [str(k) for k in range(20)] and len(
        messages["/ship/odom"]
    ) == 20

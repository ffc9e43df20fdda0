"""The run file format: schemas, CDR, RunWriter output read by independent readers, damage.

References are independent of this package: the installed .msg files, rclpy's own
(de)serialisation, the `mcap` + `mcap-ros2-support` readers and `rosbags` (its reader,
CDR deserialiser and RIHS01 hasher).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2 import ReaderError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.run_file.recovery import recover
from recording_pkg.run_file.reader import RunFileError, iter_messages, open_run
from recording_pkg.run_file.writer import RunWriteError, RunWriter
from recording_pkg.run_file.columns import load_topics

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
SHARE = Path(os.environ["AMENT_PREFIX_PATH"].split(os.pathsep)[0]) / "share"


def encode(type_name, message):
    return message_types.serialize(message_types.build(type_name, message))


def time_value(ns):
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def joint_state(k, names=("shoulder", "elbow")):
    return {
        "header": {"stamp": time_value(k * 1_000_000), "frame_id": "deck"},
        "name": list(names),
        "position": [0.1 * k, -0.2 * k][: len(names)] + [0.0] * (len(names) - 2),
        "velocity": [float(k)] * len(names),
        "effort": [],
    }


# ---- schemas and hashes ------------------------------------------------------------------


def _fields(msg_text, type_name):
    """Field definitions of a .msg text as rosbags parses it (constants, names, types)."""
    return get_types_from_msg(msg_text, type_name)[type_name]


def test_schema_text_holds_each_installed_definition_once_after_80_equals():
    text = message_types.schema_text("nav_msgs/msg/Odometry")
    blocks = text.split("\n" + "=" * 80 + "\n")
    assert _fields(blocks[0], "nav_msgs/msg/Odometry") == _fields(
        (SHARE / "nav_msgs/msg/Odometry.msg").read_text(), "nav_msgs/msg/Odometry"
    )
    names = [b.split("\n", 1)[0] for b in blocks[1:]]
    assert all(n.startswith("MSG: ") for n in names)
    dependencies = [n[5:] for n in names]
    assert len(dependencies) == len(set(dependencies))
    expected = {
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
    }
    assert set(dependencies) == expected
    for block in blocks[1:]:
        name, body = block.split("\n", 1)
        package, type_ = name[5:].split("/")
        full = f"{package}/msg/{type_}"
        assert _fields(body, full) == _fields((SHARE / package / "msg" / f"{type_}.msg").read_text(), full)


def _rosidl_tf_message_hash():
    """RIHS01 of tf2_msgs/TFMessage by rosidl's own hasher, from geometry_msgs' installed description."""
    from rosidl_generator_type_description import calculate_type_hash

    stamped = json.loads((SHARE / "geometry_msgs/msg/TransformStamped.json").read_text())[
        "type_description_msg"
    ]
    referenced = [stamped["type_description"], *stamped["referenced_type_descriptions"]]
    return calculate_type_hash(
        {
            "type_description": {
                "type_name": "tf2_msgs/msg/TFMessage",
                "fields": [
                    {
                        "name": "transforms",
                        "type": {
                            "type_id": 145,
                            "capacity": 0,
                            "string_capacity": 0,  # unbounded sequence of nested
                            "nested_type_name": "geometry_msgs/msg/TransformStamped",
                        },
                        "default_value": "",
                    }
                ],
            },
            "referenced_type_descriptions": sorted(referenced, key=lambda t: t["type_name"]),
        }
    )


def test_type_hashes_equal_the_installed_rosidl_hashes():
    for type_name in (
        "nav_msgs/msg/Odometry",
        "sensor_msgs/msg/JointState",
        "diagnostic_msgs/msg/DiagnosticArray",
    ):
        package, _, name = type_name.split("/")
        installed = json.loads((SHARE / package / "msg" / f"{name}.json").read_text())["type_hashes"]
        assert message_types.type_hash(type_name) == next(
            h["hash_string"] for h in installed if h["type_name"] == type_name
        )
    # tf2_msgs has no wheel: its hash from rosbags equals rosidl's for the same description.
    assert message_types.type_hash("tf2_msgs/msg/TFMessage") == _rosidl_tf_message_hash()


def test_unknown_type_is_a_clear_error():
    with pytest.raises(message_types.DefinitionError, match="no definition of 'nosuch_msgs/msg/Thing'"):
        message_types.schema_text("nosuch_msgs/msg/Thing")


def test_qos_yaml_round_trip_and_rosbags_reads_it():
    profile = rosbag2_layout.qos_profile(depth=0, durability="transient_local", reliability="reliable")
    text = rosbag2_layout.qos_profiles_yaml([profile])
    parsed = rosbag2_layout.parse_qos_profiles(text)[0]
    assert (parsed["durability"], parsed["reliability"], parsed["history"]) == (
        "transient_local",
        "reliable",
        "keep_last",
    )
    assert parsed["deadline_ns"] == rosbag2_layout.INFINITE_NS
    # rosbag2 before version 9 wrote numbers: 1 = keep_last / reliable / transient_local.
    legacy = yaml.safe_dump([{**profile, "history": 1, "reliability": 1, "durability": 1, "liveliness": 1}])
    assert rosbag2_layout.parse_qos_profiles(legacy)[0]["durability"] == "transient_local"
    with pytest.raises(ValueError, match="malformed"):
        rosbag2_layout.parse_qos_profiles("- {history: keep_last}")


# ---- CDR -----------------------------------------------------------------------------------


def test_cdr_of_rclpy_decodes_and_built_messages_are_what_rclpy_reads():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from sensor_msgs.msg import JointState

    message = DiagnosticArray()
    message.header.stamp.sec, message.header.frame_id = 12, "base"
    message.status = [
        DiagnosticStatus(
            level=b"\x01",
            name="watchdog",
            message="late",
            hardware_id="sim",
            values=[KeyValue(key="step", value="3"), KeyValue(key="a", value="")],
        ),
        DiagnosticStatus(level=b"\x00", name="rtf"),
    ]
    decoded = message_types.to_plain(
        message_types.deserialize(serialize_message(message), "diagnostic_msgs/msg/DiagnosticArray")
    )
    assert decoded["header"] == {"stamp": {"sec": 12, "nanosec": 0}, "frame_id": "base"}
    assert [s["name"] for s in decoded["status"]] == ["watchdog", "rtf"]
    assert decoded["status"][0]["level"] == 1
    assert decoded["status"][0]["values"] == [{"key": "step", "value": "3"}, {"key": "a", "value": ""}]
    for k in (0, 3):
        data = encode("sensor_msgs/msg/JointState", joint_state(k))
        back = deserialize_message(data, JointState)
        assert list(back.name) == ["shoulder", "elbow"] and list(back.velocity) == [float(k)] * 2
        assert list(back.position) == pytest.approx([0.1 * k, -0.2 * k]) and list(back.effort) == []
        assert back.header.stamp.nanosec == k * 1_000_000


# ---- RunWriter read by the mcap and rosbags readers ------------------------------------------


def write_run(path, messages, chunk_size=1 << 20, **kwargs):
    """`messages`: list of (topic, type, dict, log_ns). Returns the CDR written per topic."""
    written = {}
    with RunWriter(path, chunk_size=chunk_size, metadata={"shipsim_run": {"seed": "42"}}, **kwargs) as writer:
        for topic, type_name, _, _ in messages:
            writer.add_topic(
                topic,
                type_name,
                rosbag2_layout.qos_profiles_yaml(
                    [rosbag2_layout.qos_profile(depth=0, durability="transient_local")]
                ),
            )
        for topic, type_name, message, log_ns in messages:
            data = encode(type_name, message)
            writer.write(topic, data, log_ns, log_ns + 7)
            written.setdefault(topic, []).append(data)
    return written


def sample_messages(n=300):
    messages = []
    for k in range(n):
        messages.append(("/joint_states", "sensor_msgs/msg/JointState", joint_state(k), k * 1000))
        if k % 3 == 0:
            messages.append(
                ("/arm/active_controller", "std_msgs/msg/String", {"data": f"pd{k}"}, k * 1000 + 1)
            )
    return messages


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_run_file_read_by_mcap_ros2_and_rosbags(tmp_path, compression):
    path = tmp_path / "run.mcap"
    messages = sample_messages()
    written = write_run(path, messages, chunk_size=4096, compression=compression)
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
        assert summary.statistics.message_count == len(messages)
        assert summary.statistics.chunk_count > 3
        assert {c.compression for c in summary.chunk_indexes} == {
            "" if compression == "none" else compression
        }
        assert max(c.uncompressed_size for c in summary.chunk_indexes) < 4096 + 1024  # the size asked for
        schemas = {s.name: s for s in summary.schemas.values()}
        assert schemas["sensor_msgs/msg/JointState"].encoding == "ros2msg"
        decoded = {}
        for _schema, channel, message, ros in reader.iter_decoded_messages():
            assert channel.message_encoding == "cdr"
            assert message.publish_time == message.log_time + 7
            decoded.setdefault(channel.topic, []).append(ros)
        assert np.array_equal(
            [list(m.position) for m in decoded["/joint_states"]],
            [joint_state(k)["position"] for k in range(300)],
        )
        assert [m.data for m in decoded["/arm/active_controller"]] == [f"pd{k}" for k in range(0, 300, 3)]
        channel = next(c for c in summary.channels.values() if c.topic == "/joint_states")
        assert channel.metadata["topic_type_hash"] == TYPESTORE.hash_rihs01("sensor_msgs/msg/JointState")
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    bag = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert bag["message_count"] == len(messages) and bag["version"] == 9
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in bag["topics_with_message_count"]}
    assert counts == {"/joint_states": 300, "/arm/active_controller": 100}
    assert records["shipsim_run"]["seed"] == "42"
    with RosbagsReader(path) as bag_reader:
        connections = {c.topic: c for c in bag_reader.connections}
        qos = connections["/joint_states"].ext.offered_qos_profiles[0]
        assert qos.durability.name == "TRANSIENT_LOCAL" and qos.reliability.name == "RELIABLE"
        got = {}
        for connection, _timestamp, raw in bag_reader.messages():
            got.setdefault(connection.topic, []).append(raw)
            TYPESTORE.deserialize_cdr(raw, connection.msgtype)  # strict about sizes
    assert got == written
    # rosbags' high-level reader takes the bare file too (no bag directory or metadata.yaml).
    with AnyReader([path]) as any_reader:
        assert any_reader.message_count == len(messages)
        assert [
            any_reader.deserialize(raw, c.msgtype).data
            for c, _, raw in any_reader.messages()
            if c.topic == "/arm/active_controller"
        ] == [f"pd{k}" for k in range(0, 300, 3)]


def test_a_write_interrupted_by_ctrl_c_leaves_a_consistent_file(tmp_path, monkeypatch):
    # A recorder stopped by Ctrl-C can take the KeyboardInterrupt inside RunWriter.write
    # (seen at the end of a demo run): the file must not count or index a message it lacks.
    import mcap.writer

    path = tmp_path / "run.mcap"
    writer = RunWriter(path)
    writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    clock = encode("rosgraph_msgs/msg/Clock", {"clock": {"sec": 0, "nanosec": 0}})
    for k in range(10):
        writer.write("/clock", clock, k)
    add_message = mcap.writer.Writer.add_message

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(mcap.writer.Writer, "add_message", interrupted)
    with pytest.raises(KeyboardInterrupt):
        writer.write("/clock", clock, 10)
    monkeypatch.setattr(mcap.writer.Writer, "add_message", add_message)
    writer.write("/clock", clock, 11)
    assert writer.topics()["/clock"][1] == 11
    writer.close()
    run = open_run(path)
    assert [log_time for _, log_time, _, _ in iter_messages(run)] == list(range(10)) + [11]
    assert run.truncated is None  # no damaged index noted
    with open(path, "rb") as handle:
        reader = make_reader(handle)
        assert [m.log_time for _, _, m in reader.iter_messages()] == list(range(10)) + [11]
        bag = yaml.safe_load(
            {m.name: m.metadata for m in reader.iter_metadata()}["rosbag2"]["serialized_metadata"]
        )
    assert bag["message_count"] == 11


def test_existing_output_refused_without_overwrite(tmp_path):
    path = tmp_path / "run.mcap"
    path.write_bytes(b"keep me")
    with pytest.raises(RunWriteError, match=f"{path} exists; give --overwrite"):
        RunWriter(path)
    assert path.read_bytes() == b"keep me"
    RunWriter(path, overwrite=True).close()
    assert open_run(path).truncated is None


def test_uncreatable_output_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(RunWriteError, match="cannot create .*run.mcap: .*file is not a directory"):
        RunWriter(blocker / "run.mcap")


def test_failed_write_keeps_the_closed_chunks(tmp_path):
    """A file-size limit (what a full disk looks like to a writer) stops writing mid-run."""
    path = tmp_path / "run.mcap"
    script = f"""
import resource, sys
from recording_pkg.run_file.writer import RunWriter, RunWriteError
resource.setrlimit(resource.RLIMIT_FSIZE, (60000, 60000))
writer = RunWriter({str(path)!r}, chunk_size=4096, compression="none")
writer.add_topic("/counter", "std_msgs/msg/UInt32")
try:
    for k in range(100000):
        writer.write("/counter", b"\\x00\\x01\\x00\\x00" + k.to_bytes(4, "little"), k)
except RunWriteError as error:
    print(error)
try:
    writer.close()
except RunWriteError:
    pass
"""
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert (
        "cannot write" in result.stdout and "File too large" in result.stdout and str(path) in result.stdout
    )
    run = open_run(path)
    assert run.truncated is not None
    values = [int.from_bytes(d[4:8], "little") for _, _, _, d in iter_messages(run)]
    assert len(values) > 1000 and values == list(range(len(values)))


# ---- damaged files -----------------------------------------------------------------------------


def test_truncated_file_yields_every_complete_chunk(tmp_path):
    path = tmp_path / "run.mcap"
    messages = sample_messages()
    write_run(path, messages, chunk_size=2048)
    data = path.read_bytes()
    full = [(c.topic, d) for c, _, _, d in iter_messages(open_run(path))]
    previous = -1
    for fraction in (0.2, 0.5, 0.8, 0.97):
        cut = tmp_path / f"cut{fraction}.mcap"
        cut.write_bytes(data[: int(len(data) * fraction)])
        run = open_run(cut)
        assert run.truncated.startswith(f"{cut}: truncated")
        got = [(c.topic, d) for c, _, _, d in iter_messages(run)]
        # A prefix (in chunk order) of what was written, no shorter the later the cut.
        assert got == full[: len(got)] and len(got) >= previous
        if fraction == 0.2:
            assert 0 < len(got) < len(full)
        previous = len(got)
    assert previous == len(full)  # the last cut falls in the summary: every message is there


def test_recover_makes_a_truncated_file_readable_by_rosbags(tmp_path):
    path, cut, fixed = tmp_path / "run.mcap", tmp_path / "cut.mcap", tmp_path / "fixed.mcap"
    write_run(path, sample_messages(), chunk_size=2048)
    cut.write_bytes(path.read_bytes()[: len(path.read_bytes()) * 2 // 3])
    with pytest.raises(ReaderError):  # rosbags needs the summary
        with RosbagsReader(cut):
            pass
    counts = recover(cut, fixed)
    with RosbagsReader(fixed) as reader:
        assert reader.message_count == sum(counts.values()) > 0
        assert reader.connections[0].ext.offered_qos_profiles
    assert open_run(fixed).metadata["shipsim_run"]["seed"] == "42"


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "empty file"),
        (b"this is not a run\n" * 10, "not an MCAP file"),
        (b"\x89MCAP0\r\n\x01\x10", "truncated before"),
    ],
)
def test_unusable_file_is_one_line_naming_it(tmp_path, content, message):
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    with pytest.raises(RunFileError) as caught:
        open_run(path)
    text = str(caught.value)
    assert text.startswith(str(path)) and message in text and "\n" not in text


def test_missing_file(tmp_path):
    with pytest.raises(RunFileError, match="no such file"):
        open_run(tmp_path / "nothing.mcap")


# ---- arrays by field path ---------------------------------------------------------------------


def test_load_topics_equals_per_message_decoding_across_layouts(tmp_path):
    """Messages of several shapes (name lists, frame ids) on one topic, read in bulk."""
    path = tmp_path / "run.mcap"
    messages = []
    for k in range(500):
        names = ("a", "b") if k % 7 else ("alpha", "beta", "gamma")
        message = joint_state(k, names)
        message["header"]["frame_id"] = "deck" if k % 5 else "world_frame"
        messages.append(("/joint_states", "sensor_msgs/msg/JointState", message, k * 1000))
    write_run(path, messages, chunk_size=3000)
    data = load_topics(
        path,
        {
            "/joint_states": ["position", "velocity", "header.stamp", "header.frame_id", "name"],
            "/absent": ["x"],
        },
    )
    assert "/absent" not in data
    entry = data["/joint_states"]
    assert list(entry["log_time"]) == [k * 1000 for k in range(500)]
    assert list(entry["publish_time"]) == [k * 1000 + 7 for k in range(500)]
    assert list(entry["header.stamp"]) == [k * 1_000_000 for k in range(500)]
    for k in range(500):
        assert list(entry["position"][k]) == pytest.approx(messages[k][2]["position"])
        assert list(entry["name"][k]) == messages[k][2]["name"]
        assert entry["header.frame_id"][k] == messages[k][2]["header"]["frame_id"]
    with pytest.raises(KeyError, match="has no field 'header.nope'"):
        load_topics(path, {"/joint_states": ["header.nope"]})


def test_load_topics_struct_of_numbers_is_a_column_block(tmp_path):
    path = tmp_path / "run.mcap"
    poses = []
    for k in range(50):
        pose = {
            "pose": {"position": {"x": float(k), "y": 2.0 * k, "z": float(-k)}, "orientation": {"w": 1.0}}
        }
        poses.append(("/arm/tip_pose", "geometry_msgs/msg/PoseStamped", pose, k))
    write_run(path, poses)
    position = load_topics(path, {"/arm/tip_pose": ["pose.position"]})["/arm/tip_pose"]["pose.position"]
    assert position.shape == (50, 3)
    assert np.array_equal(position, np.column_stack([np.arange(50), 2.0 * np.arange(50), -np.arange(50)]))


def test_tf_synthesis_through_run_writer_without_ros(tmp_path):
    """The in-process path: RunWriter(tf=TfSynthesizer) derives /tf, decimated on the stamps."""
    from recording_pkg.run_file.tf_synthesis import TfSynthesizer

    urdf = (
        '<robot name="r"><link name="base"/><link name="arm"/><joint name="slide" type="prismatic">'
        '<parent link="base"/><child link="arm"/><origin xyz="0 0 1"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    path = tmp_path / "run.mcap"
    with RunWriter(path, tf=TfSynthesizer(rate_hz=10.0)) as writer:
        for topic, type_name in (
            ("/robot_description", "std_msgs/msg/String"),
            ("/joint_states", "sensor_msgs/msg/JointState"),
        ):
            writer.add_topic(topic, type_name)
        writer.write("/robot_description", encode("std_msgs/msg/String", {"data": urdf}), 0)
        for k in range(100):  # 1 s at 100 Hz
            state = joint_state(k * 10, names=("slide",))
            state["position"] = [0.001 * k]
            writer.write("/joint_states", encode("sensor_msgs/msg/JointState", state), k * 10_000_000)
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        transforms = [m.transforms for _, c, _, m in reader.iter_decoded_messages(topics=["/tf"])]
    assert len(transforms) == 10  # one per 0.1 s of stamps
    for k, tf in enumerate(transforms):
        mount, slide = tf
        assert (mount.header.frame_id, mount.child_frame_id) == (
            "deck",
            "base",
        )  # URDF root at the deck origin
        assert (slide.header.frame_id, slide.child_frame_id) == ("base", "arm")
        assert slide.header.stamp.sec * 10**9 + slide.header.stamp.nanosec == k * 100_000_000
        # Prismatic along x by q from an origin 1 m up: translation (q, 0, 1), no rotation.
        q = 0.001 * 10 * k
        t = slide.transform.translation
        assert (t.x, t.y, t.z) == pytest.approx(
            (q, 0.0, 1.0), abs=1e-15
        ) and slide.transform.rotation.w == 1.0


def test_a_corrupt_chunk_is_skipped_and_said(tmp_path):
    path = tmp_path / "run.mcap"
    write_run(path, sample_messages(), chunk_size=2048)
    run = open_run(path)
    data = bytearray(path.read_bytes())
    middle = run.chunks[len(run.chunks) // 2]
    data[middle.offset + 60] ^= 0xFF  # inside the compressed records
    path.write_bytes(bytes(data))
    damaged = open_run(path)
    got = list(iter_messages(damaged))
    assert 0 < len(got) < len(sample_messages())
    assert f"chunk at byte {middle.offset} unreadable" in damaged.truncated


def test_a_ctrl_c_after_the_library_took_the_message_keeps_the_counts_true(tmp_path, monkeypatch):
    """Interrupted inside the library, after it counted the message: the rosbag2 record,
    the library's statistics and the messages in the file agree."""
    import mcap._chunk_builder

    path = tmp_path / "run.mcap"
    writer = RunWriter(path)
    writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    clock = encode("rosgraph_msgs/msg/Clock", {"clock": {"sec": 0, "nanosec": 0}})
    for k in range(5):
        writer.write("/clock", clock, k)
    add = mcap._chunk_builder.ChunkBuilder.add_message

    def taken_then_interrupted(self, message):
        add(self, message)
        raise KeyboardInterrupt

    monkeypatch.setattr(mcap._chunk_builder.ChunkBuilder, "add_message", taken_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        writer.write("/clock", clock, 5)
    monkeypatch.setattr(mcap._chunk_builder.ChunkBuilder, "add_message", add)
    writer.write("/clock", clock, 6)
    writer.close()
    with open(path, "rb") as handle:
        reader = make_reader(handle)
        messages = [m for _, _, m in reader.iter_messages()]
        statistics = reader.get_summary().statistics
        bag = yaml.safe_load(
            {m.name: m.metadata for m in reader.iter_metadata()}["rosbag2"]["serialized_metadata"]
        )
    assert [m.log_time for m in messages] == list(range(7))
    assert statistics.message_count == bag["message_count"] == 7
    assert [m.sequence for m in messages] == list(range(7))  # no sequence number used twice

"""message_types.serialize_rclpy: canonical CDR of rclpy messages (what the in-process runner writes).

The reference is rclpy's own deserializer (the rmw's typesupport, independent of
rosbags): serialize_rclpy(m) deserialised by rclpy must equal m field by field, exactly,
for every type the runner writes and for types that exercise every field kind (byte,
char, bool, fixed and bounded arrays, nested sequences, empty messages). rclpy's own
serialize_message (junk in its gaps and tail) decodes to the same values.
"""

import math
import random

import numpy as np
import pytest
from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, Point, Point32, PolygonStamped, PoseStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState, NavSatFix
from std_msgs.msg import (
    Bool,
    Byte,
    ByteMultiArray,
    Char,
    Empty,
    Float32MultiArray,
    Int64MultiArray,
    MultiArrayDimension,
    String,
    UInt8MultiArray,
)
from visualization_msgs.msg import Marker, MarkerArray, UVCoordinate

from recording_pkg.run_file.message_types import (
    STORE,
    DecodeError,
    deserialize,
    serialize_rclpy,
    to_plain,
    type_name_of,
)

rng = random.Random(7)


def number():
    return rng.uniform(-1e3, 1e3)


def stamp():
    return Time(sec=rng.randrange(0, 2**31), nanosec=rng.randrange(0, 10**9))


def header_of(message, frame="deck"):
    message.header.stamp = stamp()
    message.header.frame_id = frame
    return message


def odometry():
    m = header_of(Odometry(), "world")
    m.child_frame_id = "deck"
    p = m.pose.pose
    p.position.x, p.position.y, p.position.z = number(), number(), number()
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = 0.1, -0.2, 0.3, math.sqrt(1 - 0.14)
    m.pose.covariance = np.array([number() for _ in range(36)])
    m.twist.twist.linear.x, m.twist.twist.angular.z = number(), number()
    m.twist.covariance = np.arange(36, dtype=float) * 1e-3
    return m


def marker_array():
    marker = header_of(Marker(type=Marker.MESH_RESOURCE, action=Marker.ADD, ns="arm, ärm", id=-3), "world")
    marker.lifetime = Duration(sec=-2, nanosec=5)
    marker.frame_locked = True
    marker.points = [Point(x=number(), y=number(), z=number()) for _ in range(3)]
    marker.colors = [marker.color for _ in range(2)]
    marker.texture_resource = "embedded://tex"
    marker.texture.format = "png"
    marker.texture.data = bytes(range(7))
    marker.uv_coordinates = [UVCoordinate(u=0.25, v=0.75)]
    marker.mesh_file.filename = "a.stl"
    marker.mesh_file.data = bytes([1, 2, 3])
    marker.mesh_use_embedded_materials = True
    return MarkerArray(markers=[marker, Marker(), marker])


def messages():
    """(label, message) pairs: what the runner writes, then every field kind."""
    return [
        ("clock", Clock(clock=stamp())),
        (
            "joint state",
            header_of(
                JointState(
                    name=["slew", "shoulder", "elbow"],
                    position=[number()] * 3,
                    velocity=[number(), -0.0, 1e-300],
                    effort=[number(), 0.0, 5e8],
                ),
                "",
            ),
        ),
        (
            "torque command",
            header_of(JointState(name=["slew", "shoulder", "elbow"], effort=[1.0, 2.0, 3.0]), ""),
        ),
        ("empty joint state", JointState()),
        ("tip pose", header_of(PoseStamped(), "deck")),
        ("odometry", odometry()),
        ("accel", header_of(AccelStamped())),
        ("robot description", String(data="<robot name='ärm'>" + "x" * 10001 + "</robot>")),
        ("empty string", String()),
        ("imu", header_of(Imu())),
        (
            "diagnostics",
            DiagnosticArray(
                status=[
                    DiagnosticStatus(
                        level=DiagnosticStatus.WARN,
                        name="sim",
                        message="watchdog",
                        hardware_id="arm",
                        values=[KeyValue(key="k", value="v")] * 3,
                    ),
                    DiagnosticStatus(),
                ]
            ),
        ),
        ("markers", marker_array()),
        ("byte", Byte(data=b"\xfe")),
        ("char", Char(data=200)),
        ("bool", Bool(data=True)),
        ("empty", Empty()),
        ("byte sequence", ByteMultiArray(data=[b"\x00", b"\xff", b"a"])),
        ("uint8 sequence", UInt8MultiArray(data=bytes([9, 0, 255]))),
        ("int64 sequence", Int64MultiArray(data=[-(2**63), 2**63 - 1, 0])),
        ("float32 sequence with layout", float32_with_layout()),
        (
            "fixed float64 array",
            NavSatFix(position_covariance=np.linspace(0.0, 1.0, 9), position_covariance_type=2),
        ),
        ("float32 nested sequence", polygon()),
    ]


def float32_with_layout():
    m = Float32MultiArray(data=[1.5, -2.25, 3.0])
    m.layout.dim = [
        MultiArrayDimension(label="rows", size=1, stride=3),
        MultiArrayDimension(label="", size=3),
    ]
    m.layout.data_offset = 4
    return m


def polygon():
    m = header_of(PolygonStamped())
    m.polygon.points = [Point32(x=1.0, y=-2.5, z=3.25), Point32()]
    return m


def values(message):
    """The message as nested plain values (NaN-free here, so == is exact equality)."""
    if hasattr(message, "get_fields_and_field_types"):
        return {name: values(getattr(message, name)) for name in message.get_fields_and_field_types()}
    if isinstance(message, (list, tuple, np.ndarray)) or type(message).__name__ == "array":
        return [values(item) for item in message]
    if isinstance(message, (bytes, bytearray)):
        return list(message)
    return message


@pytest.mark.parametrize("label, message", messages(), ids=[label for label, _ in messages()])
def test_rclpy_reads_back_exactly_the_message_serialized(label, message):
    data = serialize_rclpy(message)
    back = deserialize_message(data, type(message))
    assert values(back) == values(message)
    assert serialize_rclpy(back) == data  # deterministic: equal messages, equal bytes


@pytest.mark.parametrize("label, message", messages(), ids=[label for label, _ in messages()])
def test_rosbags_reads_rclpys_bytes_as_ours_and_ours_have_no_tail(label, message):
    ours = serialize_rclpy(message)
    theirs = serialize_message(message)  # junk in its alignment gaps and after the last field
    name = type_name_of(message)
    assert len(theirs) >= len(ours)
    assert to_plain(deserialize(theirs, name)) == to_plain(deserialize(ours, name))
    # rosbags' strict reader accepts ours: nothing after the last field.
    STORE.deserialize_cdr(ours, name)


def test_bytes_that_are_not_the_type_are_a_decode_error():
    with pytest.raises(DecodeError, match="not a sensor_msgs/msg/JointState"):
        deserialize(b"\x00\x01\x00\x00\x05", "sensor_msgs/msg/JointState")
    with pytest.raises(DecodeError, match="without a CDR encapsulation header"):
        deserialize(b"\x07", "std_msgs/msg/String")

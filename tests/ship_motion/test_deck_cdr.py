"""deck_cdr: /ship/odom + /ship/accel as bytes, checked against rclpy's own (de)serialisation."""

import random

import pytest
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from rclpy.serialization import deserialize_message, serialize_message

from ship_motion_pkg.deck_cdr import cdr_fields, imu_cdr, odom_accel_cdr, stamp_of, wave_elevation_cdr
from ship_motion_pkg.deck_messages import (
    fields_to_messages,
    imu_message,
    messages_to_fields,
    wave_elevation_message,
)

STAMP_NS = 12_345_678_901


def _row(seed):
    generator = random.Random(seed)
    return [generator.uniform(-50.0, 50.0) for _ in range(19)]


def test_rclpy_reads_our_bytes_as_the_messages_of_the_same_numbers():
    for seed in range(20):
        row = _row(seed)
        odom, accel = odom_accel_cdr(STAMP_NS, row)
        expected_odom, expected_accel = fields_to_messages(STAMP_NS, row)
        assert deserialize_message(odom, Odometry) == expected_odom
        assert deserialize_message(accel, AccelStamped) == expected_accel
        assert messages_to_fields(
            deserialize_message(odom, Odometry), deserialize_message(accel, AccelStamped)
        ) == (STAMP_NS, row)


def test_rclpy_reads_our_imu_and_wave_elevation_bytes_as_the_messages_we_build():
    for seed in range(10):
        row = _row(seed)
        reading = (row[0:4], row[4:7], row[7:10])
        assert deserialize_message(imu_cdr(STAMP_NS, *reading), Imu) == imu_message(STAMP_NS, *reading)
        assert deserialize_message(
            wave_elevation_cdr(STAMP_NS, row[11]), PointStamped
        ) == wave_elevation_message(STAMP_NS, row[11])


def test_we_read_rclpys_bytes_as_the_numbers_it_was_given_bit_for_bit():
    for seed in range(20):
        row = _row(seed)
        odom, accel = (serialize_message(m) for m in fields_to_messages(STAMP_NS + seed, row))
        assert cdr_fields(odom, accel) == (STAMP_NS + seed, row)
        assert stamp_of(odom) == stamp_of(accel) == STAMP_NS + seed


def test_the_pair_must_match_and_be_in_the_contract_frames():
    row = _row(1)
    odom, _ = odom_accel_cdr(STAMP_NS, row)
    _, later_accel = odom_accel_cdr(STAMP_NS + 1, row)
    with pytest.raises(ValueError, match="stamped"):
        cdr_fields(odom, later_accel)
    wrong_odom, wrong_accel = fields_to_messages(STAMP_NS, row)
    wrong_odom.child_frame_id = "base_link"
    with pytest.raises(ValueError, match="frames"):
        cdr_fields(serialize_message(wrong_odom), serialize_message(wrong_accel))


@pytest.mark.parametrize("damage", ["truncated", "empty", "big-endian", "string"])
def test_malformed_bytes_are_refused_with_a_reason(damage):
    odom, accel = odom_accel_cdr(STAMP_NS, _row(2))
    if damage == "truncated":
        odom = odom[:200]
    elif damage == "empty":
        odom = b""
    elif damage == "big-endian":
        odom = b"\x00\x00" + odom[2:]
    else:  # a string length running past the end
        odom = odom[:12] + (10**6).to_bytes(4, "little") + odom[16:]
    with pytest.raises(ValueError, match="/ship/odom"):
        cdr_fields(odom, accel)


def test_our_bytes_are_byte_for_byte_what_rosbags_serialises_for_the_same_messages():
    """rosbags' typestore (independent of rclpy and of us) writes zero padding and no tail,
    as deck_cdr does: the bytes must be identical, and rosbags' strict reader takes ours."""
    from recording_pkg.run_file.message_types import STORE, from_rclpy

    for seed in range(10):
        row = _row(seed)
        odom, accel = odom_accel_cdr(STAMP_NS, row)
        odom_message, accel_message = fields_to_messages(STAMP_NS, row)
        assert odom == bytes(STORE.serialize_cdr(from_rclpy(odom_message), "nav_msgs/msg/Odometry"))
        assert accel == bytes(
            STORE.serialize_cdr(from_rclpy(accel_message), "geometry_msgs/msg/AccelStamped")
        )
        reading = (row[0:4], row[4:7], row[7:10])
        assert imu_cdr(STAMP_NS, *reading) == bytes(
            STORE.serialize_cdr(from_rclpy(imu_message(STAMP_NS, *reading)), "sensor_msgs/msg/Imu")
        )
        assert wave_elevation_cdr(STAMP_NS, row[11]) == bytes(
            STORE.serialize_cdr(
                from_rclpy(wave_elevation_message(STAMP_NS, row[11])), "geometry_msgs/msg/PointStamped"
            )
        )
        STORE.deserialize_cdr(odom, "nav_msgs/msg/Odometry")
        STORE.deserialize_cdr(accel, "geometry_msgs/msg/AccelStamped")

"""DeckSample ⇄ Odometry + AccelStamped (+ Imu, wave elevation) in the contract's frames."""

import math

import numpy as np
import pytest

from ship_motion_pkg import DeckSample
from ship_motion_pkg import deck_motion
from ship_motion_pkg.deck_messages import (
    deck_samples,
    fields_to_messages,
    imu_message,
    messages_to_fields,
    messages_to_sample,
    motion_to_fields,
    sample_to_messages,
    wave_elevation_message,
)

FIELDS = (
    "position",
    "orientation_rpy",
    "linear_velocity",
    "angular_velocity",
    "linear_acceleration",
    "angular_acceleration",
)


def random_sample(rng):
    return DeckSample(
        position=rng.normal(size=3),
        orientation_rpy=rng.uniform(-1.2, 1.2, 3) * [1, 1, 2],
        linear_velocity=rng.normal(size=3),
        angular_velocity=rng.normal(size=3),
        linear_acceleration=rng.normal(size=3),
        angular_acceleration=rng.normal(size=3),
    )


def test_round_trip_keeps_every_field_and_the_stamp_exactly():
    rng = np.random.default_rng(5)
    for t_ns in (0, 1, 1_234_567_890_123, 10**12 + 500_000):
        sample = random_sample(rng)
        odom, accel = sample_to_messages(t_ns, sample)
        back_ns, back = messages_to_sample(odom, accel)
        assert back_ns == t_ns
        for name in FIELDS:
            # quaternion and rotation round trips lose a few ulps
            np.testing.assert_allclose(getattr(back, name), getattr(sample, name), rtol=0, atol=1e-13)


def _bits(samples):
    return [np.concatenate([getattr(sample, name) for name in FIELDS]).tobytes() for sample in samples]


def test_conversions_give_the_same_bits_whatever_the_batch_size():
    # The in-process runner converts a block of rows at once, the nodes one message pair
    # at a time: a row's numbers must not depend on how many rows go together.
    motion = deck_motion(
        {"sea_state": 6, "direction_count": 4, "mount_offset": [3.0, 1.0, 2.0]}, np.linspace(0.0, 50.0, 67)
    )
    fields = motion_to_fields(motion)
    whole = _bits(deck_samples(fields))
    for i in range(len(fields)):
        one = motion_to_fields(
            type(motion)(motion.t[i : i + 1], *(getattr(motion, name)[i : i + 1] for name in FIELDS))
        )
        assert one.tobytes() == fields[i].tobytes(), f"row {i} alone packed other numbers"
        assert _bits(deck_samples(fields[i : i + 1])) == whole[i : i + 1], (
            f"row {i} alone converted differently"
        )
    for start, stop in ((0, 7), (3, 64), (60, 67)):
        assert _bits(deck_samples(fields[start:stop])) == whole[start:stop]


def test_messages_carry_the_row_numbers_losslessly():
    motion = deck_motion({"sea_state": 6, "direction_count": 4}, np.linspace(0.0, 5.0, 7))
    for i, row in enumerate(motion_to_fields(motion).tolist()):
        t_ns, back = messages_to_fields(*fields_to_messages(1000 * i, row))
        assert t_ns == 1000 * i and back == row
        _, sample = messages_to_sample(*fields_to_messages(1000 * i, row))
        assert _bits([sample]) == _bits(deck_samples(np.array([row])))


def test_twist_and_acceleration_are_expressed_in_the_deck_frame():
    # Yawed 90° to port: world x is the deck's −y, world y the deck's +x.
    sample = DeckSample(
        position=np.array([1.0, 2.0, 3.0]),
        orientation_rpy=np.array([0.0, 0.0, math.pi / 2]),
        linear_velocity=np.array([1.0, 0.0, 0.0]),
        angular_velocity=np.array([0.0, 2.0, 0.0]),
        linear_acceleration=np.array([0.0, 3.0, 0.5]),
        angular_acceleration=np.array([4.0, 0.0, 0.0]),
    )
    odom, accel = sample_to_messages(7, sample)
    assert (odom.header.frame_id, odom.child_frame_id, accel.header.frame_id) == ("world", "deck", "deck")
    t = odom.twist.twist
    assert (t.linear.x, t.linear.y, t.linear.z) == pytest.approx((0.0, -1.0, 0.0), abs=1e-15)
    assert (t.angular.x, t.angular.y, t.angular.z) == pytest.approx((2.0, 0.0, 0.0), abs=1e-15)
    a = accel.accel
    assert (a.linear.x, a.linear.y, a.linear.z) == pytest.approx((3.0, 0.0, 0.5), abs=1e-15)
    assert (a.angular.x, a.angular.y, a.angular.z) == pytest.approx((0.0, -4.0, 0.0), abs=1e-15)
    q = odom.pose.pose.orientation
    half = math.sqrt(0.5)
    assert (q.x, q.y, q.z, q.w) == pytest.approx((0.0, 0.0, half, half), abs=1e-15)
    p = odom.pose.pose.position
    assert (p.x, p.y, p.z) == (1.0, 2.0, 3.0)
    assert (odom.header.stamp.sec, odom.header.stamp.nanosec) == (0, 7)


def test_quaternion_rotates_like_rz_ry_rx():
    # Independent check of the quaternion: rotate a vector with it (Hamilton product) and
    # with R = Rz·Ry·Rx built from elementary matrices.
    roll, pitch, yaw = 0.3, -0.4, 2.0
    sample = DeckSample(
        *(np.zeros(3) if n != "orientation_rpy" else np.array([roll, pitch, yaw]) for n in FIELDS)
    )
    q = sample_to_messages(0, sample)[0].pose.pose.orientation
    u = np.array([q.x, q.y, q.z])
    v = np.array([0.2, -1.0, 0.7])
    rotated = v + 2.0 * np.cross(u, np.cross(u, v) + q.w * v)
    c, s = np.cos, np.sin
    rx = np.array([[1, 0, 0], [0, c(roll), -s(roll)], [0, s(roll), c(roll)]])
    ry = np.array([[c(pitch), 0, s(pitch)], [0, 1, 0], [-s(pitch), 0, c(pitch)]])
    rz = np.array([[c(yaw), -s(yaw), 0], [s(yaw), c(yaw), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotated, rz @ ry @ rx @ v, atol=1e-14)


def test_mismatched_stamps_or_frames_are_refused():
    sample = random_sample(np.random.default_rng(1))
    odom, accel = sample_to_messages(100, sample)
    _, later = sample_to_messages(200, sample)
    with pytest.raises(ValueError, match="stamped"):
        messages_to_sample(odom, later)
    accel.header.frame_id = "world"
    with pytest.raises(ValueError, match="frames"):
        messages_to_sample(odom, accel)


def test_imu_and_wave_elevation_messages():
    imu = imu_message(3_000_000_001, [0.0, 0.0, 0.0, 1.0], [0.1, 0.2, 0.3], [0.0, 0.0, 9.81])
    assert imu.header.frame_id == "deck"
    assert (imu.header.stamp.sec, imu.header.stamp.nanosec) == (3, 1)
    assert (imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z) == (0.1, 0.2, 0.3)
    assert imu.linear_acceleration.z == 9.81 and imu.orientation.w == 1.0
    wave = wave_elevation_message(5, -0.75)
    assert wave.header.frame_id == "world" and wave.point.z == -0.75 and wave.header.stamp.nanosec == 5

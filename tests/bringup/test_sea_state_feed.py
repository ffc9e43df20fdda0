"""SeaStateFeed: the in-process runner's deck samples are, bit for bit, what the
simulator and controller nodes get from sea_state's messages (messages_to_sample)."""

import numpy as np
import pytest
from geometry_msgs.msg import AccelStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu

from bringup_scripts.sea_state_feed import SeaStateFeed
from ship_motion_pkg.deck_messages import messages_to_sample
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import BLOCK, GridSample, GridSampler
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.parameter_spec import resolve

PARAMS = resolve(
    SEA_STATE_PARAMETERS, {"mount_offset": [1.5, -2.0, 3.0], "imu_accel_noise": 0.05, "publish_rate": 200.0}
)
FIELDS = (
    "position",
    "orientation_rpy",
    "linear_velocity",
    "angular_velocity",
    "linear_acceleration",
    "angular_acceleration",
)
LAST = 2 * BLOCK + 5


def _bits(deck):
    return np.concatenate([getattr(deck, name) for name in FIELDS]).tobytes()


@pytest.fixture(scope="module")
def node_messages():
    """What the sea_state node publishes, grid indices 0..LAST."""
    sampler = GridSampler(
        DeckMotionModel.from_parameters(PARAMS), ImuModel.from_parameters(PARAMS), 5_000_000
    )
    return [
        GridSample(
            s.stamp_ns,
            deserialize_message(s.odom, Odometry),
            deserialize_message(s.accel, AccelStamped),
            deserialize_message(s.imu, Imu),
            None,
        )
        for s in sampler.samples(0, LAST)
    ]


def test_feed_samples_are_the_converted_messages_bit_for_bit(node_messages):
    feed = SeaStateFeed(PARAMS)
    samples = []
    for first in range(0, LAST + 1, 3):  # the runner asks for a few at a time
        samples += feed.samples(first, min(first + 2, LAST))
    assert [s.stamp_ns for s in samples] == [m.stamp_ns for m in node_messages]
    for sample, message in zip(samples, node_messages):
        t_ns, deck = messages_to_sample(message.odom, message.accel)
        assert t_ns == sample.stamp_ns and _bits(deck) == _bits(sample.deck), f"at {t_ns} ns"
        odom, accel = sample.odom_accel_cdr()
        assert deserialize_message(odom, Odometry) == message.odom
        assert deserialize_message(accel, AccelStamped) == message.accel
        o, w, f = message.imu.orientation, message.imu.angular_velocity, message.imu.linear_acceleration
        assert sample.imu_reading == ([o.x, o.y, o.z, o.w], [w.x, w.y, w.z], [f.x, f.y, f.z])


def test_a_kept_feed_serves_again_and_a_streaming_one_refuses_to_go_back():
    kept = SeaStateFeed(PARAMS, keep=True)
    first = kept.samples(0, 10)
    again = kept.samples(4, 12)
    assert [_bits(s.deck) for s in again[:7]] == [_bits(s.deck) for s in first[4:]]
    streaming = SeaStateFeed(PARAMS)
    streaming.samples(0, 10)
    with pytest.raises(ValueError, match="keep=True"):
        streaming.samples(4, 12)

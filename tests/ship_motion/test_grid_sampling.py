"""GridSampler: a grid sample's bits do not depend on how the samples are requested."""

import numpy as np
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu

from ship_motion_pkg.deck_messages import messages_to_sample
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import BLOCK, GridSample, GridSampler
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.parameter_spec import resolve

PARAMS = resolve(
    SEA_STATE_PARAMETERS, {"mount_offset": [1.5, -2.0, 3.0], "imu_accel_noise": 0.05, "imu_gyro_noise": 0.001}
)
PERIOD_NS = 5_000_000


def _sampler():
    return GridSampler(DeckMotionModel.from_parameters(PARAMS), ImuModel.from_parameters(PARAMS), PERIOD_NS)


def _messages(sample):
    """The GridSample with its serialized messages read back by rclpy."""
    return GridSample(
        sample.stamp_ns,
        *(
            deserialize_message(data, kind)
            for data, kind in (
                (sample.odom, Odometry),
                (sample.accel, AccelStamped),
                (sample.imu, Imu),
                (sample.wave_elevation, PointStamped),
            )
        ),
    )


def _bits(samples):
    out = []
    for s in map(_messages, samples):
        t_ns, deck = messages_to_sample(s.odom, s.accel)
        imu = s.imu
        out.append(
            (
                t_ns,
                np.concatenate([getattr(deck, f) for f in vars(deck)]).tobytes(),
                imu.linear_acceleration.x,
                imu.angular_velocity.z,
                s.wave_elevation.point.z,
            )
        )
    return out


def test_same_bits_whatever_the_request_sizes():
    whole = _bits(_sampler().samples(0, 3 * BLOCK + 10))
    for step in (1, 7, BLOCK, 100):
        sampler = _sampler()
        pieces = []
        for first in range(0, 3 * BLOCK + 11, step):
            pieces += sampler.samples(first, min(first + step - 1, 3 * BLOCK + 10))
        assert _bits(pieces) == whole, f"requests of {step} samples changed the bits"


def test_stamps_on_the_grid_and_values_match_the_model():
    samples = _sampler().samples(5, 9)
    assert [s.stamp_ns for s in samples] == [k * PERIOD_NS for k in range(5, 10)]
    model = DeckMotionModel.from_parameters(PARAMS)
    reference = model.evaluate(np.array([s.stamp_ns for s in samples]) / 1e9)
    for i, s in enumerate(map(_messages, samples)):
        _, deck = messages_to_sample(s.odom, s.accel)
        # 1e-12: only the quaternion / deck-frame round trip of the messages separates them.
        np.testing.assert_allclose(deck.position, reference.position[i], atol=1e-12)
        np.testing.assert_allclose(deck.angular_acceleration, reference.angular_acceleration[i], atol=1e-12)


def test_asking_for_an_earlier_block_again_is_refused():
    sampler = _sampler()
    sampler.samples(2 * BLOCK, 2 * BLOCK + 3)
    try:
        sampler.samples(0, 1)
    except ValueError as error:
        assert "block 0" in str(error)
    else:
        raise AssertionError("an earlier block was re-evaluated (its IMU noise would be redrawn)")


def test_imu_rows_are_the_imu_models_own_readings_with_and_without_latency():
    # The block hands the IMU the motion it has already evaluated when the IMU reads at
    # the block's own times (no latency); either way the readings are ImuModel.read's.
    for latency in (0.0, 0.02):
        params = dict(PARAMS, imu_latency=latency)
        model, imu = DeckMotionModel.from_parameters(params), ImuModel.from_parameters(params)
        block = GridSampler(model, imu, PERIOD_NS).blocks(0, BLOCK - 1)[0][0]
        reference = ImuModel.from_parameters(params).read(model, np.array(block.stamps_ns) / 1e9)
        expected = np.concatenate(
            [reference.orientation, reference.angular_velocity, reference.specific_force], axis=1
        )
        # The block evaluates the motion on its grid (HarmonicSum.evaluate_grid), a few ulp
        # from evaluate at the same times; a wrong latency or motion is off by far more.
        assert np.allclose(block.imu, expected, rtol=1e-12, atol=1e-12), f"latency {latency} s"


def test_messages_carry_the_block_numbers_losslessly():
    block, start, stop = _sampler().blocks(3, 9)[0]
    assert (start, stop) == (3, 10)
    samples = _sampler().samples(3, 9)
    for i, s in zip(range(start, stop), map(_messages, samples)):
        p, o = s.odom.pose.pose.position, s.odom.pose.pose.orientation
        assert [p.x, p.y, p.z, o.x, o.y, o.z, o.w] == block.deck[i, :7].tolist()
        a = s.accel.accel.angular
        assert [a.x, a.y, a.z] == block.deck[i, 16:].tolist()
        w = s.imu.angular_velocity
        assert [w.x, w.y, w.z] == block.imu_reading(i)[1]
        assert s.wave_elevation.point.z == block.wave_elevation[i]

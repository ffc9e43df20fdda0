"""The simulator's deck path: the numbers of an Odometry + AccelStamped pair straight to
Pinocchio (deck_frame_base_motions), checked against the older independent path from a
world-frame DeckSample through roll, pitch, yaw (base_motion), at large attitudes too.

Tolerances: both paths are a handful of float operations from the same sample (one via
the quaternion, one via the angles), so they agree to rounding, ~1e-15 of the values;
1e-12 leaves margin and still catches any sign, frame or order slip (of the size of the
values themselves).
"""

import numpy as np
import pytest

from arm_deck_samples import deck_sample, random_deck
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.deck_trajectory import DeckTrajectory
from arm_dynamics_pkg.moving_base_dynamics import (
    BaseMotion,
    base_motion,
    deck_frame_base_motions,
    ship_motion_problem,
)
from ship_motion_pkg.deck_messages import motion_to_fields

TOLERANCE = 1e-12
ATTITUDES = [
    (0.0, 0.0, np.pi - 1e-9),
    (0.0, 0.0, -np.pi + 1e-9),
    (0.3, np.pi / 2 - 1e-6, 1.0),
    (-1.2, -np.pi / 2 + 1e-6, -2.5),
    (np.pi - 1e-9, 0.4, 0.2),
    (0.1, -0.2, 3.0),
]


def _samples():
    rng = np.random.default_rng(11)
    samples = [random_deck(rng) for _ in range(40)]
    for rpy in ATTITUDES:
        sample = random_deck(rng)
        samples.append(
            deck_sample(
                sample.position,
                rpy,
                sample.linear_velocity,
                sample.angular_velocity,
                sample.linear_acceleration,
                sample.angular_acceleration,
            )
        )
    return samples


def _numbers(sample):
    one = type(
        "One",
        (),
        {
            name: np.asarray(getattr(sample, name)).reshape(1, 3)
            for name in (
                "position",
                "orientation_rpy",
                "linear_velocity",
                "angular_velocity",
                "linear_acceleration",
                "angular_acceleration",
            )
        },
    )
    return motion_to_fields(one)[0].tolist()


def test_message_numbers_give_the_base_motion_of_the_angles_path():
    samples = _samples()
    for sample, fields in zip(samples, deck_frame_base_motions([_numbers(sample) for sample in samples])):
        angles = base_motion(sample)
        np.testing.assert_allclose(fields.rotation, angles.rotation, rtol=0, atol=TOLERANCE)
        # q and -q are one rotation; the messages carry quaternion_from_rpy's sign
        sign = np.sign(fields.configuration[6] * angles.configuration[6]) or 1.0
        np.testing.assert_allclose(
            fields.configuration[3:] * sign, angles.configuration[3:], rtol=0, atol=TOLERANCE
        )
        np.testing.assert_allclose(fields.configuration[:3], angles.configuration[:3], rtol=0, atol=TOLERANCE)
        scale = 1.0 + np.abs(angles.twist).max() + np.abs(angles.acceleration).max()
        np.testing.assert_allclose(fields.twist, angles.twist, rtol=0, atol=TOLERANCE * scale)
        np.testing.assert_allclose(fields.acceleration, angles.acceleration, rtol=0, atol=TOLERANCE * scale)
        assert np.linalg.det(fields.rotation) == pytest.approx(1.0, abs=TOLERANCE)


def test_a_block_converts_each_row_to_the_bits_it_has_alone():
    rows = [_numbers(sample) for sample in _samples()]
    block = deck_frame_base_motions(rows)
    for row, together in zip(rows, block):
        (alone,) = deck_frame_base_motions([row])
        for name in BaseMotion.__slots__:
            assert np.array_equal(getattr(alone, name), getattr(together, name)), name


def test_the_buffer_converts_what_it_holds_ahead_with_the_stamp_asked_for():
    rows = [_numbers(sample) for sample in _samples()]
    buffer = DeckTrajectory()
    for i, row in enumerate(rows[:-1]):
        buffer.add_message_fields(i, row)
    first = buffer.base(3)
    converted = [buffer._held[i].base for i in range(len(rows) - 1)]
    assert converted[:3] == [None] * 3 and None not in converted[3:]  # the stamp asked and those after it
    assert buffer.base(3) is first and buffer.base(7) is converted[7]
    buffer.add_message_fields(len(rows) - 1, rows[-1])  # a later arrival is converted when asked for
    (alone,) = deck_frame_base_motions([rows[-1]])
    assert np.array_equal(buffer.base(len(rows) - 1).acceleration, alone.acceleration)


def test_joint_accelerations_and_tip_pose_are_those_of_the_deck_sample():
    arm = load_arm({})
    rng = np.random.default_rng(5)
    for sample in _samples():
        q, v, tau = rng.uniform(-1.0, 1.0, 3), rng.normal(size=3), rng.normal(size=3) * 3000.0
        buffer = DeckTrajectory()
        buffer.add_message_fields(0, _numbers(sample))
        base = buffer.base(0)
        reference = arm.forward_dynamics(q, v, tau, sample)  # the public API, from the DeckSample
        np.testing.assert_allclose(
            arm.dynamics.joint_accelerations(q, v, tau, base),
            reference,
            rtol=0,
            atol=TOLERANCE * (1.0 + np.abs(reference).max()),
        )
        # The tip: fixed-base FK composed with the deck pose (the simulator's tip_poses)
        # against the floating-base model's own placement on the DeckSample.
        relative, relative_rotation = arm.dynamics.tip_in_deck(q)
        world = base.configuration[:3] + base.rotation @ relative
        position, rotation = arm.dynamics.tip_placement(q, base_motion(sample))
        np.testing.assert_allclose(world, position, rtol=0, atol=TOLERANCE * 10)
        np.testing.assert_allclose(base.rotation @ relative_rotation, rotation, rtol=0, atol=TOLERANCE)
        # and the DeckSample the buffer makes of the numbers when asked is the sample itself;
        # that goes back through roll, pitch, yaw, which 1e-6 rad from gimbal lock are
        # conditioned eps / 1e-6 ~ 1e-10 (the reason the simulator no longer takes that path).
        for name in ("position", "linear_velocity", "angular_velocity", "linear_acceleration"):
            np.testing.assert_allclose(
                getattr(buffer.sample(0), name), getattr(sample, name), rtol=0, atol=1e-9
            )


def test_ship_motion_problems_are_named_and_good_numbers_pass():
    good = _numbers(_samples()[0])
    assert ship_motion_problem(good) is None
    scaled = list(good)
    scaled[3:7] = [2.0 * x for x in good[3:7]]
    assert "unit quaternion" in ship_motion_problem(scaled)
    for bad in (float("nan"), float("inf")):
        broken = list(good)
        broken[10] = bad
        assert ship_motion_problem(broken) == "non-finite numbers"
    huge = list(good)
    huge[0] = huge[1] = 1e308  # finite, though their sum overflows
    assert ship_motion_problem(huge) is None

"""Deck motion: exact derivatives, ω from roll/pitch/yaw, lever arm, regular mode, seeds."""

import dataclasses
import math

import numpy as np
import pytest
from shipsim_common.parameter_spec import ParameterError

from ship_motion_pkg import DeckSample, deck_motion
from shipsim_common.rotations import rotation_matrix
from ship_motion_pkg.deck_motion import DeckMotionModel


class LargeMotionResponse:
    """A stand-in ship whose every DOF responds strongly (rotations of ~0.3 rad), so the
    nonlinear rpy → ω kinematics and the lever arm are exercised; smooth in ω."""

    def transfer(self, omega, relative_heading, speed):
        omega = np.asarray(omega, dtype=float)
        gains = np.array([0.4, 0.3 + 0.2j, 1.0, 0.25j, 0.2 - 0.1j, 0.15])
        return gains[None, :] * (1.0 + 0.1j * omega[:, None])


SHORT_CRESTED = {
    "sea_state": 6,
    "direction_count": 6,
    "component_count": 40,
    "seed": 7,
    "mount_offset": [12.0, -3.0, 5.0],
    "ship_speed": 5.0,
    "wave_heading": 2.5,
}


def large_motion(t, **extra):
    return deck_motion({**SHORT_CRESTED, **extra}, t, response=LargeMotionResponse())


def central_difference(values, h):
    return (values[2::3] - values[0::3]) / (2.0 * h)


def stencil(times, h):
    """Times t−h, t, t+h for each t, interleaved, so one evaluation gives all three."""
    return (times[:, None] + np.array([-h, 0.0, h])[None, :]).ravel()


H = 1e-4
# Central differences err by h²/6·|x'''|: with |x'''| ≲ 10 (units/s³) for these motions that
# is ~2e-8, and rounding adds eps·|x|/h ≈ 1e-11; 1e-6 leaves margin and still catches any
# wrong term (which would be of the size of the signal, ~0.1-1).
TOLERANCE = 1e-6


def test_rates_and_accelerations_are_derivatives_of_the_records():
    times = np.linspace(0.0, 60.0, 301)
    motion = large_motion(stencil(times, H))
    middle = slice(1, None, 3)
    assert np.max(np.abs(motion.orientation_rpy)) > 0.2  # the test needs large angles
    np.testing.assert_allclose(
        central_difference(motion.position, H), motion.linear_velocity[middle], atol=TOLERANCE
    )
    np.testing.assert_allclose(
        central_difference(motion.linear_velocity, H), motion.linear_acceleration[middle], atol=TOLERANCE
    )
    np.testing.assert_allclose(
        central_difference(motion.angular_velocity, H), motion.angular_acceleration[middle], atol=TOLERANCE
    )


def test_angular_velocity_is_the_skew_part_of_rdot_rt():
    times = np.linspace(0.0, 60.0, 301)
    motion = large_motion(stencil(times, H))
    rotation = rotation_matrix(motion.orientation_rpy)
    rdot = (rotation[2::3] - rotation[0::3]) / (2.0 * H)
    w = rdot @ np.swapaxes(rotation[1::3], -1, -2)
    skew = 0.5 * (w - np.swapaxes(w, -1, -2))
    omega = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=-1)
    np.testing.assert_allclose(omega, motion.angular_velocity[1::3], atol=TOLERANCE)
    # The rpy rates differ from ω at these angles: the check above would see a mix-up.
    rpy_rate = central_difference(motion.orientation_rpy, H)
    assert np.max(np.abs(rpy_rate - omega)) > 100 * TOLERANCE


def test_lever_arm_of_pure_pitch_gives_the_rigid_body_heave_and_surge():
    amplitude, period, offset = 0.1, 7.0, np.array([30.0, 0.0, 4.0])
    params = {
        "motion_model": "regular",
        "regular_amplitudes": [0, 0, 0, 0, amplitude, 0],
        "regular_periods": [1, 1, 1, 1, period, 1],
        "mount_offset": list(offset),
    }
    t = np.linspace(0.0, 20.0, 401)
    motion = deck_motion(params, t)
    w = 2.0 * math.pi / period
    theta, dtheta, ddtheta = (
        amplitude * np.sin(w * t),
        amplitude * w * np.cos(w * t),
        -amplitude * w * w * np.sin(w * t),
    )
    length, height = offset[0], offset[2]
    # Bow-down pitch about y: the point (L, 0, h) goes to (L cos θ + h sin θ, 0, −L sin θ + h cos θ).
    x = length * np.cos(theta) + height * np.sin(theta)
    z = -length * np.sin(theta) + height * np.cos(theta)
    dx, dz = dtheta * z, -dtheta * x
    ddx, ddz = ddtheta * z - dtheta**2 * x, -ddtheta * x - dtheta**2 * z
    zero = np.zeros_like(t)
    np.testing.assert_allclose(motion.position, np.stack([x, zero, z], 1), atol=1e-12)
    np.testing.assert_allclose(motion.linear_velocity, np.stack([dx, zero, dz], 1), atol=1e-12)
    np.testing.assert_allclose(motion.linear_acceleration, np.stack([ddx, zero, ddz], 1), atol=1e-12)
    np.testing.assert_allclose(motion.angular_velocity, np.stack([zero, dtheta, zero], 1), atol=1e-15)


def test_regular_mode_is_one_sinusoid_per_dof():
    amplitudes = [0.5, 0.4, 1.2, 0.1, 0.05, 0.02]
    periods = [9.0, 8.0, 6.0, 11.0, 5.0, 13.0]
    phases = [0.0, 0.3, -1.0, 2.0, 0.5, -0.2]
    t = np.linspace(0.0, 30.0, 301)
    motion = deck_motion(
        {
            "motion_model": "regular",
            "regular_amplitudes": amplitudes,
            "regular_periods": periods,
            "regular_phases": phases,
        },
        t,
    )
    expected = np.array(amplitudes) * np.sin(2 * np.pi * t[:, None] / np.array(periods) + np.array(phases))
    np.testing.assert_allclose(np.hstack([motion.position, motion.orientation_rpy]), expected, atol=1e-12)
    np.testing.assert_array_equal(motion.wave_elevation, np.zeros_like(t))


def test_same_seed_same_sea_bit_for_bit_other_seed_different():
    t = np.linspace(0.0, 100.0, 1001)
    first, again = deck_motion({"seed": 3}, t), deck_motion({"seed": 3}, t)
    other = deck_motion({"seed": 4}, t)
    for name in (
        "position",
        "orientation_rpy",
        "linear_velocity",
        "angular_velocity",
        "linear_acceleration",
        "angular_acceleration",
    ):
        np.testing.assert_array_equal(getattr(first, name), getattr(again, name))
    # Different seeds: independent phases, so the heave records differ by their own size.
    assert np.max(np.abs(first.position[:, 2] - other.position[:, 2])) > 0.5 * np.max(
        np.abs(first.position[:, 2])
    )


def test_sample_and_single_time_evaluation_agree_with_the_record():
    model = DeckMotionModel.from_parameters(SHORT_CRESTED, response=LargeMotionResponse())
    t = np.array([0.0, 3.25, 17.5])
    motion = model.evaluate(t)
    for i, time in enumerate(t):
        sample = motion.sample(i)
        assert isinstance(sample, DeckSample)
        one, elevation = model.sample_at(time)
        for name in (
            "position",
            "orientation_rpy",
            "linear_velocity",
            "angular_velocity",
            "linear_acceleration",
            "angular_acceleration",
        ):
            assert getattr(sample, name).shape == (3,)
            np.testing.assert_allclose(getattr(one, name), getattr(sample, name), rtol=1e-12, atol=1e-14)
        assert elevation == pytest.approx(motion.wave_elevation[i], abs=1e-12)
    with pytest.raises(AttributeError):
        sample.position = np.zeros(3)  # frozen


def test_grid_evaluation_is_the_same_motion_as_evaluation_at_those_times():
    # evaluate_grid factors exp(iω(t0 + k·h)) = exp(iω·t0)·exp(iω·k·h); that is exact in
    # arithmetic, so the two differ by rounding only: a few ulp of the phase ω·t (t up to
    # an hour here, ω·t ~ 1e4 rad, so ~1e-12 of the amplitude). A wrong factor (k off by
    # one, the step in ns taken as s) is off by the size of the motion itself.
    model = DeckMotionModel.from_parameters(SHORT_CRESTED, response=LargeMotionResponse())
    for start in (0.0, 3599.5):
        grid = model.evaluate_grid(start, 0.005, 300)
        direct = model.evaluate(start + 0.005 * np.arange(300))
        np.testing.assert_allclose(grid.t, direct.t, rtol=0, atol=1e-9)
        for name in (
            "position",
            "orientation_rpy",
            "linear_velocity",
            "angular_velocity",
            "linear_acceleration",
            "angular_acceleration",
            "wave_elevation",
        ):
            scale = np.max(np.abs(getattr(direct, name)))
            np.testing.assert_allclose(
                getattr(grid, name),
                getattr(direct, name),
                rtol=0,
                atol=1e-11 * scale,
                err_msg=f"{name} from t0 = {start} s",
            )


def test_contract_shapes():
    t = np.linspace(0.0, 1.0, 11)
    motion = deck_motion({}, t)
    for name in (
        "position",
        "orientation_rpy",
        "linear_velocity",
        "angular_velocity",
        "linear_acceleration",
        "angular_acceleration",
    ):
        assert getattr(motion, name).shape == (11, 3)
    np.testing.assert_array_equal(motion.t, t)


@pytest.mark.parametrize(
    "name, value",
    [
        ("significant_wave_height", -1.0),
        ("significant_wave_height", 0.0),
        ("wave_period", 0.0),
        ("sea_state", 10),
        ("component_count", 0),
        ("wave_heading", float("nan")),
        ("ship_speed", -2.0),
        ("ship_speed", float("nan")),
        ("vessel", "rowing_boat"),
        ("no_such_parameter", 1.0),
    ],
)
def test_bad_parameters_are_refused_naming_the_parameter(name, value):
    with pytest.raises(ParameterError) as error:
        deck_motion({"sea_state": -1, name: value}, np.zeros(1))
    assert error.value.name == name
    assert name in str(error.value)


def test_bad_times_are_refused():
    with pytest.raises(ValueError, match="t must be"):
        deck_motion({}, np.array([0.0, float("nan")]))


def test_rotation_is_rz_ry_rx_of_elementary_rotations_at_any_angle():
    # Attitude takes the whole angles' sines and cosines from the half angles' (double-angle
    # formulas), each within an ulp of 1, so every entry is within a few ulp of 1 of the
    # product of elementary rotations built from np.cos / np.sin (≤ 7e-16 over 1e5 random
    # attitudes), also near ±π and ±π/2; a wrong sign or formula is off by O(1).
    rng = np.random.default_rng(8)
    rpy = np.vstack(
        [rng.uniform(-np.pi, np.pi, (200, 3)), [[np.pi / 2, -np.pi / 2, 3.1], [-3.14, 1.57, -1.5708]]]
    )
    c, s = np.cos(rpy), np.sin(rpy)
    one, zero = np.ones(len(rpy)), np.zeros(len(rpy))
    rx = np.stack(
        [
            np.stack([one, zero, zero], -1),
            np.stack([zero, c[:, 0], -s[:, 0]], -1),
            np.stack([zero, s[:, 0], c[:, 0]], -1),
        ],
        -2,
    )
    ry = np.stack(
        [
            np.stack([c[:, 1], zero, s[:, 1]], -1),
            np.stack([zero, one, zero], -1),
            np.stack([-s[:, 1], zero, c[:, 1]], -1),
        ],
        -2,
    )
    rz = np.stack(
        [
            np.stack([c[:, 2], -s[:, 2], zero], -1),
            np.stack([s[:, 2], c[:, 2], zero], -1),
            np.stack([zero, zero, one], -1),
        ],
        -2,
    )
    np.testing.assert_allclose(rotation_matrix(rpy), rz @ ry @ rx, rtol=0, atol=2e-15)


def test_a_motion_carries_the_attitude_of_its_own_orientation():
    # The model hands its Attitude on (the IMU and the messages use its trigonometry); one
    # carried over from other angles (dataclasses.replace) is recomputed, not kept.
    motion = large_motion(np.linspace(0.0, 10.0, 21))
    np.testing.assert_array_equal(
        rotation_matrix(motion.orientation_rpy), np.moveaxis(motion.attitude.matrix, (0, 1), (-2, -1))
    )
    turned = dataclasses.replace(motion, orientation_rpy=motion.orientation_rpy[::-1].copy())
    np.testing.assert_array_equal(
        np.moveaxis(turned.attitude.matrix, (0, 1), (-2, -1)), rotation_matrix(motion.orientation_rpy[::-1])
    )

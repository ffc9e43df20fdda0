"""IMU: specific force reads +g up at rest, in deck axes; bias, noise, latency, seeds."""

import math

import numpy as np
import pytest
from shipsim_common.parameter_spec import resolve

from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

G = 9.80665
ROLL, ROLL_PERIOD = 0.3, 9.0


def regular(amplitudes, periods=(6.0,) * 6):
    return DeckMotionModel.from_parameters(
        {"motion_model": "regular", "regular_amplitudes": list(amplitudes), "regular_periods": list(periods)}
    )


def test_at_rest_it_reads_plus_g_up_and_no_rotation():
    readings = ImuModel(G).read(regular([0.0] * 6), np.linspace(0.0, 10.0, 11))
    np.testing.assert_array_equal(readings.specific_force, np.tile([0.0, 0.0, G], (11, 1)))
    np.testing.assert_array_equal(readings.angular_velocity, np.zeros((11, 3)))
    np.testing.assert_array_equal(readings.orientation, np.tile([0.0, 0.0, 0.0, 1.0], (11, 1)))


def test_pure_roll_tilts_gravity_into_the_deck_y_axis():
    # Rolling about the reference point: no translation, so the deck feels gravity only,
    # rotated into deck axes: Rx(φ)ᵀ (0, 0, g) = (0, g sin φ, g cos φ).
    t = np.linspace(0.0, 20.0, 201)
    readings = ImuModel(G).read(regular([0, 0, 0, ROLL, 0, 0], [1, 1, 1, ROLL_PERIOD, 1, 1]), t)
    w = 2 * math.pi / ROLL_PERIOD
    phi = ROLL * np.sin(w * t)
    np.testing.assert_allclose(
        readings.specific_force, np.stack([0 * t, G * np.sin(phi), G * np.cos(phi)], 1), atol=1e-12
    )
    np.testing.assert_allclose(
        readings.angular_velocity, np.stack([ROLL * w * np.cos(w * t), 0 * t, 0 * t], 1), atol=1e-14
    )


def test_heave_acceleration_adds_to_gravity():
    t = np.linspace(0.0, 12.0, 121)
    readings = ImuModel(G).read(regular([0, 0, 2.0, 0, 0, 0], [1, 1, 6.0, 1, 1, 1]), t)
    w = 2 * math.pi / 6.0
    np.testing.assert_allclose(readings.specific_force[:, 2], G - 2.0 * w * w * np.sin(w * t), atol=1e-12)


def test_bias_noise_and_latency():
    model = regular([0.1, 0.0, 1.0, 0.05, 0.02, 0.0])
    t = np.linspace(0.0, 200.0, 20001)
    ideal = ImuModel(G).read(model, t - 0.25)
    noisy = ImuModel(
        G,
        accel_noise=0.05,
        gyro_noise=0.002,
        accel_bias=(0.1, -0.2, 0.3),
        gyro_bias=(0.01, 0.0, -0.01),
        latency=0.25,
        seed=9,
    ).read(model, t)
    np.testing.assert_array_equal(noisy.t, t)
    force_error = noisy.specific_force - ideal.specific_force
    rate_error = noisy.angular_velocity - ideal.angular_velocity
    # 20001 samples: the sample mean is within 4σ/√n ≈ 0.0014 (accel) of the bias and the
    # sample standard deviation within ~2 % of σ (4 standard errors of 0.5 %).
    np.testing.assert_allclose(force_error.mean(0), [0.1, -0.2, 0.3], atol=4 * 0.05 / math.sqrt(len(t)))
    np.testing.assert_allclose(rate_error.mean(0), [0.01, 0.0, -0.01], atol=4 * 0.002 / math.sqrt(len(t)))
    np.testing.assert_allclose(force_error.std(0), 0.05, rtol=0.02)
    np.testing.assert_allclose(rate_error.std(0), 0.002, rtol=0.02)
    np.testing.assert_array_equal(noisy.orientation, ideal.orientation)


def test_noise_is_seeded_and_independent_of_batching():
    model = regular([0.1, 0.0, 1.0, 0.05, 0.02, 0.0])
    t = np.linspace(0.0, 1.0, 50)
    whole = ImuModel(G, accel_noise=0.1, gyro_noise=0.01, seed=4).read(model, t)
    batched = ImuModel(G, accel_noise=0.1, gyro_noise=0.01, seed=4)
    parts = [batched.read(model, t[:7]), batched.read(model, t[7:8]), batched.read(model, t[8:])]
    np.testing.assert_array_equal(np.vstack([p.specific_force for p in parts]), whole.specific_force)
    np.testing.assert_array_equal(np.vstack([p.angular_velocity for p in parts]), whole.angular_velocity)
    other = ImuModel(G, accel_noise=0.1, gyro_noise=0.01, seed=5).read(model, t)
    assert not np.any(other.specific_force == whole.specific_force)


def test_from_parameters_uses_the_imu_parameters():
    params = resolve(
        SEA_STATE_PARAMETERS, {"imu_accel_bias": [0.0, 0.0, 1.5], "gravity": 9.0, "imu_latency": 0.5}
    )
    imu = ImuModel.from_parameters(params)
    reading = imu.read(regular([0.0] * 6), [0.0])
    assert reading.specific_force[0] == pytest.approx([0.0, 0.0, 10.5], abs=1e-15)
    assert imu.latency == 0.5

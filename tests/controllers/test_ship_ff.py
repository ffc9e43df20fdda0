"""ship_ff: exact feedforward of the deck motion (Eq. 21) and the deck
sample estimated from the IMU."""

import numpy as np
import pytest

from arm_dynamics_pkg import load_arm
from controllers_pkg.deck_estimation import ImuDeckEstimator
from controllers_pkg.laws import make_law
from ship_motion_pkg.deck_motion import DeckMotionModel, DeckSample
from ship_motion_pkg.imu_model import ImuModel

SEA = {"sea_state": 5, "wave_heading": 2.4, "ship_speed": 4.0, "mount_offset": [20.0, 3.0, 6.0]}


@pytest.fixture(scope="module")
def arm():
    return load_arm({"payload_mass": 226.8})


def test_with_the_true_deck_sample_only_the_residual_pd_is_left(arm):
    # Eq. (21) with tau = h + M (a e + d e'): q'' = a e + d e' whatever the deck does. The law
    # gets h from Pinocchio's RNEA; forward_dynamics solves with the ABA: independent paths.
    law = make_law("ship_ff", {}, arm)
    a, d = law.rate_stiffness, law.rate_damping
    model = DeckMotionModel.from_parameters(SEA)
    rng = np.random.default_rng(11)
    target = np.array([0.2, 0.1, -0.3])
    law.set_target(target)
    for t in rng.uniform(0, 300, 20):
        sample, _ = model.sample_at(t)
        q = target + rng.normal(0, 0.05, 3)
        v = rng.normal(0, 0.3, 3)
        law.start(t, q, v)  # no integral
        tau = law.update(t, q, v, sample)
        expected = a * (target - q) - d * v
        accelerations = arm.forward_dynamics(q, v, tau, sample)
        assert np.allclose(accelerations, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_without_feedforward_the_deck_motion_comes_through(arm):
    law = make_law("ship_ff", {"feedforward": False}, arm)
    sample, _ = DeckMotionModel.from_parameters(SEA).sample_at(17.0)
    q = np.array([0.2, 0.1, -0.3])
    law.set_target(q)
    residual = arm.forward_dynamics(q, np.zeros(3), law.update(0.0, q, np.zeros(3), sample), sample)
    assert np.max(np.abs(residual)) > 1e-3  # the deck's acceleration moves the arm


@pytest.mark.slow
def test_the_imu_estimate_recovers_the_deck_sample():
    model = DeckMotionModel.from_parameters(SEA)
    imu = ImuModel(9.80665)  # noiseless, no bias, no latency
    t = np.arange(0.0, 120.0, 0.005)
    readings = imu.read(model, t)
    truth = model.evaluate(t)
    estimator = ImuDeckEstimator(9.80665, 3.0)
    estimates = [
        estimator.update(*values)
        for values in zip(t, readings.orientation, readings.angular_velocity, readings.specific_force)
    ]
    for field in ("orientation_rpy", "angular_velocity", "linear_acceleration"):
        estimate = np.array([getattr(e, field) for e in estimates])
        assert np.allclose(estimate, getattr(truth, field), atol=1e-9), field
    # The angular acceleration is a filtered derivative: its group delay 2 / w_c = 0.11 s at
    # 3 Hz against wave frequencies ~0.8 rad/s leaves ~10 % of it (after the 2 s start-up).
    alpha = np.array([e.angular_acceleration for e in estimates])[400:]
    true_alpha = truth.angular_acceleration[400:]
    error = np.sqrt(np.mean((alpha - true_alpha) ** 2)) / np.sqrt(np.mean(true_alpha**2))
    assert error < 0.15
    # Not measured by an IMU, and not needed by the arm's dynamics: zero.
    assert all(
        isinstance(e, DeckSample) and not e.position.any() and not e.linear_velocity.any()
        for e in estimates[:3]
    )


def _rate_derivative_estimates(cutoff_hz, t, rate):
    """dω_x/dt the estimator gives for a level deck rolling at the rates `rate` (rad/s) at times `t`."""
    estimator = ImuDeckEstimator(9.80665, cutoff_hz)
    return np.array(
        [
            estimator.update(
                when, (0.0, 0.0, 0.0, 1.0), (omega, 0.0, 0.0), (0.0, 0.0, 9.80665)
            ).angular_acceleration[0]
            for when, omega in zip(t, rate)
        ]
    )


@pytest.mark.parametrize("spacing", ["regular", "irregular"])
@pytest.mark.parametrize("cutoff_hz", [5.0, 30.0, 200.0])
def test_the_rate_derivative_is_the_critically_damped_filter_of_the_true_one(cutoff_hz, spacing):
    # A 1 Hz roll rate A sin(W t) sampled at 200 Hz (or at random 1-8 ms spacings). The filter
    # w^2 s / (s + w)^2 turns it into A W w^2 / (w^2 + W^2) cos(W t - 2 atan(W / w)).
    amplitude, frequency, cutoff = 0.05, 2 * np.pi * 1.0, 2 * np.pi * cutoff_hz
    steps = (
        np.full(600, 0.005) if spacing == "regular" else np.random.default_rng(3).uniform(0.001, 0.008, 600)
    )
    t = np.concatenate([[0.0], np.cumsum(steps)])
    estimate = _rate_derivative_estimates(cutoff_hz, t, amplitude * np.sin(frequency * t))
    expected = (
        amplitude
        * frequency
        * cutoff**2
        / (cutoff**2 + frequency**2)
        * np.cos(frequency * t - 2 * np.arctan(frequency / cutoff))
    )
    # The estimator is exact for the rate interpolated linearly between readings, which is
    # off the sine by at most A (W h)^2 / 8 (h the longest spacing); through the derivative
    # filter, whose impulse response w^2 (1 - w t) e^{-w t} has L1 norm 2 w / e, that is at
    # most 2 w / e * A (W h)^2 / 8. The start (r = w(0), r' = 0) decays as (1 + w t) e^{-w t}:
    # below 1e-12 after 1 s at 5 Hz.
    bound = 2 * cutoff / np.e * amplitude * (frequency * steps.max()) ** 2 / 8
    settled = t >= 1.0
    assert np.max(np.abs(estimate - expected)[settled]) <= bound
    # The bound is 0.2 % of the derivative's amplitude at 5 Hz, 4.6 % at 200 Hz with 8 ms gaps:
    # the 5 Hz filter's 4 % gain and 23 deg phase, or an unstable or mis-scaled one, fail.
    assert bound < 0.05 * amplitude * frequency


def test_time_going_back_restarts_the_rate_filter():
    t = np.array([0.0, 0.01, 0.02, 0.01])
    estimates = _rate_derivative_estimates(5.0, t, [0.0, 0.1, 0.2, 0.3])
    assert estimates[2] > 0.0 and estimates[3] == 0.0


def test_the_actuator_lag_option_leads_the_feedforward_through_a_lagged_actuator(arm):
    """Through a first-order actuator lag T (10 Hz force loop), the led feedforward's
    applied torque follows h far closer than the plain one (error O((wT)^2) vs O(wT))."""
    lag, dt = 1.0 / (2 * np.pi * 10.0), 0.01
    model = DeckMotionModel.from_parameters(SEA)
    q = np.array([0.0, 0.3, 0.2])
    errors = {}
    for option in (0.0, lag):
        law = make_law("ship_ff", {"actuator_lag": option}, arm)
        law.set_target(q)
        applied, worst = None, 0.0
        decay = np.exp(-dt / lag)
        for k in range(600):
            t = k * dt
            sample, _ = model.sample_at(t)
            command = law.update(t, q, np.zeros(3), sample)  # at the target: the feedforward alone
            # The exact response of 1/(1 + T s) to the command held over the step.
            applied = command if applied is None else decay * applied + (1.0 - decay) * command
            if k > 100:
                wanted = arm.bias(q, np.zeros(3), model.sample_at(t + dt)[0])
                worst = max(worst, float(np.abs(applied - wanted).max()))
        errors[option] = worst
    assert errors[lag] < errors[0.0] / 3.0, errors

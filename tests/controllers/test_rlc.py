"""Repetitive learning memory (`rlc`; paper Fig. 5, Srinivasan & Shaw 1991):
q filter, learning filter, regeneration spectrum, learning rate, fractional delay."""

import numpy as np
import pytest
from scipy.linalg import expm

from controllers_pkg.delay_line import DelayLine
from controllers_pkg.pd_design import design_pd
from controllers_pkg.repetitive_learning import RepetitiveMemory, q_filter_weights, shortest_delay

DT = 0.01
MASS = 400.0  # kg m^2: one joint of the arm, order of magnitude


def q_response(weights, omega, dt):
    j = np.arange(len(weights)) - (len(weights) - 1) // 2
    return np.exp(1j * np.outer(omega, j) * dt) @ weights


def test_q_filter_is_zero_phase_unit_dc_and_meets_its_cutoff():
    weights = q_filter_weights(5.0, DT)
    assert np.all(weights > 0) and weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(weights, weights[::-1])  # symmetric: real response, no phase inside the loop
    omega = np.linspace(0.0, np.pi / DT, 2000)
    response = q_response(weights, omega, DT)
    assert np.max(np.abs(response.imag)) < 1e-12 and np.max(np.abs(response)) <= 1.0 + 1e-12
    # Truncation at 3 sigma moves the -3 dB point by well under 1 %.
    assert abs(q_response(weights, [2 * np.pi * 5.0], DT)[0]) == pytest.approx(2**-0.5, rel=0.01)


def test_delay_line_reads_contiguous_windows_and_zeros_before_any_sample():
    line = DelayLine(5, 2)
    assert np.all(line.window(-3, 3) == 0)
    for i in range(8):
        line.push([i, -i])
    assert line.window(4, 4)[:, 0].tolist() == [4, 5, 6, 7]
    with pytest.raises(IndexError):
        line.window(2, 2)  # overwritten
    with pytest.raises(IndexError):
        line.window(6, 3)  # not yet written


def test_memory_refuses_a_delay_shorter_than_its_filters():
    shortest = shortest_delay(5.0, DT)
    assert shortest == pytest.approx((len(q_filter_weights(5.0, DT)) // 2 + 3) * DT)
    with pytest.raises(ValueError, match="shorter than the q filter"):
        RepetitiveMemory(1, DT, 0.5 * shortest, 5.0, 0.5)


def regeneration_spectrum(gains, mass, k_r, weights, omega, dt):
    """Srinivasan & Shaw's R(w) = |q (1 - b H)| for the discretised b and q of the memory
    and the delayed closed loop H from the learned torque to the error, e = -H w."""
    z = np.exp(1j * omega * dt)
    s = 1j * omega
    delay = np.exp(-s * gains.delay)
    b = k_r * (
        mass * (z - 2 + 1 / z) / dt**2 + gains.damping[0, 0] * (z - 1 / z) / (2 * dt) + gains.stiffness[0, 0]
    )
    h = delay / (mass * s**2 + (gains.stiffness[0, 0] + gains.damping[0, 0] * s) * delay)
    return np.abs(q_response(weights, omega, dt) * (1 - b * h))


@pytest.mark.parametrize("k_r", [0.3, 0.5, 1.0])
def test_regeneration_spectrum_stays_below_one_up_to_nyquist(k_r):
    gains = design_pd(np.array([[MASS]]), np.zeros((1, 1)), DT, 10.0, 60.0)
    omega = np.linspace(1e-3, np.pi / DT, 20000)
    spectrum = regeneration_spectrum(gains, MASS, k_r, q_filter_weights(5.0, DT), omega, DT)
    assert spectrum.max() < 1.0
    # Where the model holds (wave frequencies) one period takes the error down to 1 - k_r.
    low = omega < 2.0
    assert np.allclose(spectrum[low], 1 - k_r, atol=0.03)


class SampledJoint:
    """One joint M q'' = u + d under a zero-order hold of dt, integrated exactly (the
    disturbance held over each step at its mid-step value), PD from pd_design."""

    def __init__(self, dt=DT):
        self.gains = design_pd(np.array([[MASS]]), np.zeros((1, 1)), dt, 10.0, 60.0)
        continuous = np.array([[0, 1, 0], [0, 0, 1 / MASS], [0, 0, 0]])
        step = expm(continuous * dt)
        self.a, self.b = step[:2, :2], step[:2, 2]
        self.dt = dt

    def run(self, disturbance, duration, memory=None, delay=None):
        """Errors e = 0 - q at every step."""
        x = np.zeros(2)
        errors = []
        if memory is not None:
            memory.set_learning_filter([[MASS]], self.gains.damping, self.gains.stiffness)
            memory.reset(np.zeros(1))
        for k in range(int(round(duration / self.dt))):
            error = -x[0]
            u = self.gains.stiffness[0, 0] * error - self.gains.damping[0, 0] * x[1]
            if memory is not None:
                u += memory.step(np.array([error]), delay)[0]
            x = self.a @ x + self.b * (u + disturbance((k + 0.5) * self.dt))
            errors.append(error)
        return np.array(errors)


def periodic_disturbance(period):
    w = 2 * np.pi / period
    return lambda t: 300.0 * np.sin(w * t) + 120.0 * np.sin(2 * w * t + 1.0) + 40.0 * np.sin(3 * w * t + 2.0)


def rms_per_period(errors, period, dt=DT):
    n = int(round(period / dt))
    return np.array([np.sqrt(np.mean(errors[i : i + n] ** 2)) for i in range(0, len(errors) - n + 1, n)])


def test_memory_learns_a_periodic_disturbance_at_the_rate_one_minus_k_r():
    joint, period = SampledJoint(), 4.0
    pd_errors = joint.run(periodic_disturbance(period), 12 * period)
    memory = RepetitiveMemory(1, DT, period, 5.0, 0.5)
    errors = joint.run(periodic_disturbance(period), 12 * period, memory, period)
    # Plain PD until the zero-phase q window (half width K samples) reaches the first sample.
    quiet = int(round(period / DT)) - len(q_filter_weights(5.0, DT)) // 2 - 1
    assert np.array_equal(errors[:quiet], pd_errors[:quiet]) and not np.array_equal(errors, pd_errors)
    pd_only, learning = rms_per_period(pd_errors, period), rms_per_period(errors, period)
    # Period 1 -> 2 -> 3: the error halves each period (R = 1 - k_r = 0.5 at these frequencies).
    assert learning[2] / learning[1] == pytest.approx(0.5, abs=0.1)
    assert learning[3] / learning[2] == pytest.approx(0.5, abs=0.1)
    assert learning[-1] < 0.01 * pd_only[-1]


def test_fractional_delay_learns_a_period_that_is_not_a_whole_number_of_samples():
    joint, period = SampledJoint(), 4.005  # 400.5 samples
    disturbance = periodic_disturbance(period)
    pd_only = rms_per_period(joint.run(disturbance, 15 * period), period)[-1]
    residual = {}
    for delay in (period, 4.0, 4.01):
        memory = RepetitiveMemory(1, DT, 4.1, 5.0, 0.5)
        residual[delay] = (
            rms_per_period(joint.run(disturbance, 15 * period, memory, delay), period)[-1] / pd_only
        )
    assert residual[period] < 0.01  # measured 0.34 %: the q filter's loss at the harmonics
    # Rounding the delay to a whole sample leaves a phase error of w * dt / 2 at the fundamental
    # (0.8 % of it; measured 1.9 % residual with the harmonics).
    assert residual[4.0] > 3 * residual[period] and residual[4.01] > 3 * residual[period]


def test_retention_turns_the_memory_into_a_one_period_predictor():
    # With k_r = 1 and retention rho the memory holds w(t) = -rho d(t - T) (laws.adaptive_rlc):
    # a disturbance that repeats exactly is then cancelled to 1 - rho of the PD's error.
    joint, period = SampledJoint(), 2.0
    pd_only = rms_per_period(joint.run(periodic_disturbance(period), 8 * period), period)[-1]
    for rho in (0.0, 0.5, 1.0):
        memory = RepetitiveMemory(1, DT, period, 5.0, 1.0)

        class Retaining:
            set_learning_filter, reset = memory.set_learning_filter, memory.reset

            def step(self, error, delay, memory=memory, rho=rho):
                return memory.step(error, delay, retention=rho)

        residual = rms_per_period(
            joint.run(periodic_disturbance(period), 8 * period, Retaining(), period), period
        )
        # 3 % for the q filter's loss at the harmonics and the discretised b.
        assert residual[-1] / pd_only == pytest.approx(1 - rho, abs=0.03)

"""adaptive_rlc's on-line period and periodicity (`adaptive_rlc`)."""

import numpy as np
import pytest

from controllers_pkg.disturbance_period import DisturbancePeriodEstimator

DT = 0.01


def feed(estimator, signal, times):
    return np.array([estimator.update(signal(t)) for t in times])


def test_regular_waves_give_their_exact_period_and_periodicity_one():
    period = 7.3
    w = 2 * np.pi / period
    # Three channels in different phases plus a harmonic, and an offset (an accelerometer bias).
    signal = lambda t: np.array(
        [np.sin(w * t), 0.5 * np.cos(w * t + 0.3) + 0.2 * np.sin(2 * w * t), 0.1 + np.sin(w * t + 2)]
    )
    estimator = DisturbancePeriodEstimator(3, DT, 6.0, 2.0, 20.0, 60.0)
    out = feed(estimator, signal, np.arange(0, 60, DT))
    assert out[int(5 / DT), 0] == 6.0  # before a lag's worth of averages: the initial period
    # The difference function of a periodic signal is exactly zero at its period, so only the
    # parabola through 0.1 s samples limits the estimate: ~(w 0.1)^2 / 24 relative.
    assert out[-1, 0] == pytest.approx(period, abs=2e-3)
    assert out[-1, 1] == pytest.approx(1.0, abs=1e-3)


def test_the_fundamental_is_found_not_a_multiple():
    # Regular waves are periodic at every multiple of their period too; the first is the one to learn.
    w = 2 * np.pi / 5.0
    estimator = DisturbancePeriodEstimator(1, DT, 12.0, 2.0, 20.0, 60.0)
    out = feed(
        estimator, lambda t: np.array([np.sin(w * t) + 0.6 * np.sin(2 * w * t + 1)]), np.arange(0, 50, DT)
    )
    assert out[-1, 0] == pytest.approx(5.0, abs=2e-3)


def test_white_noise_has_no_periodicity():
    rng = np.random.default_rng(3)
    estimator = DisturbancePeriodEstimator(2, DT, 6.0, 2.0, 20.0, 60.0)
    out = feed(estimator, lambda t: rng.standard_normal(2), np.arange(0, 120, DT))
    # Block means of white noise are independent: rho estimates scatter ~1/sqrt(600 blocks) around 0.
    assert out[-1, 1] < 0.2


def test_a_random_narrowband_sea_gives_its_peak_period_and_partial_periodicity():
    # 60 random-phase components around 8 s: the autocorrelation at lag 8 s is that of the spectrum.
    rng = np.random.default_rng(5)
    omegas = rng.normal(2 * np.pi / 8.0, 0.06, 60)
    phases = rng.uniform(0, 2 * np.pi, 60)
    estimator = DisturbancePeriodEstimator(1, DT, 6.0, 2.0, 20.0, 120.0)
    out = feed(estimator, lambda t: np.array([np.sum(np.sin(omegas * t + phases))]), np.arange(0, 400, DT))
    # Gaussian spectrum of width s: rho(tau) = exp(-s^2 tau^2 / 2) cos(w0 tau) -> 0.89 at 8 s;
    # a finite record scatters it by ~0.1.
    assert out[-1, 0] == pytest.approx(8.0, abs=0.4)
    assert out[-1, 1] == pytest.approx(np.exp(-(0.06**2) * 8.0**2 / 2), abs=0.1)


def test_the_estimate_follows_a_drifting_period():
    # A chirp whose period drifts from 6 s to 8 s over 10 min; with a 60 s averaging the
    # estimate lags by about the averaging time: 60 s * 2 s / 600 s = 0.2 s of period.
    duration = 600.0
    period_at = lambda t: 6.0 + 2.0 * t / duration
    # phase = integral of 2 pi / T(t) dt, T linear in t.
    phase = lambda t: 2 * np.pi * duration / 2.0 * np.log(period_at(t) / 6.0)
    estimator = DisturbancePeriodEstimator(1, DT, 6.0, 2.0, 20.0, 60.0)
    times = np.arange(0, duration, DT)
    out = feed(estimator, lambda t: np.array([np.sin(phase(t))]), times)
    late = times > 120
    assert np.max(np.abs(out[late, 0] - period_at(times[late]))) < 0.3
    assert out[-1, 0] > 7.5

"""Spectra: Bretschneider (Eq. 1) for each period kind, Pierson–Moskowitz, JONSWAP; Table 1."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from ship_motion_pkg.waves.sea_states import sea_state
from ship_motion_pkg.waves.spectra import (
    bretschneider_spectrum,
    characteristic_periods,
    jonswap_spectrum,
    pierson_moskowitz_spectrum,
)

G = 9.80665


def integral(spectrum, order=0):
    """∫ ωⁿ S dω by quadrature on a log grid split at the peak (independent of spectral_moment)."""
    wp = spectrum.peak_frequency
    f = lambda w: w**order * spectrum.density(w)  # noqa: E731
    return sum(
        integrate.quad(f, a, b, epsabs=0, epsrel=1e-12, limit=500)[0]
        for a, b in [(1e-3 * wp, wp), (wp, 10 * wp), (10 * wp, np.inf)]
    )


def peak_of(spectrum, low, high):
    found = optimize.minimize_scalar(
        lambda w: -spectrum.density(w), bounds=(low, high), method="bounded", options={"xatol": 1e-12}
    )
    return found.x


@pytest.mark.parametrize("kind", ["mean", "peak", "zero_crossing"])
@pytest.mark.parametrize("height, period", [(0.3, 2.0), (2.7, 5.9), (12.0, 14.0)])
def test_bretschneider_m0_is_h_squared_over_16(kind, height, period):
    spectrum = bretschneider_spectrum(height, period, kind)
    # quad to 1e-12; below 1e-3 ωp lies < 1e-11 of m0
    assert integral(spectrum) == pytest.approx(height**2 / 16.0, rel=1e-9)
    # the closed-form cumulative agrees with the quadrature at the peak
    assert spectrum.cumulative(spectrum.peak_frequency) == pytest.approx(
        integrate.quad(spectrum.density, 0, spectrum.peak_frequency, epsrel=1e-12)[0], rel=1e-9
    )


@pytest.mark.parametrize("kind", ["mean", "peak", "zero_crossing"])
def test_the_named_period_is_the_period_of_the_spectrum(kind):
    spectrum = bretschneider_spectrum(2.0, 7.0, kind)
    m0, m1, m2 = (integral(spectrum, n) for n in range(3))
    periods = {
        "mean": 2 * math.pi * m0 / m1,
        "zero_crossing": 2 * math.pi * math.sqrt(m0 / m2),
        "peak": 2 * math.pi / peak_of(spectrum, 0.3, 3.0),
    }
    # a flat maximum is located to ~√eps ≈ 1e-8 relative
    assert periods[kind] == pytest.approx(7.0, rel=1e-6)


@pytest.mark.parametrize("kind, a, b", [("mean", 173.0, 691.0), ("peak", 487.0, 1949.0)])
def test_the_paper_constants_belong_to_the_mean_and_peak_periods(kind, a, b):
    height, period = 3.0, 6.5
    spectrum = bretschneider_spectrum(height, period, kind)
    omega = np.linspace(0.4, 4.0, 50)
    printed = a * height**2 / period**4 / omega**5 * np.exp(-b / (period**4 * omega**4))
    # the printed constants are rounded to 3-4 digits (173 vs 172.75, 1949 vs 1948.2): 0.5 %
    # covers it where the spectrum holds its energy (≥ 1 % of the peak; far below it the
    # rounding of B is amplified by the steep exponential)
    energetic = printed >= 0.01 * printed.max()
    np.testing.assert_allclose(spectrum.density(omega)[energetic], printed[energetic], rtol=5e-3)
    # ... and the other period kind's constants are far off (the paper's "modal" mix-up)
    other = bretschneider_spectrum(height, period, "peak" if kind == "mean" else "mean")
    assert np.max(np.abs(other.density(omega) / printed - 1.0)) > 0.3


def test_pierson_moskowitz_from_wind_speed():
    wind = 15.0
    spectrum = pierson_moskowitz_spectrum(wind, G)
    omega = np.linspace(0.2, 3.0, 40)
    alpha, beta = 0.0081, 0.74
    # the textbook form S = α g²/ω⁵ exp(−β (g/(U ω))⁴)
    textbook = alpha * G**2 / omega**5 * np.exp(-beta * (G / (wind * omega)) ** 4)
    np.testing.assert_allclose(spectrum.density(omega), textbook, rtol=1e-12)
    assert spectrum.significant_height == pytest.approx(0.2092 * wind**2 / G, rel=1e-3)  # Hs ≈ 0.21 U²/g


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 7.0])
def test_jonswap_m0_peak_and_enhancement(gamma):
    height, tp = 4.0, 10.0
    spectrum = jonswap_spectrum(height, tp, "peak", gamma)
    assert integral(spectrum) == pytest.approx(height**2 / 16.0, rel=1e-8)
    assert 2 * math.pi / peak_of(spectrum, 0.3, 1.5) == pytest.approx(tp, rel=1e-6)
    grid = np.linspace(0.3, 1.5, 1201)
    pm = bretschneider_spectrum(height, tp, "peak")
    ratio = spectrum.density(spectrum.peak_frequency) / pm.density(pm.peak_frequency)
    # γ times the normalisation, which the closed-form 1 − 0.287 ln γ approximates to ~3 %
    assert ratio == pytest.approx(gamma * (1.0 - 0.287 * math.log(gamma)), rel=0.03)
    if gamma == 1.0:
        np.testing.assert_allclose(spectrum.density(grid), pm.density(grid), rtol=1e-9)


@pytest.mark.parametrize("kind", ["mean", "zero_crossing"])
def test_jonswap_period_kinds_convert_through_its_own_moments(kind):
    spectrum = jonswap_spectrum(3.0, 8.0, kind, 3.3)
    m0, m1, m2 = (integral(spectrum, n) for n in range(3))
    period = 2 * math.pi * m0 / m1 if kind == "mean" else 2 * math.pi * math.sqrt(m0 / m2)
    assert period == pytest.approx(8.0, rel=1e-7)
    assert spectrum.peak_period > 8.0


def test_characteristic_periods():
    hs, tp, t1, tz = characteristic_periods(bretschneider_spectrum(2.0, 6.0, "mean"))
    assert (hs, t1) == (pytest.approx(2.0, rel=1e-9), pytest.approx(6.0, rel=1e-8))
    assert tp == pytest.approx(6.0 * 1.2957, rel=1e-4)  # Tp/T1 = (5/4)^¼ Γ(¾)
    assert tz == pytest.approx(tp / 1.4077, rel=1e-4)  # Tp/Tz = (5π/4)^¼


@pytest.mark.parametrize(
    "make",
    [
        lambda: bretschneider_spectrum(-1.0, 6.0),
        lambda: bretschneider_spectrum(1.0, 0.0),
        lambda: bretschneider_spectrum(1.0, 6.0, "modal"),
        lambda: bretschneider_spectrum(float("nan"), 6.0),
        lambda: jonswap_spectrum(1.0, 6.0, "peak", 0.5),
        lambda: pierson_moskowitz_spectrum(0.0),
    ],
)
def test_bad_spectrum_parameters_are_refused(make):
    with pytest.raises(ValueError):
        make()


def test_table_1_midpoints_in_si():
    state = sea_state(5)  # Table 1: wind 22-24 kn, Hs 7.3-10.5 ft, T 5.4-6.4 s
    assert state.significant_height == pytest.approx(8.9 * 0.3048)
    assert state.mean_period == pytest.approx(5.9)
    assert state.wind_speed == pytest.approx(23.0 * 1852 / 3600)
    assert sea_state(0).mean_period == 0.5 and sea_state(9).significant_height == pytest.approx(72.5 * 0.3048)
    heights = [sea_state(n).significant_height for n in range(10)]
    assert heights == sorted(heights)
    for bad in (-1, 10, 2.5):
        with pytest.raises(ValueError, match="sea state"):
            sea_state(bad)

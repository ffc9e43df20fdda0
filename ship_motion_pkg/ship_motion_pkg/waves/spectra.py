"""Wave elevation spectra S(ω) [m²·s/rad] over angular frequency ω [rad/s].

More in docs/ship_motion.md (ship_motion_pkg.waves.spectra).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import integrate

PERIOD_KINDS = ("mean", "peak", "zero_crossing")

# Tp/T for each period kind of the Bretschneider shape (see the module docstring).
_BRETSCHNEIDER_PEAK_PER_PERIOD = {
    "mean": (5.0 / 4.0) ** 0.25 * math.gamma(0.75),
    "peak": 1.0,
    "zero_crossing": (5.0 * math.pi / 4.0) ** 0.25,
}
PM_ALPHA = 0.0081
PM_BETA = 0.74


def _check_positive(name, value):
    if not (value > 0.0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")


def _check_kind(period_kind):
    if period_kind not in PERIOD_KINDS:
        raise ValueError(f"period kind must be one of {', '.join(PERIOD_KINDS)}, got {period_kind!r}")


@dataclass(frozen=True)
class BretschneiderSpectrum:
    """Two-parameter Bretschneider spectrum (paper Eq. 1) of height Hs and peak period Tp."""

    significant_height: float
    peak_period: float

    def __post_init__(self):
        _check_positive("significant wave height", self.significant_height)
        _check_positive("peak period", self.peak_period)

    @property
    def peak_frequency(self):
        return 2.0 * math.pi / self.peak_period

    @property
    def _b(self):
        return 1.25 * self.peak_frequency**4

    def density(self, omega):
        """S(ω) for ω ≥ 0 (zero at ω = 0)."""
        omega = np.asarray(omega, dtype=float)
        b = self._b
        a = b * self.significant_height**2 / 4.0
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            inverse4 = 1.0 / omega**4
            value = a * inverse4 / omega * np.exp(-b * inverse4)
        return np.where(omega > 0.0, value, 0.0)

    def cumulative(self, omega):
        """∫₀^ω S dω' = m0·exp(−B/ω⁴), in closed form."""
        omega = np.asarray(omega, dtype=float)
        with np.errstate(divide="ignore", over="ignore"):
            value = self.significant_height**2 / 16.0 * np.exp(-self._b / omega**4)
        return np.where(omega > 0.0, value, 0.0)


def bretschneider_spectrum(significant_height, period, period_kind="mean"):
    """Bretschneider spectrum of Eq. 1 from Hs [m] and a period [s] of the named kind.

    `period_kind`: "mean" (T1, the paper's 173/691), "peak" (modal Tp, 487/1949) or
    "zero_crossing" (Tz); converted exactly to Tp.
    """
    _check_kind(period_kind)
    _check_positive("wave period", period)
    return BretschneiderSpectrum(significant_height, period * _BRETSCHNEIDER_PEAK_PER_PERIOD[period_kind])


def pierson_moskowitz_spectrum(wind_speed, gravity=9.80665):
    """Fully developed Pierson–Moskowitz sea for the wind speed [m/s] at 19.5 m."""
    _check_positive("wind speed", wind_speed)
    height = 2.0 * math.sqrt(PM_ALPHA / PM_BETA) * wind_speed**2 / gravity
    peak_frequency = (0.8 * PM_BETA) ** 0.25 * gravity / wind_speed
    return BretschneiderSpectrum(height, 2.0 * math.pi / peak_frequency)


def _jonswap_shape(omega_over_peak, gamma):
    """JONSWAP for Hs = 1, ωp = 1, before normalisation."""
    x = np.asarray(omega_over_peak, dtype=float)
    sigma = np.where(x <= 1.0, 0.07, 0.09)
    r = np.exp(-((x - 1.0) ** 2) / (2.0 * sigma**2))
    return BretschneiderSpectrum(1.0, 2.0 * math.pi).density(x) * gamma**r


def _integrate_shape(gamma, power):
    """∫ x^power · shape(x) dx over x = ω/ωp; the peak is split out for quad's sake."""

    def f(x):
        return x**power * _jonswap_shape(x, gamma)

    pieces = [(0.0, 0.7), (0.7, 1.0), (1.0, 1.5), (1.5, 4.0), (4.0, np.inf)]
    return sum(integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-12, limit=200)[0] for a, b in pieces)


@dataclass(frozen=True)
class JonswapSpectrum:
    """JONSWAP spectrum of height Hs, peak period Tp and peak enhancement γ ≥ 1."""

    significant_height: float
    peak_period: float
    gamma: float = 3.3
    _scale: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        _check_positive("significant wave height", self.significant_height)
        _check_positive("peak period", self.peak_period)
        if not (1.0 <= self.gamma <= 20.0):
            raise ValueError(f"JONSWAP gamma must be in [1, 20], got {self.gamma!r}")
        # Normalised so that m0 = Hs²/16 exactly.
        object.__setattr__(self, "_scale", (1.0 / 16.0) / _integrate_shape(self.gamma, 0))

    @property
    def peak_frequency(self):
        return 2.0 * math.pi / self.peak_period

    def density(self, omega):
        wp = self.peak_frequency
        x = np.asarray(omega, dtype=float) / wp
        return self._scale * self.significant_height**2 / wp * _jonswap_shape(x, self.gamma)


def jonswap_spectrum(significant_height, period, period_kind="peak", gamma=3.3):
    """JONSWAP spectrum from Hs [m] and a period [s] of the named kind, converted exactly
    (by the moments of the γ-dependent shape) to the peak period."""
    _check_kind(period_kind)
    _check_positive("wave period", period)
    if period_kind == "peak":
        ratio = 1.0
    else:
        m0, m1, m2 = (_integrate_shape(gamma, n) for n in (0, 1, 2))
        # With ωp = 1: T1 = 2π m0/m1, Tz = 2π √(m0/m2), and Tp = 2π; periods scale with 1/ωp.
        ratio = m1 / m0 if period_kind == "mean" else math.sqrt(m2 / m0)
    return JonswapSpectrum(significant_height, period * ratio, gamma)


def spectral_moment(spectrum, order):
    """m_n = ∫₀^∞ ωⁿ S(ω) dω, numerically (quadrature split around the peak)."""
    wp = spectrum.peak_frequency

    def f(omega):
        return omega**order * spectrum.density(omega)

    edges = [0.0, 0.5 * wp, wp, 1.5 * wp, 4.0 * wp, np.inf]
    return sum(
        integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-11, limit=200)[0] for a, b in zip(edges[:-1], edges[1:])
    )


def characteristic_periods(spectrum):
    """(Hs = 4√m0, Tp, T1, Tz) of `spectrum`, from its moments."""
    m0, m1, m2 = (spectral_moment(spectrum, n) for n in (0, 1, 2))
    return (
        4.0 * math.sqrt(m0),
        spectrum.peak_period,
        2.0 * math.pi * m0 / m1,
        2.0 * math.pi * math.sqrt(m0 / m2),
    )

"""The parametric (closed-form) RAOs: long- and short-wave limits, the roll resonance,
behaviour through ω_e = 0, and agreement with an independent strip-theory RAO set."""

import math

import numpy as np
import pytest
from conftest import MSS_DATA

from ship_motion_pkg.response.parametric import ParametricResponse, waterplane_coefficient_estimate
from ship_motion_pkg.response import load_ship_response
from ship_motion_pkg.vessels import VESSELS

G = 9.80665
HEADINGS = np.radians([0, 30, 60, 90, 120, 150, 180, 210, 270, 330])


@pytest.mark.parametrize("vessel", sorted(VESSELS))
@pytest.mark.parametrize("speed", [0.0, 10.0])
def test_long_waves_heave_is_one_and_pitch_and_roll_are_the_wave_slope(vessel, speed):
    """ω = 0.01 rad/s (λ = 600 km): heave → 1, pitch → i k_x, roll → −i k_y (the contract
    form of "the deck follows the surface"). Tolerances: heave and pitch 0.1 %, their
    dynamic residual being (ω_e/ω_natural)² ≤ (0.011/0.42)² = 0.07 %; roll 1 %, since its
    damping term is first order, 2ζ ω_e/ω_φ ≤ 0.2·0.011/0.42 = 0.5 %."""
    response = load_ship_response({"vessel": vessel})
    omega = np.full(HEADINGS.shape, 0.01)
    k = omega[0] ** 2 / G
    h = response.transfer(omega, HEADINGS, speed)
    np.testing.assert_allclose(h[:, 2], 1.0, atol=1e-3)
    np.testing.assert_allclose(h[:, 4], 1j * k * np.cos(HEADINGS), atol=1e-3 * k)
    np.testing.assert_allclose(h[:, 3], -1j * k * np.sin(HEADINGS), atol=1e-2 * k)


@pytest.mark.parametrize("vessel", sorted(VESSELS))
def test_short_waves_move_the_ship_little(vessel):
    """Waves a quarter of the beam long (and so ≤ 1/20 of the length) average out over
    the hull: every translation below 5 % of the long-wave value 1, every rotation below
    5 % of the wave slope k."""
    v = VESSELS[vessel]
    wavelength = v.beam / 4.0
    omega = np.full(HEADINGS.shape, math.sqrt(2 * math.pi * G / wavelength))
    k = 2 * math.pi / wavelength
    h = np.abs(load_ship_response({"vessel": vessel}).transfer(omega, HEADINGS, 5.0))
    assert h[:, :3].max() < 0.05
    assert h[:, 3:].max() < 0.05 * k


def test_heave_and_pitch_fall_from_long_to_short_head_waves():
    response = load_ship_response({"vessel": "cruiser_destroyer"})
    omega = np.array([0.1, 0.4, 0.6, 1.0, 2.0])
    h = np.abs(response.transfer(omega, math.pi, 0.0))
    k = omega**2 / G
    assert np.all(np.diff(h[:, 2]) < 0)
    assert np.all(np.diff(h[:, 4] / k) < 0)
    assert h[-1, 2] < 1e-3 and h[-1, 4] < 1e-3 * k[-1]


@pytest.mark.parametrize("vessel", ["frigate", "aircraft_carrier", "coastal_patrol"])
@pytest.mark.parametrize("damping", [0.05, 0.1, 0.2])
def test_roll_peaks_at_the_natural_roll_period_with_a_height_set_by_damping(vessel, damping):
    """Beam seas, zero speed. Natural frequency ω_φ = √(g GM)/(0.4 B) from GM and beam.
    The roll RAO is the wave slope k(ω) ∝ ω² times the oscillator 1/(1 − r² + 2iζr), so
    k·|H_osc| ∝ r²/|1 − r² + 2iζr| peaks at r = 1/√(1 − 2ζ²) (1.003–1.04 for these ζ);
    the beam-wise averaging of the slope, falling with ω, can only move the peak below
    that, and not below resonance within 0.2 %. The height is at most k_φ/(2ζ√(1 − ζ²)),
    k_φ = ω_φ²/g (the maximum of k_φ r²/|1 − r² + 2iζr|), and at least 95 % of it (the
    averaging costs < 5 % for waves 5–20 beams long at resonance)."""
    v = VESSELS[vessel]
    response = load_ship_response({"vessel": vessel, "roll_damping_ratio": damping})
    natural = math.sqrt(G * v.metacentric_height) / (0.4 * v.beam)
    omega = np.linspace(0.5 * natural, 1.5 * natural, 20001)
    roll = np.abs(response.transfer(omega, math.pi / 2, 0.0)[:, 3])
    peak = roll.argmax()
    assert 0.998 <= omega[peak] / natural <= 1.0 / math.sqrt(1.0 - 2.0 * damping**2) + 1e-4
    bound = natural**2 / G / (2.0 * damping * math.sqrt(1.0 - damping**2))
    assert 0.95 * bound <= roll[peak] <= bound
    assert 2 * math.pi / natural == pytest.approx(v.roll_period, rel=1e-12)


def test_transfer_is_finite_and_continuous_through_zero_encounter_frequency():
    """Following seas at 10 m/s: ω_e = 0 at ω = g/V. The wave damping b ∝ 1/|ω_e|³ is
    multiplied by A² ∝ ω_e⁴, so the RAOs stay finite and change smoothly across it."""
    response = load_ship_response({"vessel": "frigate"})
    speed = 10.0
    crossing = G / speed
    omega = crossing + np.array([-1e-4, 0.0, 1e-4])
    h = response.transfer(omega, 0.0, speed)
    assert np.all(np.isfinite(h))
    np.testing.assert_allclose(h[0], h[2], atol=1e-3)
    np.testing.assert_allclose(h[1], 0.5 * (h[0] + h[2]), atol=1e-3)


@pytest.mark.parametrize("speed", [0.0, 8.0])
def test_a_box_hull_has_the_closed_form_heave_and_pitch_of_jensen_mansour_olsen(speed):
    """JMO (Ocean Eng. 31, 2004) give, for a box L × B × T in head seas (α = ω_e/ω,
    k = ω²/g, κ = e^{−kT}, q = kL/2, A = 2 sin(½kBα²) e^{−kTα²}):
        f = √((1 − kT)² + (A²/(kBα³))²),  η = 1/√((1 − 2kTα²)² + (A²/(kBα²))²),
        |heave| = κ f η |sin q|/q,  |pitch| = κ f η · 24|sin q − q cos q|/((kL)² L).
    C_wp = C_b = 0.999 makes the hull a box, except that the sections are interpolated
    linearly between 2 × 48 stations, so each end tapers over one panel, L/96: that
    removes ~1 % of the waterplane, more of its inertia, so heave is held to 0.02 and
    pitch to 0.02·k (measured 0.011–0.014 and 0.009–0.011·k), for waves of λ ≥ L."""
    length, beam, draught = 120.0, 20.0, 6.0
    box = ParametricResponse(length, beam, draught, 0.999, 2.0, waterplane_coefficient=0.999)
    omega = np.linspace(0.15, math.sqrt(2 * math.pi * G / length), 12)
    h = box.transfer(omega, math.pi, speed)
    k = omega**2 / G
    alpha = 1.0 + omega * speed / G  # head seas: ω_e = ω + kV
    a = 2.0 * np.sin(0.5 * k * beam * alpha**2) * np.exp(-k * draught * alpha**2)
    f = np.hypot(1.0 - k * draught, a**2 / (k * beam * alpha**3))
    eta = 1.0 / np.hypot(1.0 - 2.0 * k * draught * alpha**2, a**2 / (k * beam * alpha**2))
    q = k * length / 2.0
    common = np.exp(-k * draught) * f * eta
    np.testing.assert_allclose(np.abs(h[:, 2]), common * np.abs(np.sin(q) / q), atol=0.02)
    pitch = common * 24.0 * np.abs(np.sin(q) - q * np.cos(q)) / ((k * length) ** 2 * length)
    np.testing.assert_array_less(np.abs(np.abs(h[:, 4]) - pitch), 0.02 * k)


def test_waterplane_coefficient_default_and_bounds():
    assert waterplane_coefficient_estimate(0.5) == pytest.approx(2.0 / 3.0)
    with pytest.raises(ValueError):
        ParametricResponse(100, 15, 5, 0.6, 1.0, waterplane_coefficient=0.55)


S175 = MSS_DATA / "s175.mat"


@pytest.mark.skipif(not S175.is_file(), reason=f"MSS data not found at {MSS_DATA}")
def test_head_sea_heave_and_pitch_agree_with_strip_theory_for_the_s175():
    """An independent reference: the S175 RAOs in MSS (strip theory, ShipX) against the
    parametric model given only the S175's main dimensions (L 175 m, B 25.4 m, T 9.5 m,
    C_b 0.569, GM 0.996 m). Zero speed, head seas, waves longer than the ship
    (ω ≤ 0.59 rad/s): heave within 0.05 and pitch within 0.1·k — the accuracy a
    sectional closed form can claim; shorter waves are outside it (see the module doc)."""
    mss = load_ship_response({"rao_source": "mss", "rao_file": str(S175)})
    parametric = load_ship_response(
        {
            "vessel": "custom",
            "ship_length": 175.0,
            "ship_beam": 25.4,
            "ship_draught": 9.5,
            "block_coefficient": 0.569,
            "metacentric_height": 0.996,
        }
    )
    omega = np.linspace(0.2, math.sqrt(2 * math.pi * G / 175.0), 12)
    k = omega**2 / G
    a = mss.transfer(omega, math.pi, 0.0)
    b = parametric.transfer(omega, math.pi, 0.0)
    np.testing.assert_allclose(np.abs(b[:, 2]), np.abs(a[:, 2]), atol=0.05)
    np.testing.assert_array_less(np.abs(np.abs(b[:, 4]) - np.abs(a[:, 4])), 0.1 * k)
    # Phases too: heave within 15°, pitch within 15° over this range.
    assert np.degrees(np.abs(np.angle(b[:, 2] / a[:, 2]))).max() < 15
    assert np.degrees(np.abs(np.angle(b[:, 4] / a[:, 4]))).max() < 15

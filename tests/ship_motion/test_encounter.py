"""Encounter frequency (Eq. 4), signed, against the wave field seen from a moving ship.

The reference is independent of the model: an earth-fixed long-crested wave
ζ(X, t) = a cos(ω t − k X cos μ + γ), k = ω²/g, sampled at the ship's position X = V t.
"""

import math

import numpy as np
import pytest
from shipsim_common.parameter_spec import resolve

from ship_motion_pkg import deck_motion
from ship_motion_pkg.waves.encounter import encounter_frequency
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from ship_motion_pkg.ship_motion import wave_spectrum
from ship_motion_pkg.waves.components import wave_components

G = 9.80665


def test_eq_4_head_following_and_beam_seas():
    omega, speed = 0.8, 10.0
    assert encounter_frequency(omega, speed, math.pi, G) == pytest.approx(omega + omega**2 * speed / G)
    assert encounter_frequency(omega, speed, 0.0, G) == pytest.approx(omega - omega**2 * speed / G)
    assert encounter_frequency(omega, speed, math.pi / 2, G) == pytest.approx(omega)
    # a short following wave that the ship overtakes is met with a negative frequency
    assert encounter_frequency(1.5, speed, 0.0, G) < 0.0


class SurfaceFollower:
    """A ship that heaves with the surface and pitches with its slope (very long hull-free
    limit): heave = ζ, pitch = −∂ζ/∂x (bow down when the surface falls toward the bow)."""

    def transfer(self, omega, relative_heading, speed):
        omega = np.asarray(omega, dtype=float)
        k = omega**2 / G
        h = np.zeros((omega.size, 6), dtype=complex)
        h[:, 2] = 1.0
        # ζ = Re{a e^{i(ω_e t − k x cos μ + γ)}}: −∂ζ/∂x = Re{i k cos μ · ζ}
        h[:, 4] = 1j * k * np.cos(relative_heading)
        return h


@pytest.mark.parametrize("heading", [0.0, 0.4, math.pi, 2.5])
def test_elevation_heave_and_pitch_match_the_wave_field_seen_from_the_moving_ship(heading):
    speed = 12.0
    params = {
        "sea_state": -1,
        "significant_wave_height": 1.0,
        "wave_period": 4.0,
        "period_kind": "peak",
        "component_count": 1,
        "ship_speed": speed,
        "wave_heading": heading,
        "seed": 2,
    }
    component = wave_components(wave_spectrum(resolve(SEA_STATE_PARAMETERS, params)), 1, heading, 1, 2)
    a, omega, gamma = component.amplitude[0], component.frequency[0], component.phase[0]
    k = omega**2 / G
    omega_e = encounter_frequency(omega, speed, heading, G)
    if heading == 0.0:
        assert omega_e < -0.1  # the case |ω_e| gets wrong
    assert abs(math.sin(gamma)) > 0.1  # cos(|ω_e|t + γ) ≠ cos(ω_e t + γ) unless sin γ ≈ 0

    t = np.linspace(0.0, 30.0, 601)
    x_ship = speed * t
    phase = omega * t - k * x_ship * math.cos(heading) + gamma
    elevation = a * np.cos(phase)
    slope_x = a * k * math.cos(heading) * np.sin(phase)  # ∂ζ/∂X at the ship
    heave_rate = -a * (omega - k * speed * math.cos(heading)) * np.sin(phase)  # d/dt ζ(V t, t)

    motion = deck_motion(params, t, response=SurfaceFollower())
    np.testing.assert_allclose(motion.wave_elevation, elevation, atol=1e-12)
    np.testing.assert_allclose(motion.position[:, 2], elevation, atol=1e-12)
    np.testing.assert_allclose(motion.orientation_rpy[:, 1], -slope_x, atol=1e-12)
    np.testing.assert_allclose(motion.linear_velocity[:, 2], heave_rate, atol=1e-12)

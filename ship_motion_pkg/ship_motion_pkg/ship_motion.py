"""From the sea_state parameters to the ship's 6-DOF motion at its reference point.

Irregular: spectrum → components (Eq. 2, 5) → encounter frequencies (Eq. 4, signed) →
each DOF j is Re Σ_k H_j(ω_k, μ_k, V)·ζ_k·exp(i(ω_e,k t + γ_k)), the ship response
H from `response.load_ship_response`. Regular: x_j = a_j sin(2π t/T_j + φ_j).
Both become one HarmonicSum with seven channels: surge, sway, heave [m], roll, pitch,
yaw [rad] (contract axes: world x, y, z; R = Rz(yaw)Ry(pitch)Rx(roll)) and the wave
elevation at the reference point [m] (zero in regular mode).
"""

import numpy as np

from ship_motion_pkg.waves.encounter import encounter_frequency
from ship_motion_pkg.harmonic_sum import HarmonicSum
from ship_motion_pkg.waves.sea_states import sea_state
from ship_motion_pkg.response import load_ship_response
from ship_motion_pkg.waves.spectra import bretschneider_spectrum, jonswap_spectrum, pierson_moskowitz_spectrum
from ship_motion_pkg.waves.components import wave_components

ELEVATION = 6  # channel index of the wave elevation


def wave_spectrum(params):
    """The spectrum the resolved `params` describe (sea_state, spectrum, height, period, ...)."""
    if params["sea_state"] >= 0:
        state = sea_state(params["sea_state"])
        height, period, kind, wind = state.significant_height, state.mean_period, "mean", state.wind_speed
    else:
        height, period, kind = params["significant_wave_height"], params["wave_period"], params["period_kind"]
        wind = params["wind_speed"]
    if params["spectrum"] == "pierson_moskowitz":
        return pierson_moskowitz_spectrum(wind, params["gravity"])
    if params["spectrum"] == "jonswap":
        return jonswap_spectrum(height, period, kind, params["jonswap_gamma"])
    return bretschneider_spectrum(height, period, kind)


def sea_components(params):
    """The WaveComponents of the resolved `params` (spectrum, N, heading, spreading, seed)."""
    return wave_components(
        wave_spectrum(params),
        params["component_count"],
        params["wave_heading"],
        params["direction_count"],
        params["seed"],
    )


def irregular_motion(components, response, speed, gravity):
    """HarmonicSum of the ship's response to `components` (WaveComponents)."""
    omega_e = encounter_frequency(components.frequency, speed, components.heading, gravity)
    transfer = np.asarray(response.transfer(components.frequency, components.heading, speed), dtype=complex)
    wave = components.amplitude * np.exp(1j * components.phase)
    return HarmonicSum(omega_e, np.hstack([transfer * wave[:, None], wave[:, None]]))


def regular_motion(amplitudes, periods, phases):
    """HarmonicSum with one sinusoid a_j sin(2π t/T_j + φ_j) per DOF and no wave elevation."""
    coefficients = np.zeros((6, 7), dtype=complex)
    # a sin(x) = Re{a e^{i(x − π/2)}}
    coefficients[np.arange(6), np.arange(6)] = np.asarray(amplitudes) * np.exp(
        1j * (np.asarray(phases) - 0.5 * np.pi)
    )
    return HarmonicSum(2.0 * np.pi / np.asarray(periods, dtype=float), coefficients)


def ship_motion(params, response=None):
    """HarmonicSum of the motion `params` (resolved) describe; `response` overrides the
    RAO source the parameters name (for tests and the statistics command)."""
    if params["motion_model"] == "regular":
        return regular_motion(
            params["regular_amplitudes"], params["regular_periods"], params["regular_phases"]
        )
    if response is None:
        response = load_ship_response(params)
    return irregular_motion(sea_components(params), response, params["ship_speed"], params["gravity"])

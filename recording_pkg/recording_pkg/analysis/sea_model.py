"""The model's side of the report's Fig. 1: wave spectra and RAO-weighted deck-motion spectra.

The curves come from ship_motion_pkg's public API (the spectra of the paper's Eq. 1 and
Table 1, the ship response the run's sea_state parameters select), imported when a
figure asks for them: the rest of recording_pkg knows message types only, and without
ship_motion_pkg the report says the model curves are missing and draws the records.

- `table1_spectra(omega)`: Bretschneider S(ω) [m²·s/rad] of each sea state of Table 1
  (its midpoints, mean period; paper §II, Eq. 1, Table 1).
- `run_sea_spectra(parameters, omega)`: for a run's sea_state parameters (metrics `sea`),
  the wave spectrum S(ω) and each DOF's spectrum |H_j|²·S (m²·s/rad, rad²·s/rad) at the
  deck origin: long-crested, or spread over ±90° with the cos² of the paper's Eq. 2
  (direction_count > 1); the translations carry the rotations' lever arm to the mount
  (mount_offset, small angles). None for a regular sea (sinusoids have no spectrum) and
  for a moving ship (the deck spectra would be over the encounter frequency).
"""

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

SPREAD_DIRECTIONS = 37  # quadrature points over ±90° for a short-crested sea


def integral(y, x):
    """Trapezoidal ∫ y dx."""
    y, x = np.asarray(y, dtype=float), np.asarray(x, dtype=float)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


class ModelUnavailable(RuntimeError):
    """ship_motion_pkg cannot give the curves (not installed, or the parameters refused)."""


def _api():
    """ship_motion_pkg's public names (waves/, response/)."""
    try:
        from ship_motion_pkg.response import load_ship_response
        from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
        from ship_motion_pkg.waves import SEA_STATE_NUMBERS, bretschneider_spectrum, sea_state
        from ship_motion_pkg.ship_motion import wave_spectrum
        from shipsim_common.parameter_spec import resolve
    except ImportError as error:
        raise ModelUnavailable(f"ship_motion_pkg is not importable ({error})") from None
    return {
        "numbers": SEA_STATE_NUMBERS,
        "bretschneider": bretschneider_spectrum,
        "sea_state": sea_state,
        "load_ship_response": load_ship_response,
        "parameters": SEA_STATE_PARAMETERS,
        "wave_spectrum": wave_spectrum,
        "resolve": resolve,
    }


@dataclass
class Table1Spectrum:
    number: int
    significant_height_m: float
    mean_period_s: float
    density: np.ndarray  # S(ω) [m²·s/rad]


def table1_spectra(omega, numbers=None):
    """[Table1Spectrum] of the sea states `numbers` (default: all of Table 1 but 0)."""
    api = _api()
    spectra = []
    for number in numbers if numbers is not None else [n for n in api["numbers"] if n > 0]:
        state = api["sea_state"](number)
        spectrum = api["bretschneider"](state.significant_height, state.mean_period, "mean")
        spectra.append(
            Table1Spectrum(
                number,
                state.significant_height,
                state.mean_period,
                np.asarray(spectrum.density(omega), dtype=float),
            )
        )
    return spectra


@dataclass
class SeaSpectra:
    wave: np.ndarray  # S(ω) [m²·s/rad]
    dofs: Dict[str, np.ndarray]  # surge ... yaw: |H|²·S [m²·s/rad or rad²·s/rad]
    significant_height_m: float
    description: str


DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def run_sea_spectra(parameters, omega) -> Optional[SeaSpectra]:
    """SeaSpectra of the sea_state `parameters` over ω [rad/s], None where not defined
    (see the module doc); ModelUnavailable when ship_motion_pkg refuses them."""
    api = _api()
    try:
        params = api["resolve"](api["parameters"], dict(parameters))
    except Exception as error:  # ParameterError and friends: one line for the report
        raise ModelUnavailable(f"the sea_state parameters are refused: {error}") from None
    if params["motion_model"] == "regular" or params["ship_speed"] != 0.0:
        return None
    spectrum = api["wave_spectrum"](params)
    wave = np.asarray(spectrum.density(omega), dtype=float)
    try:
        response = api["load_ship_response"](params)
    except Exception as error:
        raise ModelUnavailable(f"the ship response is refused: {error}") from None
    heading = params["wave_heading"]
    if params["direction_count"] > 1:
        spread = np.linspace(-np.pi / 2, np.pi / 2, SPREAD_DIRECTIONS)
        weights = np.cos(spread) ** 2  # Eq. 2's (2/π)cos², normalised on the grid
        weights /= weights.sum()
        directions = [(heading + s, w) for s, w in zip(spread, weights)]
    else:
        directions = [(heading, 1.0)]
    offset = np.asarray(params["mount_offset"], dtype=float)
    power = np.zeros((len(omega), 6))
    for direction, weight in directions:
        transfer = np.asarray(response.transfer(omega, direction, 0.0), dtype=complex)
        at_mount = transfer.copy()
        at_mount[:, :3] = transfer[:, :3] + np.cross(transfer[:, 3:], offset)  # δ = x + θ × r
        power += weight * np.abs(at_mount) ** 2
    height = 4.0 * np.sqrt(integral(wave, omega))
    description = (
        f"{params['spectrum']}, vessel {params['vessel']}, heading {np.degrees(heading):.0f}°, "
        f"{params['direction_count']} direction(s)"
    )
    return SeaSpectra(
        wave, {dof: power[:, k] * wave for k, dof in enumerate(DOFS)}, float(height), description
    )

"""The sea: wave spectra, the paper's sea states, directional spreading, the harmonic
components a spectrum is discretised into, and the encounter frequency a moving ship sees."""

from ship_motion_pkg.waves.components import WaveComponents, frequency_range, wave_components
from ship_motion_pkg.waves.directions import spreading_directions
from ship_motion_pkg.waves.encounter import encounter_frequency
from ship_motion_pkg.waves.sea_states import SEA_STATE_NUMBERS, SeaState, sea_state
from ship_motion_pkg.waves.spectra import (
    PERIOD_KINDS,
    BretschneiderSpectrum,
    JonswapSpectrum,
    bretschneider_spectrum,
    characteristic_periods,
    jonswap_spectrum,
    pierson_moskowitz_spectrum,
    spectral_moment,
)

__all__ = [
    "PERIOD_KINDS",
    "SEA_STATE_NUMBERS",
    "BretschneiderSpectrum",
    "JonswapSpectrum",
    "SeaState",
    "WaveComponents",
    "bretschneider_spectrum",
    "characteristic_periods",
    "encounter_frequency",
    "frequency_range",
    "jonswap_spectrum",
    "pierson_moskowitz_spectrum",
    "sea_state",
    "spectral_moment",
    "spreading_directions",
    "wave_components",
]

"""Statistics of a generated sea and ship motion record against their targets.

Targets come from the continuous spectrum and the ship response, independently of the
discretisation: Hs = 4√m0, Tp, Tz = 2π√(m0/m2), and for each DOF j the significant
amplitude 2√m0_j with m0_j = Σ_d w_d ∫ |H_j(ω, μ_d, V)|² S(ω) dω over the spreading
directions d (heave acceleration with ω_e⁴). The record values come from
`record_statistics` applied to the generated time series: the wave statistics to the
elevation at a fixed point (the sea's own periods; the ship meets them Doppler-shifted),
the DOF statistics to the ship's motion at its reference point.
"""

import math
from dataclasses import dataclass

import numpy as np
from shipsim_common.parameter_spec import resolve

from ship_motion_pkg.waves.directions import spreading_directions
from ship_motion_pkg.waves.encounter import encounter_frequency
from ship_motion_pkg.harmonic_sum import HarmonicSum
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from ship_motion_pkg.record_statistics import (
    highest_third_height,
    peak_period,
    significant_amplitude,
    significant_height,
    zero_crossing_period,
)
from ship_motion_pkg.ship_motion import irregular_motion, sea_components, wave_spectrum
from ship_motion_pkg.response import DOF_NAMES, load_ship_response
from ship_motion_pkg.waves.spectra import characteristic_periods

_ANGLE_DOFS = (3, 4, 5)


@dataclass(frozen=True)
class Statistic:
    """One line of the report: `record` value against `target`, in `unit`."""

    name: str
    unit: str
    target: float
    record: float

    @property
    def ratio(self):
        return self.record / self.target if self.target else math.nan


@dataclass(frozen=True)
class SeaRecord:
    """The generated record: t (n,), ship DOFs and wave elevation at the ship (n, 7),
    their second derivatives (n, 7), the wave elevation at a fixed point (n,), and what
    made it (resolved params, spectrum, response)."""

    t: np.ndarray
    motion: np.ndarray
    acceleration: np.ndarray
    fixed_point_elevation: np.ndarray
    params: dict
    spectrum: object
    response: object


def generate_record(params, duration, dt=None, response=None, progress=None):
    """SeaRecord of `duration` s sampled every `dt` s (default T1/20 of the spectrum).
    `progress(fraction)` is called as the record is evaluated (the ship's motion, then the
    elevation at a fixed point, each about half the work: one exp per sample and component)."""
    values = resolve(SEA_STATE_PARAMETERS, params)
    if values["motion_model"] != "irregular":
        raise ValueError("statistics need motion_model 'irregular' (a regular sea has no spectrum)")
    spectrum = wave_spectrum(values)
    if dt is None:
        dt = characteristic_periods(spectrum)[2] / 20.0
    if not (duration > 0 and dt > 0 and duration / dt >= 100):
        raise ValueError(f"need duration > 0 and at least 100 samples, got duration={duration} dt={dt}")
    response = load_ship_response(values) if response is None else response
    components = sea_components(values)
    t = np.arange(0.0, duration, dt)

    def half(first):
        if progress is None:
            return None
        return lambda done, total: progress(0.5 * (done / total + (0.0 if first else 1.0)))

    motion, _, acceleration = irregular_motion(
        components, response, values["ship_speed"], values["gravity"]
    ).evaluate(t, half(True))
    fixed_point = HarmonicSum(
        components.frequency, (components.amplitude * np.exp(1j * components.phase))[:, None]
    )
    elevation = fixed_point.evaluate(t, half(False))[0][:, 0]
    return SeaRecord(t, motion, acceleration, elevation, values, spectrum, response)


def response_significant_amplitudes(record):
    """Target significant amplitudes 2√m0 of the 6 DOFs and of the heave acceleration."""
    p, spectrum = record.params, record.spectrum
    omega = np.geomspace(0.2, 20.0, 6000) * spectrum.peak_frequency
    density = spectrum.density(omega)
    headings, weights = spreading_directions(p["wave_heading"], p["direction_count"])
    m0 = np.zeros(6)
    m0_acceleration = 0.0
    for heading, weight in zip(headings, weights):
        transfer = np.asarray(record.response.transfer(omega, heading, p["ship_speed"]))
        power = np.abs(transfer) ** 2 * density[:, None]
        m0 += weight * np.trapezoid(power, omega, axis=0)
        omega_e = encounter_frequency(omega, p["ship_speed"], heading, p["gravity"])
        m0_acceleration += weight * np.trapezoid(omega_e**4 * power[:, 2], omega)
    return 2.0 * np.sqrt(m0), 2.0 * math.sqrt(m0_acceleration)


def sea_statistics(record):
    """The report lines (list of Statistic) of a SeaRecord."""
    dt = record.t[1] - record.t[0]
    elevation = record.fixed_point_elevation
    hs, tp, _, tz = characteristic_periods(record.spectrum)
    rows = [
        Statistic("Hs = 4 sqrt(m0)", "m", hs, significant_height(elevation)),
        Statistic("H1/3 (zero up-crossing)", "m", hs, highest_third_height(elevation)),
        Statistic("Tp", "s", tp, peak_period(elevation, dt)),
        Statistic("Tz", "s", tz, zero_crossing_period(elevation, dt)),
    ]
    amplitudes, heave_acceleration = response_significant_amplitudes(record)
    for j, name in enumerate(DOF_NAMES):
        scale, unit = (180.0 / math.pi, "deg") if j in _ANGLE_DOFS else (1.0, "m")
        rows.append(
            Statistic(
                f"significant {name}",
                unit,
                scale * amplitudes[j],
                scale * significant_amplitude(record.motion[:, j]),
            )
        )
    rows.append(
        Statistic(
            "significant heave acceleration",
            "m/s^2",
            heave_acceleration,
            significant_amplitude(record.acceleration[:, 2]),
        )
    )
    return rows

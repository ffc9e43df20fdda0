"""Discretisation of a (directional) wave spectrum into harmonic components.

N equal frequency bins span the range that holds ≥ 99.5 % of m0 (0.25 % of the energy
is left out below and above). Each bin k carries the exact energy of its bin, and its
amplitude follows the paper's Eq. 5, ζ_k = √(2 ∫_bin S dω), split over the directions of
Eq. 2 by their weights. Phases are uniform in [0, 2π) and each component's frequency is
drawn uniformly inside its bin, so the record does not repeat after 2π/Δω. The draws
come from numpy's PCG64 seeded with `seed`: the same seed gives the same sea bit for bit.
"""

from dataclasses import dataclass

import numpy as np

from ship_motion_pkg.waves.directions import spreading_directions

RANGE_TAIL = 0.0025  # energy fraction left out below and above the range (99.5 % kept)
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(16)


@dataclass(frozen=True)
class WaveComponents:
    """K harmonic wave components (flattened over frequency × direction), each (K,).

    frequency [rad/s], heading: relative wave heading [rad] (π head seas), amplitude [m],
    phase [rad]. Wave elevation ζ(t) = Σ amplitude·cos(ω_e t + phase) at the reference
    point of a ship that meets them at the encounter frequencies ω_e.
    """

    frequency: np.ndarray
    heading: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray


def bin_energies(spectrum, edges):
    """∫ S dω over each interval [edges[i], edges[i+1]], by 16-point Gauss–Legendre."""
    edges = np.asarray(edges, dtype=float)
    half = 0.5 * np.diff(edges)
    middle = 0.5 * (edges[:-1] + edges[1:])
    nodes = middle[:, None] + half[:, None] * _GAUSS_NODES[None, :]
    return half * (spectrum.density(nodes) @ _GAUSS_WEIGHTS)


def frequency_range(spectrum, tail=RANGE_TAIL):
    """(ω_min, ω_max) with a fraction `tail` of m0 = Hs²/16 below and above."""
    wp = spectrum.peak_frequency
    # geometric steps of 0.1 %: fine where the low-frequency flank rises steeply
    edges = np.concatenate([[0.0], np.geomspace(0.05 * wp, 40.0 * wp, 6700)])
    cumulative = np.concatenate([[0.0], np.cumsum(bin_energies(spectrum, edges))])
    m0 = spectrum.significant_height**2 / 16.0
    low, high = np.interp([tail * m0, (1.0 - tail) * m0], cumulative, edges)
    return float(low), float(high)


def wave_components(spectrum, count, predominant_heading, direction_count=1, seed=0):
    """`count` frequency components × `direction_count` directions of `spectrum`."""
    if count < 1 or int(count) != count:
        raise ValueError(f"component count must be an integer >= 1, got {count!r}")
    headings, weights = spreading_directions(predominant_heading, direction_count)
    low, high = frequency_range(spectrum)
    edges = np.linspace(low, high, int(count) + 1)
    energies = bin_energies(spectrum, edges)
    rng = np.random.default_rng(seed)
    offsets = rng.random((int(count), len(headings)))
    phases = 2.0 * np.pi * rng.random((int(count), len(headings)))
    frequency = edges[:-1, None] + offsets * np.diff(edges)[:, None]
    amplitude = np.sqrt(2.0 * energies[:, None] * weights[None, :])  # Eq. 5 with Eq. 2
    return WaveComponents(
        frequency=frequency.ravel(),
        heading=np.broadcast_to(headings[None, :], frequency.shape).ravel().copy(),
        amplitude=amplitude.ravel(),
        phase=phases.ravel(),
    )

"""Directional spreading: long-crested seas and the cos² spreading of the paper's Eq. 2.

S(ω, ν) = (2/π)·cos²(ν − μ)·S(ω) for |ν − μ| ≤ π/2 spreads the energy over ±90° about
the predominant heading μ. Discretised into equal direction bins, each direction carries
the exact integral of the spreading function over its bin,
∫(2/π)cos²x dx = (x + sin x cos x)/π, so the weights sum to one.
"""

import math

import numpy as np


def spreading_directions(predominant_heading, count):
    """(headings [rad], weights) of `count` directions; count = 1 is long-crested.

    Headings are the centres of `count` equal bins over [μ − π/2, μ + π/2]; weights are
    the fraction of the wave energy in each bin (Eq. 2 integrated over the bin).
    """
    if count < 1 or int(count) != count:
        raise ValueError(f"direction count must be an integer >= 1, got {count!r}")
    if not math.isfinite(predominant_heading):
        raise ValueError(f"predominant heading must be finite, got {predominant_heading!r}")
    if count == 1:
        return np.array([float(predominant_heading)]), np.array([1.0])
    edges = np.linspace(-0.5 * math.pi, 0.5 * math.pi, int(count) + 1)
    primitive = (edges + np.sin(edges) * np.cos(edges)) / math.pi
    centres = 0.5 * (edges[:-1] + edges[1:])
    return predominant_heading + centres, np.diff(primitive)

"""Vectors as lists of Python floats, for the hot paths over a few joints.

numpy's per-call cost (~0.3-1 us) dominates arithmetic on 3-vectors; the integrators,
the deck conversion and the controllers' laws compute on plain floats instead.
"""

import math
from array import array
from typing import Any

import numpy as np

_FLOAT64 = np.dtype(np.float64)


def floats(vector: Any) -> list[float]:
    """The entries of a vector (float64 array, array('d'), any float sequence) as a new list of floats."""
    kind = type(vector)
    if kind is np.ndarray and vector.dtype is _FLOAT64 or kind is array and vector.typecode == "d":
        return vector.tolist()
    if kind is list or kind is tuple:
        return [float(x) for x in vector]
    return np.asarray(vector, dtype=float).tolist()


def all_finite_floats(*vectors):
    """True when every entry of every float sequence is finite: one sum (NaN and inf - inf
    make it non-finite), and an entry by entry look only when the sum is not finite (it
    may have overflowed on finite entries)."""
    return math.isfinite(sum(map(sum, vectors))) or all(
        math.isfinite(x) for vector in vectors for x in vector
    )

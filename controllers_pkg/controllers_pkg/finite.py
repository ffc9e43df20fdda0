"""The finiteness tests of the hot path (every input of every update goes through them)."""

import math

import numpy as np


def all_finite(vector):
    """True when every entry of a vector (or a scalar) is finite. A sum of Python floats is
    10x faster than np.isfinite on 3-vectors, and NaN or inf − inf make the sum non-finite;
    a sum that overflows on finite entries is told apart by np.isfinite."""
    if isinstance(vector, np.ndarray):
        total = sum(vector.tolist()) if vector.ndim == 1 else float(np.sum(vector))
    else:
        try:
            total = sum(vector)
        except TypeError:
            total = vector
    return math.isfinite(total) or bool(np.all(np.isfinite(np.asarray(vector, dtype=float))))

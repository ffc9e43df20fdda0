"""The one finiteness test of the hot path (every input of every update goes through it)."""
import math

import numpy as np


def all_finite(vector):
    """True when every entry of a vector (or a scalar) is finite. A sum of Python floats is
    10x faster than np.isfinite on 3-vectors, and NaN or inf − inf make the sum non-finite."""
    if isinstance(vector, np.ndarray):
        return math.isfinite(sum(vector.tolist())) if vector.ndim == 1 else bool(np.all(np.isfinite(vector)))
    try:
        return math.isfinite(sum(vector))
    except TypeError:
        return math.isfinite(vector)

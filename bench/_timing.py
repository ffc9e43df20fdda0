"""The per-call timing every benchmark module uses (not a benchmark itself: run.py skips it)."""

import os
import time
from contextlib import contextmanager

from arm_dynamics_pkg.compiled_rk4 import PYTHON_ONLY_VARIABLE


@contextmanager
def python_dynamics():
    """The simulations made inside step with the Python path (the compiled step's reference)."""
    before = os.environ.get(PYTHON_ONLY_VARIABLE)
    os.environ[PYTHON_ONLY_VARIABLE] = "1"
    try:
        yield
    finally:
        if before is None:
            del os.environ[PYTHON_ONLY_VARIABLE]
        else:
            os.environ[PYTHON_ONLY_VARIABLE] = before


def best_per_call(step, calls, first=0, repeats=3):
    """Best of `repeats` mean wall time per call [s] of `step(k)`, k running on from
    `first` over consecutive calls (the minimum is the least disturbed by the other
    processes of a shared machine)."""
    best = float("inf")
    for r in range(repeats):
        start = first + r * calls
        began = time.perf_counter()
        for k in range(start, start + calls):
            step(k)
        best = min(best, (time.perf_counter() - began) / calls)
    return best

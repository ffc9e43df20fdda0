"""The least value of a parameter that makes a monotone check pass, as advice to a user.

Refusals that can say what would work (the least integral_time a design takes, the least
coulomb_velocity a step settles with) search for it the same way: double from a value
known to fail, then bisect geometrically to 0.1 %, and round up to three significant
digits so that the number printed passes as typed.
"""

import math


def least_passing(passes, failing, ceiling=math.inf):
    """The least x > `failing` (> 0) with `passes(x)`, to 0.1 % and rounded up to three
    significant digits; None when none up to `ceiling` passes. `passes` must be monotone:
    false below the answer, true above it."""
    low, high = failing, 2.0 * failing
    while not passes(high):
        if high >= ceiling:
            return None
        low, high = high, min(2.0 * high, ceiling)
    while high > 1.001 * low:
        middle = math.sqrt(low * high)
        if passes(middle):
            high = middle
        else:
            low = middle
    scale = 10.0 ** (math.floor(math.log10(high)) - 2)
    return float(math.ceil(high / scale) * scale)

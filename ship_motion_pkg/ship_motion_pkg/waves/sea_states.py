"""Sea states 0–9 of the paper's Table 1 (Pierson–Moskowitz sea condition definition).

More in docs/ship_motion.md (ship_motion_pkg.waves.sea_states).
"""

from dataclasses import dataclass

FOOT = 0.3048
KNOT = 1852.0 / 3600.0

# (wind range kn, Hs range ft, T1 range s) as printed in Table 1 of the paper.
_TABLE_1 = {
    0: ((0.0, 2.0), (0.0, 0.01), (0.5, 0.5)),
    1: ((5.0, 8.5), (0.5, 1.3), (1.3, 2.3)),
    2: ((10.0, 13.5), (1.8, 3.3), (2.7, 3.6)),
    3: ((14.0, 16.0), (3.6, 4.7), (3.8, 4.3)),
    4: ((18.0, 20.0), (5.0, 6.6), (4.8, 5.1)),
    5: ((22.0, 24.0), (7.3, 10.5), (5.4, 6.4)),
    6: ((25.0, 28.0), (10.9, 14.3), (6.6, 7.5)),
    7: ((30.0, 40.0), (16.4, 29.1), (8.0, 10.7)),
    8: ((42.0, 54.0), (40.8, 67.4), (11.3, 14.5)),
    9: ((54.0, 54.0), (72.5, 72.5), (16.0, 17.2)),
}
SEA_STATE_NUMBERS = tuple(sorted(_TABLE_1))


@dataclass(frozen=True)
class SeaState:
    """One row of Table 1 at its midpoints, SI: wind [m/s], Hs [m], mean period T1 [s]."""

    number: int
    wind_speed: float
    significant_height: float
    mean_period: float


def _midpoint(bounds):
    return 0.5 * (bounds[0] + bounds[1])


def sea_state(number):
    """The Table 1 sea state `number` (0–9); ValueError for any other number."""
    if number not in _TABLE_1:
        raise ValueError(
            f"sea state must be one of {SEA_STATE_NUMBERS[0]}..{SEA_STATE_NUMBERS[-1]}, got {number!r}"
        )
    wind, height, period = _TABLE_1[number]
    return SeaState(number, _midpoint(wind) * KNOT, _midpoint(height) * FOOT, _midpoint(period))

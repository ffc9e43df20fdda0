"""Vessel presets: every row of the paper's Table 3, with the hull data the RAO model needs.

More in docs/ship_motion.md (ship_motion_pkg.vessels).
"""

import math
from dataclasses import dataclass

FOOT = 0.3048
LONG_TON = 1016.0469088
SEAWATER_DENSITY = 1025.0
GRAVITY = 9.80665
ROLL_GYRATION_RATIO = 0.4  # r44/B incl. added inertia; 0.35-0.45 is the usual range


@dataclass(frozen=True)
class Vessel:
    """Main dimensions of one hull, SI units; `name` is the snake_case preset key."""

    name: str
    title: str
    displacement: float  # kg
    length: float  # m
    beam: float  # m
    draught: float  # m
    block_coefficient: float
    metacentric_height: float  # m

    @property
    def roll_period(self):
        """Natural roll period [s] with r44 = 0.4·B."""
        return 2.0 * math.pi * ROLL_GYRATION_RATIO * self.beam / math.sqrt(GRAVITY * self.metacentric_height)


def roll_period_band(beam_ft):
    """Table 2 (Love, Jansen & Pin): natural roll period [s] by beam band [ft]."""
    if beam_ft < 50:
        return 7.1
    if beam_ft < 75:
        return 11.5
    if beam_ft < 105:
        return 13.7
    return 14.8


def _vessel(name, title, tons, length_ft, beam_ft, block_coefficient):
    displacement = tons * LONG_TON
    length, beam = length_ft * FOOT, beam_ft * FOOT
    draught = displacement / (SEAWATER_DENSITY * block_coefficient * length * beam)
    gm = GRAVITY * (2.0 * math.pi * ROLL_GYRATION_RATIO * beam / (GRAVITY * roll_period_band(beam_ft))) ** 2
    return Vessel(name, title, displacement, length, beam, draught, block_coefficient, gm)


# Table 3 (Love, Jansen & Pin): tons, length ft, beam ft; then the assumed C_b.
VESSELS = {
    v.name: v
    for v in [
        _vessel("aircraft_carrier", "Aircraft Carrier", 97000, 1092, 134, 0.62),
        _vessel("queen_elizabeth_ii", "Queen Elizabeth II", 66000, 887, 103, 0.60),
        _vessel("battleship", "Battleship", 59000, 860, 108, 0.60),
        _vessel("amphibious_assault", "Amphibious Assault", 40500, 844, 106, 0.60),
        _vessel("ammunition_ship", "Ammunition ship", 18000, 564, 81, 0.60),
        _vessel("command_ship", "Command Ship", 14640, 520, 84, 0.55),
        _vessel("cruiser_destroyer", "Cruiser, Destroyer", 9600, 567, 55, 0.50),
        _vessel("frigate", "Frigates", 4100, 445, 45, 0.48),
        _vessel("rescue_salvage", "Rescue, Salvage", 3280, 255, 51, 0.55),
        _vessel("coastal_patrol", "Coastal Patrol", 331, 170, 33, 0.40),
    ]
}


def preset_table():
    """The presets as a Markdown table (Table 3 data plus the assumed hull data)."""
    lines = [
        "| preset | Δ [t] | L [m] | B [m] | T [m] | C_b | GM [m] | T_roll [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for v in VESSELS.values():
        lines.append(
            f"| {v.name} | {v.displacement / 1000:.0f} | {v.length:.1f} | {v.beam:.1f} | "
            f"{v.draught:.2f} | {v.block_coefficient:.2f} | {v.metacentric_height:.2f} | {v.roll_period:.1f} |"
        )
    return "\n".join(lines)

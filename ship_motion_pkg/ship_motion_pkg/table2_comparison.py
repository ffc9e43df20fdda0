"""The paper's Table 2 (ship response by sea state) against the RAOs of the Table 3 presets.

The narrative (what it does and why) is in docs/validation.md.
"""

import math
from dataclasses import dataclass

import numpy as np

from ship_motion_pkg.waves.directions import spreading_directions
from ship_motion_pkg.waves.sea_states import sea_state
from ship_motion_pkg.response import load_ship_response
from ship_motion_pkg.waves.spectra import bretschneider_spectrum
from ship_motion_pkg.vessels import FOOT, GRAVITY, VESSELS

COMPARISON_SPEED = 10.0 * 1852.0 / 3600.0  # 10 kn
# rad/s, 0.34 % apart (a roll resonance of ζ = 0.1 spans ~60 points). Bretschneider m0 above
# ω is m0·(1 − exp(−1.25 ωp⁴/ω⁴)): 0.03 % above 8 rad/s for the shortest sea here, Tp = 6.4 s.
FREQUENCIES = np.geomspace(0.05, 8.0, 1500)
# 12° bins: significant motions change by < 3 % from 15 to 31 bins (all presets, sea states 4–6).
SPREADING_DIRECTIONS = 15
# Bales (1983), open ocean, North Atlantic (source in the module docstring), per sea state:
# significant wave height range [m], modal period 5–95 percentile range [s], most probable
# modal period [s].
BALES_NORTH_ATLANTIC = {
    4: ((1.25, 2.5), (6.1, 15.2), 8.8),
    5: ((2.5, 4.0), (8.3, 15.5), 9.7),
    6: ((4.0, 6.0), (9.8, 16.2), 12.4),
}
MODAL_PERIOD = {n: most_probable for n, (_, _, most_probable) in BALES_NORTH_ATLANTIC.items()}

# Table 2 (Love, Jansen & Pin): per sea state, the wave height [ft]; by length band
# (upper bound ft): pitch [deg], pitch period [s], heave [ft], heave acceleration [g];
# by beam band (upper bound ft): roll [deg], roll period [s].
TABLE_2 = {
    4: {
        "wave_height_ft": 6.8,
        "length": [
            (150, 2, 3.5, 2.2, 0.10),
            (250, 2, 4, 2.2, 0.10),
            (350, 1, 5, 2.2, 0.10),
            (500, 1, 6, 1.7, 0.08),
            (700, 1, 7, 1.3, 0.06),
            (math.inf, 1, 8, 0.9, 0.04),
        ],
        "beam": [(50, 7, 7.1), (75, 6, 11.5), (105, 6, 13.7), (math.inf, 5, 14.8)],
    },
    5: {
        "wave_height_ft": 9.8,
        "length": [
            (150, 3, 3.5, 5.2, 0.17),
            (250, 3, 4, 5.2, 0.17),
            (350, 2, 5, 5.2, 0.17),
            (500, 2, 6, 4.3, 0.14),
            (700, 2, 7, 3.1, 0.10),
            (math.inf, 1, 8, 2.1, 0.07),
        ],
        "beam": [(50, 12, 7.1), (75, 10, 11.5), (105, 10, 13.7), (math.inf, 9, 14.8)],
    },
    6: {
        "wave_height_ft": 17.0,
        "length": [
            (150, 5, 3.5, 15.0, 0.27),
            (250, 4, 4, 15.0, 0.27),
            (350, 4, 5, 15.0, 0.27),
            (500, 3, 6, 11.7, 0.21),
            (700, 3, 7, 8.9, 0.16),
            (math.inf, 2, 8, 6.1, 0.11),
        ],
        "beam": [(50, 19, 7.1), (75, 16, 11.5), (105, 15, 13.7), (math.inf, 13, 14.8)],
    },
}
QUANTITIES = ("pitch_deg", "heave_ft", "heave_acceleration_g", "roll_deg")
# Quantity: (DOF column of `ShipResponse.transfer`, predominant heading μ [rad]).
_QUANTITY_DOF = {
    "pitch_deg": (4, math.pi),
    "heave_ft": (2, math.pi),
    "heave_acceleration_g": (2, math.pi),
    "roll_deg": (3, math.pi / 2),
}


@dataclass(frozen=True)
class ComparisonSea:
    """The sea of each sea state: Bretschneider with Table 2's wave height and the period of
    kind `period_kind` from `periods` {sea state: s}, spread over `direction_count` bins
    (1 = long-crested, else the cos² spreading of Eq. 2)."""

    title: str
    periods: dict
    period_kind: str
    direction_count: int

    def spectrum(self, number):
        return bretschneider_spectrum(
            TABLE_2[number]["wave_height_ft"] * FOOT, self.periods[number], self.period_kind
        )


PRIMARY_RECIPE = ComparisonSea(
    "Table 2 wave height, most probable modal period (Bales 1983) as Tp, cos² short-crested",
    MODAL_PERIOD,
    "peak",
    SPREADING_DIRECTIONS,
)
TABLE_1_RECIPE = ComparisonSea(
    "Table 2 wave height, Table 1 mean period T1, long-crested",
    {n: sea_state(n).mean_period for n in (4, 5, 6)},
    "mean",
    1,
)


def table2_row(sea_state_number, length_ft, beam_ft):
    """Table 2 values {quantity: value} for a vessel of that length and beam [ft]."""
    entry = TABLE_2[sea_state_number]
    _, pitch, _, heave, acceleration = next(b for b in entry["length"] if length_ft < b[0])
    _, roll, _ = next(b for b in entry["beam"] if beam_ft < b[0])
    return {"pitch_deg": pitch, "heave_ft": heave, "heave_acceleration_g": acceleration, "roll_deg": roll}


def response_power(
    response, direction_count, speed=COMPARISON_SPEED, frequencies=FREQUENCIES, quantities=QUANTITIES
):
    """{quantity: (directions, n) array} for `quantities`: energy weight × |H|² on the wave
    `frequencies` for the directions about that quantity's predominant heading (ω_e⁴|H|²
    for heave acceleration). Independent of the sea state, so computed once per vessel."""
    omega = np.asarray(frequencies, dtype=float)
    cache = {}
    power = {}
    for quantity in quantities:
        dof, heading = _QUANTITY_DOF[quantity]
        if heading not in cache:
            headings, weights = spreading_directions(heading, direction_count)
            transfers = np.stack([response.transfer(omega, mu, speed) for mu in headings])
            omega_e = omega - omega**2 * speed * np.cos(headings)[:, None] / GRAVITY  # Eq. 4
            cache[heading] = (weights[:, None], transfers, omega_e)
        weights, transfers, omega_e = cache[heading]
        gain = omega_e**2 if quantity == "heave_acceleration_g" else 1.0
        power[quantity] = weights * np.abs(gain * transfers[:, :, dof]) ** 2
    return power


def significant_motions(power, spectrum, frequencies=FREQUENCIES):
    """{quantity: value} in Table 2's units from `response_power` (on the same
    `frequencies`) in the sea `spectrum`, for the quantities `power` holds."""
    density = spectrum.density(frequencies)
    amplitude = {
        q: 2.0 * math.sqrt(np.trapezoid(p.sum(axis=0) * density, frequencies)) for q, p in power.items()
    }
    in_table_units = {
        "pitch_deg": math.degrees,
        "heave_ft": lambda a: 2.0 * a / FOOT,
        "heave_acceleration_g": lambda a: a / GRAVITY,
        "roll_deg": math.degrees,
    }
    return {q: in_table_units[q](a) for q, a in amplitude.items()}


@dataclass(frozen=True)
class ComparisonRow:
    vessel: str
    sea_state: int
    quantity: str
    computed: float
    table: float

    @property
    def ratio(self):
        return self.computed / self.table


def table2_comparison(sea_states=(4, 5, 6), vessels=tuple(VESSELS), recipe=PRIMARY_RECIPE):
    """ComparisonRow for every vessel preset, sea state and Table 2 quantity, in the
    seas of `recipe` (`PRIMARY_RECIPE` or `TABLE_1_RECIPE`)."""
    rows = []
    for name in vessels:
        vessel = VESSELS[name]
        power = response_power(load_ship_response({"vessel": name}), recipe.direction_count)
        for number in sea_states:
            computed = significant_motions(power, recipe.spectrum(number))
            table = table2_row(number, vessel.length / FOOT, vessel.beam / FOOT)
            rows += [ComparisonRow(name, number, q, computed[q], table[q]) for q in QUANTITIES]
    return rows


def comparison_markdown(rows):
    """The rows as one Markdown table, computed / Table 2 (ratio) per quantity; a ratio
    outside [0.5, 2] is marked with a *."""
    header = "| vessel | sea state | " + " | ".join(QUANTITIES) + " |"
    lines = [header, "|" + "---|" * (2 + len(QUANTITIES))]
    cells = {}
    for row in rows:
        mark = "" if 0.5 <= row.ratio <= 2.0 else "*"
        cells.setdefault((row.vessel, row.sea_state), {})[row.quantity] = (
            f"{row.computed:.2g} / {row.table:g} ({row.ratio:.2f}{mark})"
        )
    for (vessel, number), by_quantity in cells.items():
        lines.append(
            f"| {vessel} | {number} | " + " | ".join(by_quantity.get(q, "") for q in QUANTITIES) + " |"
        )
    return "\n".join(lines)

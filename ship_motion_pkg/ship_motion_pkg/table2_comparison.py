"""The paper's Table 2 (ship response by sea state) against the RAOs of the Table 3 presets.

Table 2 of Love, Jansen & Pin ("On the Modeling of Robots Operating on Ships"; their
source is their ref. [15]) lists, for sea states 4–6, pitch, heave and heave
acceleration by length band and roll by beam band. It is transcribed in `TABLE_2`
(feet, degrees, g as printed; two OCR slips of the source text read as 0.10 and 2.1).

How each vessel is computed (one fixed recipe, the same for every vessel):

- Sea: long-crested Bretschneider spectrum (paper Eq. 1) with the significant height of
  Table 2's "Wave Ht" column (the wave the table's motions belong to) and the mean period
  T1 of Table 1 (midpoints, `sea_states.sea_state`).
- Pitch, heave, heave acceleration: head seas (μ = 180°) at `COMPARISON_SPEED` (10 kn);
  roll: beam seas (μ = 90°), where it is largest.
- Statistics from the spectral moments of the response, integrated over wave frequency
  (m0 of a response does not change with the Doppler map ω → ω_e); heave acceleration
  uses ω_e⁴|H|² S(ω).
  Pitch, roll and heave acceleration: significant amplitude 2√m0.
  Heave: significant double amplitude 4√m0, the same statistic as the wave height: Table 2
  gives heave up to 0.88 × the significant wave height (sea state 6, < 350 ft), which as a
  single amplitude would need a heave RAO of 1.8 over the whole spectrum.
"""
import math
from dataclasses import dataclass

import numpy as np

from ship_motion_pkg.sea_states import sea_state
from ship_motion_pkg.ship_response import load_ship_response
from ship_motion_pkg.spectra import bretschneider_spectrum
from ship_motion_pkg.vessels import FOOT, GRAVITY, VESSELS

COMPARISON_SPEED = 10.0 * 1852.0 / 3600.0  # 10 kn
# rad/s, 0.34 % apart (a roll resonance of ζ = 0.1 spans ~60 points). Bretschneider m0 above
# ω is m0·(1 − exp(−B/ω⁴)), B = 691/T1⁴: 0.03 % above 8 rad/s for T1 = 4.95 s.
FREQUENCIES = np.geomspace(0.05, 8.0, 1500)

# Table 2 (Love, Jansen & Pin): per sea state, the wave height [ft]; by length band
# (upper bound ft): pitch [deg], pitch period [s], heave [ft], heave acceleration [g];
# by beam band (upper bound ft): roll [deg], roll period [s].
TABLE_2 = {
    4: {"wave_height_ft": 6.8,
        "length": [(150, 2, 3.5, 2.2, 0.10), (250, 2, 4, 2.2, 0.10), (350, 1, 5, 2.2, 0.10),
                   (500, 1, 6, 1.7, 0.08), (700, 1, 7, 1.3, 0.06), (math.inf, 1, 8, 0.9, 0.04)],
        "beam": [(50, 7, 7.1), (75, 6, 11.5), (105, 6, 13.7), (math.inf, 5, 14.8)]},
    5: {"wave_height_ft": 9.8,
        "length": [(150, 3, 3.5, 5.2, 0.17), (250, 3, 4, 5.2, 0.17), (350, 2, 5, 5.2, 0.17),
                   (500, 2, 6, 4.3, 0.14), (700, 2, 7, 3.1, 0.10), (math.inf, 1, 8, 2.1, 0.07)],
        "beam": [(50, 12, 7.1), (75, 10, 11.5), (105, 10, 13.7), (math.inf, 9, 14.8)]},
    6: {"wave_height_ft": 17.0,
        "length": [(150, 5, 3.5, 15.0, 0.27), (250, 4, 4, 15.0, 0.27), (350, 4, 5, 15.0, 0.27),
                   (500, 3, 6, 11.7, 0.21), (700, 3, 7, 8.9, 0.16), (math.inf, 2, 8, 6.1, 0.11)],
        "beam": [(50, 19, 7.1), (75, 16, 11.5), (105, 15, 13.7), (math.inf, 13, 14.8)]},
}
QUANTITIES = ("pitch_deg", "heave_ft", "heave_acceleration_g", "roll_deg")


def table2_row(sea_state_number, length_ft, beam_ft):
    """Table 2 values {quantity: value} for a vessel of that length and beam [ft]."""
    entry = TABLE_2[sea_state_number]
    _, pitch, _, heave, acceleration = next(b for b in entry["length"] if length_ft < b[0])
    _, roll, _ = next(b for b in entry["beam"] if beam_ft < b[0])
    return {"pitch_deg": pitch, "heave_ft": heave, "heave_acceleration_g": acceleration, "roll_deg": roll}


def significant_motions(response, significant_height, mean_period, speed=COMPARISON_SPEED):
    """{quantity: value} in Table 2's units from `response` in the recipe's sea."""
    omega = FREQUENCIES
    density = bretschneider_spectrum(significant_height, mean_period, "mean").density(omega)

    def m0(transfer):
        return np.trapezoid(np.abs(transfer) ** 2 * density, omega)
    head = response.transfer(omega, math.pi, speed)
    beam = response.transfer(omega, math.pi / 2, speed)
    omega_e = omega + omega ** 2 * speed / GRAVITY  # Eq. 4 with cos μ = −1
    return {"pitch_deg": math.degrees(2 * math.sqrt(m0(head[:, 4]))),
            "heave_ft": 4 * math.sqrt(m0(head[:, 2])) / FOOT,
            "heave_acceleration_g": 2 * math.sqrt(m0(omega_e ** 2 * head[:, 2])) / GRAVITY,
            "roll_deg": math.degrees(2 * math.sqrt(m0(beam[:, 3])))}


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


def table2_comparison(sea_states=(4, 5, 6), vessels=tuple(VESSELS)):
    """ComparisonRow for every vessel preset, sea state and Table 2 quantity."""
    rows = []
    for name in vessels:
        vessel = VESSELS[name]
        response = load_ship_response({"vessel": name})
        for number in sea_states:
            height = TABLE_2[number]["wave_height_ft"] * FOOT
            computed = significant_motions(response, height, sea_state(number).mean_period)
            table = table2_row(number, vessel.length / FOOT, vessel.beam / FOOT)
            rows += [ComparisonRow(name, number, q, computed[q], table[q]) for q in QUANTITIES]
    return rows


def comparison_markdown(rows):
    """The rows as one Markdown table, computed / Table 2 (ratio) per quantity."""
    header = "| vessel | sea state | " + " | ".join(QUANTITIES) + " |"
    lines = [header, "|" + "---|" * (2 + len(QUANTITIES))]
    cells = {}
    for row in rows:
        cells.setdefault((row.vessel, row.sea_state), {})[row.quantity] = (
            f"{row.computed:.2g} / {row.table:g} ({row.ratio:.2f})")
    for (vessel, number), by_quantity in cells.items():
        lines.append(f"| {vessel} | {number} | " + " | ".join(by_quantity.get(q, "") for q in QUANTITIES) + " |")
    return "\n".join(lines)

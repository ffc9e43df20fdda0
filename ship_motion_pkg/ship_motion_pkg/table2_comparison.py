"""The paper's Table 2 (ship response by sea state) against the RAOs of the Table 3 presets.

Table 2 of Love, Jansen & Pin ("On the Modeling of Robots Operating on Ships") lists, for
sea states 4–6, pitch, heave and heave acceleration by length band and roll by beam band.
It is transcribed in `TABLE_2` (feet, degrees, g as printed; two OCR slips of the source
text read as 0.10 and 2.1). The text cites its source as "[15]", but the reference list is
off by one there ([16] is cited for the navy web site listed as [15]), so the source is
most likely [14], DOD-STD-1399 Section 301A, "Ship Motion and Attitude". Which sea spectrum
that standard used is not stated in the paper and could not be checked here.

Which sea (decided before comparing, the same for every vessel and entry):

- Height: Table 2's own "Wave Ht" (6.8, 9.8, 17 ft = 2.07, 2.99, 5.18 m). Each lies in
  the height range of its sea state in the open-ocean sea-state code below (1.25–2.5,
  2.5–4, 4–6 m; means 1.88, 3.25, 5.0 m), while Table 1's sea state 6 (3.3–4.4 m) does not
  (tested). (6.8 and 9.8 ft are also the fully developed Pierson–Moskowitz height
  0.209 U²/g at Table 1's mid winds, 19 and 23 kn; 17 ft is not, that gives 13 ft at
  26.5 kn. So the origin of the heights is not settled.)
- Period: the most probable modal (peak) period of that code for the sea state,
  `MODAL_PERIOD` = 8.8, 9.7, 12.4 s (sea states 4, 5, 6), used as the Bretschneider peak
  period Tp (`spectra.bretschneider_spectrum(..., "peak")`). Source: the table "Open
  Ocean Annual Sea State Occurrences from Bales (1983) for the North Atlantic and the
  North Pacific", North Atlantic part, as reproduced at
  https://club.imarine.cn/shiptec/37723.html (checked there: heights, the modal-period
  5–95 percentile ranges 6.1–15.2, 8.3–15.5, 9.8–16.2 s, and the most probable modal
  periods, "based on periods associated with central frequencies included in Hindcast
  Climatology"). (The same figures are commonly attributed to the NATO hindcast of
  STANAG 4194 and reprinted in SNAME's Principles of Naval Architecture; neither
  attribution is checked here.) Table 1's mean periods (T1 = 4.95, 5.9, 7.05 s, i.e. Tp = 6.4,
  7.6, 9.1 s) give the long hulls waves so short that their heave and pitch excitation
  cancels along the length; `TABLE_1_RECIPE` keeps that comparison as a second table.
- Directions: short-crested, the cos² spreading of the paper's Eq. 2
  (`directions.spreading_directions`, `SPREADING_DIRECTIONS` bins), because open-ocean
  seas are short-crested and Table 2 describes what a ship typically meets. The
  predominant heading is the conventional reference heading of each motion: head seas
  (μ = 180°) for pitch, heave and heave acceleration, beam seas (μ = 90°) for roll; speed
  `COMPARISON_SPEED` (10 kn) throughout. This is not the heading of the largest motion
  for heave: every preset, and the S175 with strip-theory RAOs, heaves more in beam seas,
  where a long hull does not average the wave along its length. In sea states 4 and 5
  the beam-sea heave of every preset over 500 ft, and of the S175, is over twice Table
  2's (tested), so Table 2's heave is not the maximum over headings either.
- Point: the motions at the reference point of `response.base` (amidships, centreline,
  waterline). The paper gives motions at the longitudinal centre of gravity; the
  parametric hulls are fore-aft symmetric, so that is amidships, and the vertical
  motion of a point on the centreline at x = 0 is the heave whatever its height, so
  heave and its acceleration are those of the centre of gravity; rotations are the same
  at every point of the hull.

Statistics from the spectral moments of the response, integrated over wave frequency
(m0 of a response does not change with the Doppler map ω → ω_e) and summed over the
directions with their energy weights; heave acceleration uses ω_e⁴|H|² S(ω). The
integral runs over the fixed grid `FREQUENCIES`, not over the components of a record
(whose range holds a share of the wave m0 and so cuts the ω⁴-weighted tail): the
Bretschneider tail makes ω⁴S ~ 1/ω, whose integral diverges logarithmically, so the
acceleration converges only through the hull's RAO, which falls off exponentially
(the depth factor e^{−kT} and the averaging along the hull). It is converged to 1e-4 on
this grid for every preset (tested against a grid to 30 rad/s); the grid integration of
an undamped ω⁴ tail matches the exponential-integral closed form (tested).
Pitch, roll and heave acceleration: significant amplitude 2√m0. Heave: significant
double amplitude 4√m0, the statistic of the wave height: Table 2 gives heave up to
0.88 × the significant wave height (sea state 6, < 350 ft), which as a single amplitude
would need a heave RAO of 1.8 over the whole spectrum.

Table 2 is not self-consistent in one respect, which no sea can fix: its heave
acceleration over its heave single amplitude (½ the tabulated double amplitude) is the
same in every length band, ω² = 2.9, 2.1, 1.2 s⁻² in sea states 4, 5, 6, i.e. a
response period of 3.7, 4.3, 5.8 s. The long presets, and the S175 with strip-theory
RAOs, heave at longer periods than that in the seas that give them Table 2's heave, so
their heave acceleration falls short (tests/test_table2.py). At 10 kn in head seas a
3.7 s encounter period is met in waves of 1.08 rad/s, 53 m long, a sixth of the
carrier's length, where its heave RAO is 4e-5 (and 0.001 for the 564 ft ammunition ship):
the heave of a long rigid hull at its centre of gravity has almost no energy at that
period.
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

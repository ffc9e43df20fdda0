"""The paper's Table 2 against the Table 3 presets in sea states 4–6.

Primary comparison (`PRIMARY_RECIPE`: Table 2's wave height, the most probable modal
period of Bales (1983) as Tp, cos² short-crested, head seas for pitch and heave, beam seas
for roll, 10 kn): 71 of the 120 entries are within a factor of 2; they are listed in
`WITHIN_FACTOR_2`. The 49 others, by cause:

- heave acceleration of every preset of 350 ft and more (24): too small, 0.14–0.45.
  Table 2's acceleration over its heave implies a response period of 3.7–5.8 s in every
  length band (tested below), shorter than those hulls heave at in the seas that make
  their heave match; the S175's strip-theory RAOs fall short the same way (last test).
  Not a truncation of the ω_e⁴-weighted tail: the integrals are converged (tested).
- roll of the presets of 81–134 ft beam (16, not in sea state 6 for the 81–84 ft ones):
  too small, 0.18–0.47. Their natural roll periods (13.7, 14.8 s, from Table 2's own
  roll-period column) lie above the modal periods, where the spectrum holds little
  energy. Even in the longest seas of each sea state (Bales' 95-percentile modal
  periods, 15.2–16.2 s, at resonance) they reach only 0.40–0.54 of Table 2 with the
  assumed damping ratio 0.1, and 0.60–0.81 with 0.05: Table 2's roll of wide ships
  needs lighter damping and a sea with its energy at their natural period.
- pitch of the presets over 700 ft in sea state 4, and the carrier in 5 and 6 (6): too
  small, 0.15–0.48. Table 2 gives whole degrees; its 1° is the smallest value it lists.
- the two short presets in sea state 4 (3): heave (coastal patrol, rescue/salvage) and
  pitch (rescue/salvage) too large, 2.2–2.5.
"""

import math

import numpy as np
import pytest
from conftest import MSS_DATA
from scipy.special import exp1

from ship_motion_pkg.waves.sea_states import sea_state
from ship_motion_pkg.response import ShipResponse, load_ship_response
from ship_motion_pkg.waves.spectra import bretschneider_spectrum, characteristic_periods
from ship_motion_pkg.table2_comparison import (
    BALES_NORTH_ATLANTIC,
    FREQUENCIES,
    MODAL_PERIOD,
    PRIMARY_RECIPE,
    QUANTITIES,
    TABLE_1_RECIPE,
    TABLE_2,
    comparison_markdown,
    response_power,
    significant_motions,
    table2_comparison,
    table2_row,
)
from ship_motion_pkg.vessels import FOOT, GRAVITY, VESSELS

pytestmark = pytest.mark.slow  # every vessel and sea state, spectral moments to convergence

ALL_STATES = (4, 5, 6)


def entries(vessel, quantities, states=ALL_STATES):
    return {(vessel, s, q) for s in states for q in quantities}


# Primary recipe: the entries within a factor of 2 of Table 2 (71 of 120).
WITHIN_FACTOR_2 = (
    entries("aircraft_carrier", ["heave_ft"])
    | entries("queen_elizabeth_ii", ["heave_ft"])
    | entries("queen_elizabeth_ii", ["pitch_deg"], (5, 6))
    | entries("battleship", ["heave_ft"])
    | entries("battleship", ["pitch_deg"], (5, 6))
    | entries("amphibious_assault", ["heave_ft"])
    | entries("amphibious_assault", ["pitch_deg"], (5, 6))
    | entries("ammunition_ship", ["pitch_deg", "heave_ft"])
    | entries("ammunition_ship", ["roll_deg"], (6,))
    | entries("command_ship", ["pitch_deg", "heave_ft"])
    | entries("command_ship", ["roll_deg"], (6,))
    | entries("cruiser_destroyer", ["pitch_deg", "heave_ft", "roll_deg"])
    | entries("frigate", ["pitch_deg", "heave_ft", "roll_deg"])
    | entries("rescue_salvage", QUANTITIES)
    - {("rescue_salvage", 4, "pitch_deg"), ("rescue_salvage", 4, "heave_ft")}
    | entries("coastal_patrol", QUANTITIES) - {("coastal_patrol", 4, "heave_ft")}
)
TOO_LARGE = {
    ("rescue_salvage", 4, "pitch_deg"),
    ("rescue_salvage", 4, "heave_ft"),
    ("coastal_patrol", 4, "heave_ft"),
}

# Second recipe (Table 1's mean periods, long-crested): 29 of 120, every miss too small.
WITHIN_FACTOR_2_TABLE_1 = (
    {
        ("ammunition_ship", 6, "pitch_deg"),
        ("command_ship", 6, "pitch_deg"),
        ("frigate", 5, "pitch_deg"),
        ("cruiser_destroyer", 6, "pitch_deg"),
        ("cruiser_destroyer", 6, "roll_deg"),
        ("frigate", 6, "pitch_deg"),
        ("rescue_salvage", 6, "heave_acceleration_g"),
        ("rescue_salvage", 6, "roll_deg"),
    }
    | entries("frigate", ["roll_deg"])
    | entries("rescue_salvage", ["pitch_deg", "heave_ft"])
    | entries("coastal_patrol", QUANTITIES)
)


@pytest.fixture(scope="module")
def rows():
    return table2_comparison()


def key(row):
    return row.vessel, row.sea_state, row.quantity


def test_table_2_rows_by_length_and_beam_band():
    assert table2_row(5, 1092, 134) == {
        "pitch_deg": 1,
        "heave_ft": 2.1,
        "heave_acceleration_g": 0.07,
        "roll_deg": 9,
    }
    assert table2_row(4, 170, 33) == {
        "pitch_deg": 2,
        "heave_ft": 2.2,
        "heave_acceleration_g": 0.10,
        "roll_deg": 7,
    }
    assert table2_row(6, 445, 45) == {
        "pitch_deg": 3,
        "heave_ft": 11.7,
        "heave_acceleration_g": 0.21,
        "roll_deg": 19,
    }
    assert [TABLE_2[s]["wave_height_ft"] for s in ALL_STATES] == [6.8, 9.8, 17.0]


def test_recipe_seas_have_the_stated_height_and_periods():
    """Hs and periods from the spectra's own moments (independent of the conversion
    factors): Hs = Table 2's, Tp = the most probable modal period (Bales 1983), T1 = Table 1's midpoint.
    rel 1e-6: the moments are integrated to 1e-11."""
    for number, mean_period in zip(ALL_STATES, (4.95, 5.9, 7.05)):
        height = TABLE_2[number]["wave_height_ft"] * FOOT
        hs, tp, _, _ = characteristic_periods(PRIMARY_RECIPE.spectrum(number))
        assert (hs, tp) == pytest.approx((height, MODAL_PERIOD[number]), rel=1e-6)
        hs, _, t1, _ = characteristic_periods(TABLE_1_RECIPE.spectrum(number))
        assert (hs, t1) == pytest.approx((height, mean_period), rel=1e-6)
    assert PRIMARY_RECIPE.direction_count > 1 and TABLE_1_RECIPE.direction_count == 1


def test_table_2_heights_lie_in_the_height_ranges_of_the_bales_sea_states():
    """The docstring's reason for taking Table 2's own height: it falls in the open-ocean
    height range of its sea state (Bales 1983), Table 1's sea state 6 does not; and the
    most probable modal period lies in the modal-period range."""
    for number in ALL_STATES:
        (low, high), (shortest, longest), most_probable = BALES_NORTH_ATLANTIC[number]
        assert low <= TABLE_2[number]["wave_height_ft"] * FOOT <= high
        assert shortest < most_probable == MODAL_PERIOD[number] < longest
    (low, _), _, _ = BALES_NORTH_ATLANTIC[6]
    assert sea_state(6).significant_height < low


class ConstantResponse(ShipResponse):
    """Heave, pitch and roll RAOs given as functions of (ω, ω_e)."""

    def __init__(self, heave, rotation):
        self.heave, self.rotation = heave, rotation

    def transfer(self, omega, relative_heading, speed):
        omega_e = omega - omega**2 * speed * np.cos(relative_heading) / GRAVITY
        h = np.zeros((omega.size, 6), dtype=complex)
        h[:, 2] = self.heave(omega, omega_e)
        h[:, 3] = h[:, 4] = self.rotation(omega, omega_e)
        return h


@pytest.mark.parametrize("direction_count", [1, 15])
def test_statistics_against_closed_form_moments(direction_count):
    """m0 of ζ is Hs²/16 exactly for Bretschneider and the spreading weights sum to 1, so
    with RAO 1 the significant double amplitude 4√m0 is Hs; a constant rotation RAO c
    gives 2√m0 = c·Hs/2; a heave RAO 1/ω_e² (ω_e of each direction) makes the
    acceleration RAO 1, so its significant amplitude is Hs/2. Tolerance 0.05 %: the
    frequency grid loses 0.03 % of m0 above 8 rad/s."""
    height = TABLE_2[4]["wave_height_ft"] * FOOT
    sea = TABLE_1_RECIPE.spectrum(4)
    unit = significant_motions(
        response_power(ConstantResponse(lambda w, we: 1.0, lambda w, we: 0.01), direction_count), sea
    )
    assert unit["heave_ft"] * FOOT == pytest.approx(height, rel=5e-4)
    assert math.radians(unit["pitch_deg"]) == pytest.approx(0.01 * height / 2, rel=5e-4)
    assert math.radians(unit["roll_deg"]) == pytest.approx(0.01 * height / 2, rel=5e-4)
    inverse = significant_motions(
        response_power(ConstantResponse(lambda w, we: 1.0 / we**2, lambda w, we: 0.0), direction_count), sea
    )
    assert inverse["heave_acceleration_g"] * GRAVITY == pytest.approx(height / 2, rel=5e-4)


def test_acceleration_of_an_undamped_wave_tail_matches_the_exponential_integral():
    """Heave RAO 1, zero speed, long-crested: the acceleration spectrum is ω⁴S(ω) =
    A e^{−B/ω⁴}/ω, whose integral over [ω₁, ω₂] is (A/4)[E₁(B/ω₂⁴) − E₁(B/ω₁⁴)]
    (substitute u = B/ω⁴). It grows like (A/4)·4 ln ω₂ without bound, so the grid's
    upper end would set the answer if the hull's RAO did not fall off (next test).
    rel 1e-4: trapezoid on 1500 log-spaced points, smooth integrand (error ~1e-6)."""
    sea = PRIMARY_RECIPE.spectrum(4)
    b = 1.25 * sea.peak_frequency**4
    a = b * sea.significant_height**2 / 4.0
    unit_heave = ConstantResponse(lambda w, we: 1.0, lambda w, we: 0.0)
    for top in (8.0, 16.0):
        grid = np.geomspace(FREQUENCIES[0], top, 1500)
        computed = significant_motions(response_power(unit_heave, 1, speed=0.0, frequencies=grid), sea, grid)
        m4 = a / 4.0 * (exp1(b / top**4) - exp1(b / grid[0] ** 4))
        assert computed["heave_acceleration_g"] * GRAVITY == pytest.approx(2.0 * math.sqrt(m4), rel=1e-4)


@pytest.mark.parametrize("vessel", ["coastal_patrol", "frigate", "aircraft_carrier"])
def test_significant_values_are_converged_on_the_frequency_grid(vessel):
    """Against a grid wider at both ends (0.02–30 rad/s) and denser (4000 points, 1.9
    against 3.4 per mille apart): every significant value, heave acceleration included,
    within 1e-4. The shortest preset has the most high-frequency response, the longest
    the least (the others lie between)."""
    response = load_ship_response({"vessel": vessel})
    wide = np.geomspace(0.02, 30.0, 4000)
    coarse, fine = response_power(response, 15), response_power(response, 15, frequencies=wide)
    for number in ALL_STATES:
        sea = PRIMARY_RECIPE.spectrum(number)
        expected = significant_motions(fine, sea, wide)
        assert significant_motions(coarse, sea) == pytest.approx(expected, rel=1e-4)


def test_spreading_moves_energy_off_the_predominant_heading():
    """A pitch RAO ∝ |cos μ| (zero in beam seas) loses energy under cos² spreading by
    ∫(2/π)cos⁴x dx = 3/4 of its head-sea m0, so 2√m0 falls by √(3/4) (rel 1 %: 15 bins
    of 12° integrate cos⁴ to 0.3 %)."""

    class Cosine(ShipResponse):
        def transfer(self, omega, relative_heading, speed):
            h = np.zeros((omega.size, 6), dtype=complex)
            h[:, 4] = 0.01 * abs(math.cos(relative_heading))
            return h

    sea = PRIMARY_RECIPE.spectrum(5)
    long, short = (significant_motions(response_power(Cosine(), n), sea)["pitch_deg"] for n in (1, 15))
    assert short / long == pytest.approx(math.sqrt(0.75), rel=0.01)


def test_every_vessel_sea_state_and_quantity_is_compared(rows):
    assert {key(r) for r in rows} == {(v, s, q) for v in VESSELS for s in ALL_STATES for q in QUANTITIES}
    assert all(r.computed > 0 and math.isfinite(r.computed) for r in rows)


def test_listed_entries_are_within_a_factor_of_two_of_table_2(rows):
    assert len(WITHIN_FACTOR_2) == 71
    met = {key(r) for r in rows if 0.5 <= r.ratio <= 2.0}
    assert met == WITHIN_FACTOR_2, comparison_markdown(rows)


def test_the_other_entries_miss_in_the_stated_direction_and_are_marked(rows):
    table = comparison_markdown(rows)
    outside = [r for r in rows if key(r) not in WITHIN_FACTOR_2]
    assert len(outside) == 49
    assert {key(r) for r in outside if r.ratio > 2.0} == TOO_LARGE
    assert all(r.ratio < 0.5 for r in outside if key(r) not in TOO_LARGE)
    for r in outside:
        assert f"({r.ratio:.2f}*)" in table
    assert table.count("*)") == 49


def test_table_2_heave_acceleration_implies_one_short_period_per_sea_state():
    """Acceleration [m/s²] over heave single amplitude (½ the tabulated double amplitude)
    is ω² of the response; in every length band it is 2.9, 2.1, 1.2 s⁻² (periods 3.7,
    4.3, 5.8 s) within 5 % (the table's two-digit rounding)."""
    for number, omega_squared in zip(ALL_STATES, (2.93, 2.10, 1.16)):
        for _, _, _, heave_ft, acceleration_g in TABLE_2[number]["length"]:
            assert acceleration_g * GRAVITY / (heave_ft * FOOT / 2) == pytest.approx(omega_squared, rel=0.05)


def test_table_1_periods_give_the_second_table():
    rows = table2_comparison(recipe=TABLE_1_RECIPE)
    assert {key(r) for r in rows if 0.5 <= r.ratio <= 2.0} == WITHIN_FACTOR_2_TABLE_1
    assert all(r.ratio < 0.5 for r in rows if key(r) not in WITHIN_FACTOR_2_TABLE_1)


def test_wide_ships_roll_little_even_in_the_longest_seas_of_each_state():
    """The stated reason for the roll misses of the presets of 75 ft beam and more: in
    the sea of Bales' 95-percentile modal period (15.2, 15.5, 16.2 s, at or beyond their
    13.7–14.8 s natural periods) their roll is still under 0.55 of Table 2 (measured
    0.40–0.54) with the assumed damping ratio 0.1."""
    for name, v in VESSELS.items():
        if v.beam / FOOT < 75:
            continue
        power = response_power(load_ship_response({"vessel": name}), 15, quantities=["roll_deg"])
        for number in ALL_STATES:
            _, (_, longest), _ = BALES_NORTH_ATLANTIC[number]
            sea = bretschneider_spectrum(TABLE_2[number]["wave_height_ft"] * FOOT, longest, "peak")
            roll = significant_motions(power, sea)["roll_deg"]
            assert roll < 0.55 * table2_row(number, v.length / FOOT, v.beam / FOOT)["roll_deg"]


def test_motions_grow_with_sea_state_and_shrink_with_size(rows):
    value = {key(r): r.computed for r in rows}
    for v in VESSELS:
        for q in QUANTITIES:
            assert value[(v, 4, q)] < value[(v, 5, q)] < value[(v, 6, q)]
    for s in ALL_STATES:
        for q in QUANTITIES:
            assert value[("coastal_patrol", s, q)] > value[("aircraft_carrier", s, q)]


def test_markdown_table_has_a_row_per_vessel_and_sea_state(rows):
    table = comparison_markdown(rows)
    lines = table.splitlines()
    assert len(lines) == 2 + len(VESSELS) * 3
    assert lines[0].startswith("| vessel | sea state | pitch_deg")
    assert "| coastal_patrol | 6 |" in table


S175 = MSS_DATA / "s175.mat"


class BeamSeas(ShipResponse):
    """A response turned by 90°: its head-sea bins are the original's beam-sea bins
    (heave needs no encounter weighting, so `response_power` stays exact for it)."""

    def __init__(self, response):
        self.response = response

    def transfer(self, omega, relative_heading, speed):
        return self.response.transfer(omega, np.asarray(relative_heading) - math.pi / 2, speed)


def heave_ratios(response, length_ft, beam_ft):
    """{sea state: (head-sea, beam-sea) significant heave over Table 2's}."""
    head, beam = (response_power(r, 15, quantities=["heave_ft"]) for r in (response, BeamSeas(response)))
    ratios = {}
    for number in ALL_STATES:
        table = table2_row(number, length_ft, beam_ft)["heave_ft"]
        ratios[number] = tuple(
            significant_motions(p, PRIMARY_RECIPE.spectrum(number))["heave_ft"] / table for p in (head, beam)
        )
    return ratios


def test_heave_is_larger_in_beam_seas_so_table_2_heave_is_no_maximum_over_headings():
    """The docstring's statement about headings, for the presets: beam-sea heave exceeds
    head-sea heave everywhere, and in sea states 4 and 5 it is over twice Table 2's for
    every preset over 500 ft (measured 2.37–4.12)."""
    for name, v in VESSELS.items():
        ratios = heave_ratios(load_ship_response({"vessel": name}), v.length / FOOT, v.beam / FOOT)
        assert all(beam > head for head, beam in ratios.values())
        if v.length / FOOT > 500:
            assert ratios[4][1] > 2.0 and ratios[5][1] > 2.0


@pytest.mark.skipif(not S175.is_file(), reason=f"MSS data not found at {MSS_DATA}")
def test_strip_theory_heave_of_the_s175_is_larger_in_beam_seas_too():
    """The same with the S175's strip-theory RAOs (independent of the closed form):
    measured beam/Table 2 = 3.8, 2.5, 1.7 against head/Table 2 = 2.3, 1.7, 1.4."""
    ratios = heave_ratios(
        load_ship_response({"rao_source": "mss", "rao_file": str(S175)}), 175.0 / FOOT, 25.4 / FOOT
    )
    assert all(beam > head for head, beam in ratios.values())
    assert ratios[4][1] > 2.0 and ratios[5][1] > 2.0


@pytest.mark.skipif(not S175.is_file(), reason=f"MSS data not found at {MSS_DATA}")
def test_strip_theory_rao_of_a_575_ft_ship_cannot_meet_table_2_heave_and_acceleration_together():
    """The S175 (574 ft, beam 83 ft: Table 2's 500–700 ft row) with its MSS strip-theory
    RAOs in the primary recipe: its heave reaches Table 2's, but its heave acceleration,
    relative to Table 2's, is under half of its heave's relative value — Table 2's short
    implied acceleration period, not the closed-form model (measured 0.22–0.40)."""
    power = response_power(
        load_ship_response({"rao_source": "mss", "rao_file": str(S175)}), PRIMARY_RECIPE.direction_count
    )
    for number in ALL_STATES:
        table = table2_row(number, 175.0 / FOOT, 25.4 / FOOT)
        computed = significant_motions(power, PRIMARY_RECIPE.spectrum(number))
        heave, acceleration = (computed[q] / table[q] for q in ("heave_ft", "heave_acceleration_g"))
        assert heave > 1.0
        assert acceleration / heave < 0.5

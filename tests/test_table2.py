"""The paper's Table 2 against the Table 3 presets in sea states 4–6.

Which entries come within a factor of 2 is listed explicitly below. The others are all
too small (ratio < 0.5), for one physical reason: the sea states of the paper's Table 1
have short mean periods (T1 = 4.95, 5.9, 7.05 s, peak wave lengths 64–130 m), so the long
hulls bridge the waves and their heave and pitch excitation cancels along the length,
and their long natural roll periods (11.5–14.8 s) lie where those spectra hold little
energy. Table 2's values for the large ships imply much longer waves. The same shortfall
appears with the independent strip-theory RAOs of the S175 (the last test), so it is not
a defect of the parametric model alone.
"""
import math

import numpy as np
import pytest
from conftest import MSS_DATA

from ship_motion_pkg.sea_states import sea_state
from ship_motion_pkg.ship_response import ShipResponse, load_ship_response
from ship_motion_pkg.table2_comparison import (QUANTITIES, TABLE_2, comparison_markdown, significant_motions,
                                               table2_comparison, table2_row)
from ship_motion_pkg.vessels import FOOT, GRAVITY, VESSELS

WITHIN_FACTOR_2 = {
    ("ammunition_ship", 6, "pitch_deg"),
    ("command_ship", 6, "pitch_deg"),
    ("cruiser_destroyer", 6, "pitch_deg"), ("cruiser_destroyer", 6, "roll_deg"),
    ("frigate", 5, "pitch_deg"), ("frigate", 6, "pitch_deg"),
    ("frigate", 4, "roll_deg"), ("frigate", 5, "roll_deg"), ("frigate", 6, "roll_deg"),
    ("rescue_salvage", 4, "pitch_deg"), ("rescue_salvage", 5, "pitch_deg"), ("rescue_salvage", 6, "pitch_deg"),
    ("rescue_salvage", 4, "heave_ft"), ("rescue_salvage", 5, "heave_ft"), ("rescue_salvage", 6, "heave_ft"),
    ("rescue_salvage", 6, "heave_acceleration_g"), ("rescue_salvage", 6, "roll_deg"),
} | {("coastal_patrol", s, q) for s in (4, 5, 6) for q in QUANTITIES}


@pytest.fixture(scope="module")
def rows():
    return table2_comparison()


def test_table_2_rows_by_length_and_beam_band():
    assert table2_row(5, 1092, 134) == {"pitch_deg": 1, "heave_ft": 2.1, "heave_acceleration_g": 0.07, "roll_deg": 9}
    assert table2_row(4, 170, 33) == {"pitch_deg": 2, "heave_ft": 2.2, "heave_acceleration_g": 0.10, "roll_deg": 7}
    assert table2_row(6, 445, 45) == {"pitch_deg": 3, "heave_ft": 11.7, "heave_acceleration_g": 0.21, "roll_deg": 19}
    assert [TABLE_2[s]["wave_height_ft"] for s in (4, 5, 6)] == [6.8, 9.8, 17.0]


class ConstantResponse(ShipResponse):
    """Heave, pitch and roll RAOs given as functions of (ω, ω_e)."""

    def __init__(self, heave, rotation):
        self.heave, self.rotation = heave, rotation

    def transfer(self, omega, relative_heading, speed):
        omega_e = omega - omega ** 2 * speed * np.cos(relative_heading) / GRAVITY
        h = np.zeros((omega.size, 6), dtype=complex)
        h[:, 2] = self.heave(omega, omega_e)
        h[:, 3] = h[:, 4] = self.rotation(omega, omega_e)
        return h


def test_statistics_against_closed_form_moments():
    """m0 of ζ is Hs²/16 exactly for Bretschneider, so with RAO 1 the significant double
    amplitude 4√m0 is Hs; a constant rotation RAO c gives 2√m0 = c·Hs/2; a heave RAO
    1/ω_e² makes the acceleration RAO 1, so its significant amplitude is Hs/2. Tolerance
    0.05 %: the frequency grid loses 0.03 % of m0 above 8 rad/s."""
    height, period = 3.0, 6.0
    unit = significant_motions(ConstantResponse(lambda w, we: 1.0, lambda w, we: 0.01), height, period)
    assert unit["heave_ft"] * FOOT == pytest.approx(height, rel=5e-4)
    assert math.radians(unit["pitch_deg"]) == pytest.approx(0.01 * height / 2, rel=5e-4)
    assert math.radians(unit["roll_deg"]) == pytest.approx(0.01 * height / 2, rel=5e-4)
    inverse = significant_motions(ConstantResponse(lambda w, we: 1.0 / we ** 2, lambda w, we: 0.0), height, period)
    assert inverse["heave_acceleration_g"] * GRAVITY == pytest.approx(height / 2, rel=5e-4)


def test_every_vessel_sea_state_and_quantity_is_compared(rows):
    assert {(r.vessel, r.sea_state, r.quantity) for r in rows} == {
        (v, s, q) for v in VESSELS for s in (4, 5, 6) for q in QUANTITIES}
    assert all(r.computed > 0 and math.isfinite(r.computed) for r in rows)


def test_listed_entries_are_within_a_factor_of_two_of_table_2(rows):
    met = {(r.vessel, r.sea_state, r.quantity): r.ratio for r in rows if 0.5 <= r.ratio <= 2.0}
    assert set(met) == WITHIN_FACTOR_2, comparison_markdown(rows)


def test_the_entries_outside_a_factor_of_two_are_all_too_small(rows):
    outside = [r for r in rows if (r.vessel, r.sea_state, r.quantity) not in WITHIN_FACTOR_2]
    assert all(r.ratio < 0.5 for r in outside), [(r.vessel, r.sea_state, r.quantity) for r in outside if r.ratio >= 0.5]


def test_motions_grow_with_sea_state_and_shrink_with_size(rows):
    value = {(r.vessel, r.sea_state, r.quantity): r.computed for r in rows}
    for v in VESSELS:
        for q in QUANTITIES:
            assert value[(v, 4, q)] < value[(v, 5, q)] < value[(v, 6, q)]
    for s in (4, 5, 6):
        assert value[("coastal_patrol", s, "heave_ft")] > value[("aircraft_carrier", s, "heave_ft")]
        assert value[("coastal_patrol", s, "pitch_deg")] > value[("aircraft_carrier", s, "pitch_deg")]


def test_markdown_table_has_a_row_per_vessel_and_sea_state(rows):
    table = comparison_markdown(rows)
    lines = table.splitlines()
    assert len(lines) == 2 + len(VESSELS) * 3
    assert lines[0].startswith("| vessel | sea state | pitch_deg")
    assert "| coastal_patrol | 6 |" in table


S175 = MSS_DATA / "s175.mat"


@pytest.mark.skipif(not S175.is_file(), reason=f"MSS data not found at {MSS_DATA}")
def test_strip_theory_rao_of_a_575_ft_ship_falls_short_of_table_2_too():
    """The S175 (175 m = 574 ft, beam 83 ft: Table 2's 500–700 ft and 75–105 ft rows) with
    its MSS strip-theory RAOs, in the same recipe: every quantity below Table 2's value in
    sea states 4–6, and below half of it in sea state 4 — the shortfall of the large
    presets is the short-period sea, not the closed-form model."""
    response = load_ship_response({"rao_source": "mss", "rao_file": str(S175)})
    for number in (4, 5, 6):
        table = table2_row(number, 175.0 / FOOT, 25.4 / FOOT)
        computed = significant_motions(response, TABLE_2[number]["wave_height_ft"] * FOOT,
                                       sea_state(number).mean_period)
        ratios = [computed[q] / table[q] for q in QUANTITIES]
        assert max(ratios) < (0.5 if number == 4 else 1.0), ratios

"""Vessel presets: one per row of the paper's Table 3, consistent hull data."""

import math

import pytest

from ship_motion_pkg.response import load_ship_response
from ship_motion_pkg.vessels import (
    FOOT,
    GRAVITY,
    LONG_TON,
    SEAWATER_DENSITY,
    VESSELS,
    preset_table,
    roll_period_band,
)

# Table 3 of Love, Jansen & Pin as printed: title, displacement (tons), length (ft), beam (ft).
TABLE_3 = [
    ("Aircraft Carrier", 97000, 1092, 134),
    ("Queen Elizabeth II", 66000, 887, 103),
    ("Battleship", 59000, 860, 108),
    ("Amphibious Assault", 40500, 844, 106),
    ("Ammunition ship", 18000, 564, 81),
    ("Command Ship", 14640, 520, 84),
    ("Cruiser, Destroyer", 9600, 567, 55),
    ("Frigates", 4100, 445, 45),
    ("Rescue, Salvage", 3280, 255, 51),
    ("Coastal Patrol", 331, 170, 33),
]


def test_every_table_3_row_is_a_preset_with_its_dimensions_in_si():
    by_title = {v.title: v for v in VESSELS.values()}
    assert len(VESSELS) == len(TABLE_3)
    for title, tons, length_ft, beam_ft in TABLE_3:
        v = by_title[title]
        assert v.displacement == pytest.approx(tons * 2240 * 0.45359237)  # long tons of 2240 lb
        assert v.length == pytest.approx(length_ft * 0.3048)
        assert v.beam == pytest.approx(beam_ft * 0.3048)
        assert v.name == v.name.lower() and " " not in v.name


@pytest.mark.parametrize("name", sorted(VESSELS))
def test_hull_data_is_consistent_and_plausible(name):
    v = VESSELS[name]
    # Archimedes: the assumed C_b and the derived draught displace what Table 3 says.
    assert SEAWATER_DENSITY * v.block_coefficient * v.length * v.beam * v.draught == pytest.approx(
        v.displacement
    )
    # Proportions of real displacement hulls (ranges of the naval and merchant ships of Table 3).
    assert 0.35 <= v.block_coefficient <= 0.75
    assert 0.05 <= v.draught / v.beam <= 0.45
    assert 4.0 <= v.length / v.beam <= 11.0
    assert 0.5 <= v.metacentric_height <= 6.0
    # GM is chosen so that T = 2π·0.4B/√(g·GM) is Table 2's roll period for the beam band.
    period = 2 * math.pi * 0.4 * v.beam / math.sqrt(GRAVITY * v.metacentric_height)
    assert period == pytest.approx(roll_period_band(v.beam / FOOT), rel=1e-12)


def test_roll_period_bands_of_table_2():
    assert [roll_period_band(b) for b in (33, 49.9, 50, 74, 75, 104, 105, 134)] == [
        7.1,
        7.1,
        11.5,
        11.5,
        13.7,
        13.7,
        14.8,
        14.8,
    ]


@pytest.mark.parametrize("name", sorted(VESSELS))
def test_every_preset_loads(name):
    response = load_ship_response({"vessel": name})
    assert response.length == VESSELS[name].length


def test_preset_table_lists_every_preset():
    table = preset_table()
    assert all(f"| {name} |" in table for name in VESSELS)
    assert LONG_TON == pytest.approx(1016.0469088)

"""The CSV RAO table: round trip of known values, interpolation, port/starboard
completion, and one-line refusals naming the file and line for malformed tables."""

import math
import os

import numpy as np
import pytest
from shipsim_common.node_main import ConfigurationError

from ship_motion_pkg.response.table import COLUMNS, DOFS, load_table_response
from ship_motion_pkg.response import load_ship_response

G = 9.80665
OMEGA = [0.2, 0.5, 1.0]
SPEEDS = [0.0, 5.0]


def known_rao(omega, heading_deg, speed, dof):
    """A smooth made-up RAO with a different value for every grid point and DOF, and
    the port/starboard symmetry of a real hull (sway, roll, yaw odd in the heading)."""
    mu = math.radians(heading_deg)
    index = DOFS.index(dof)
    odd = index in (1, 3, 5)
    shape = math.sin(mu) if odd else (1.0 + 0.5 * math.cos(mu))
    value = shape * (1.0 + 0.1 * index) / (1.0 + omega) * (1.0 + 0.02 * speed)
    return value * np.exp(1j * (0.3 * index + omega + 0.01 * speed))


def table_text(headings, rows=None, header=",".join(COLUMNS)):
    lines = ["# made-up RAOs for the tests", header]
    for speed in SPEEDS:
        for heading in headings:
            for dof in DOFS:
                for omega in OMEGA:
                    h = known_rao(omega, heading, speed, dof)
                    lines.append(
                        f"{omega},{heading},{speed},{dof},{float(abs(h))!r},{float(np.degrees(np.angle(h)))!r}"
                    )
    return "\n".join(lines if rows is None else rows(lines)) + "\n"


def write(tmp_path, text, name="rao.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_full_circle_table_round_trips_at_the_grid_points(tmp_path):
    headings = [0, 90, 180, 270]
    response = load_ship_response(
        {"rao_source": "table", "rao_file": str(write(tmp_path, table_text(headings)))}
    )
    for speed in SPEEDS:
        for heading in headings:
            h = response.transfer(np.array(OMEGA), math.radians(heading), speed)
            expected = [[known_rao(w, heading, speed, d) for d in DOFS] for w in OMEGA]
            np.testing.assert_allclose(h, expected, rtol=1e-12, atol=1e-15)


def test_table_interpolates_linearly_between_grid_points(tmp_path):
    response = load_table_response(write(tmp_path, table_text([0, 90, 180, 270])))
    h = response.transfer(np.array([0.35]), math.radians(45), 2.5)[0]
    corners = [known_rao(w, m, v, d) for d in DOFS for w in (0.2, 0.5) for m in (0, 90) for v in (0.0, 5.0)]
    expected = np.array(corners).reshape(6, 8).mean(axis=1)  # the centre of the cell: equal weights
    np.testing.assert_allclose(h, expected, rtol=1e-12)


def test_half_circle_table_is_completed_by_symmetry(tmp_path):
    """A table over 0–180° gives the port side by H_j(−μ) = s_j H_j(μ), s = (+,−,+,−,+,−);
    `known_rao` has that symmetry, so the completed side must equal it too."""
    response = load_table_response(write(tmp_path, table_text([0, 90, 180])))
    h = response.transfer(np.array(OMEGA), math.radians(270), 5.0)
    expected = [[known_rao(w, 270, 5.0, d) for d in DOFS] for w in OMEGA]
    np.testing.assert_allclose(h, expected, rtol=1e-12, atol=1e-15)


def test_comments_and_blank_lines_are_skipped(tmp_path):
    text = table_text([0, 90, 180], rows=lambda lines: lines[:2] + ["", "# a comment"] + lines[2:])
    load_table_response(write(tmp_path, text))


def replace_line(number, new):
    """Rows transform: line `number` of the file (1-based, after the comment line) → new."""

    def rows(lines):
        lines = list(lines)
        lines[number - 1] = new
        return lines

    return rows


BAD_TABLES = [
    ("empty", lambda: "", "empty, needs the header"),
    ("comments only", lambda: "# nothing\n\n", "empty, needs the header"),
    ("header only", lambda: "omega,heading_deg,speed,dof,amplitude,phase_deg\n", "no data rows"),
    (
        "wrong columns",
        lambda: table_text([0, 180], header="freq,heading,speed,dof,amp,phase"),
        "line 2: header is",
    ),
    (
        "missing column",
        lambda: table_text([0, 180], rows=replace_line(3, "0.2,0,0.0,surge,1.0")),
        "line 3: 5 columns, needs 6",
    ),
    (
        "not a number",
        lambda: table_text([0, 180], rows=replace_line(4, "0.2,0,0.0,sway,big,0")),
        "line 4: amplitude 'big' is not a number",
    ),
    (
        "NaN",
        lambda: table_text([0, 180], rows=replace_line(5, "0.2,0,0.0,heave,nan,0")),
        "line 5: amplitude is nan",
    ),
    (
        "unknown dof",
        lambda: table_text([0, 180], rows=replace_line(6, "0.2,0,0.0,bob,1,0")),
        "line 6: dof 'bob'",
    ),
    (
        "negative amplitude",
        lambda: table_text([0, 180], rows=replace_line(3, "0.2,0,0.0,surge,-1,0")),
        "line 3: amplitude -1 outside",
    ),
    (
        "heading out of range",
        lambda: table_text([0, 180], rows=replace_line(3, "0.2,400,0.0,surge,1,0")),
        "line 3: heading_deg 400 outside",
    ),
    (
        "zero frequency",
        lambda: table_text([0, 180], rows=replace_line(3, "0,0,0.0,surge,1,0")),
        "line 3: omega 0 outside",
    ),
    (
        "non-monotonic frequency",
        lambda: table_text([0, 180], rows=replace_line(4, "0.1,0,0.0,surge,1,0")),
        "line 4: omega 0.1 does not increase (previous 0.2)",
    ),
    (
        "duplicate row",
        lambda: table_text([0, 180], rows=replace_line(4, "0.2,0,0.0,surge,1,0")),
        "line 4: omega 0.2 does not increase",
    ),
    (
        "missing dof",
        lambda: table_text([0, 180], rows=lambda lines: [line for line in lines if ",yaw," not in line]),
        "no rows for speed 0, heading 0, yaw",
    ),
    (
        "frequencies differ",
        lambda: table_text([0, 180], rows=replace_line(5, "0.6,0,0.0,surge,1,0")),
        "line 5: the frequencies for speed 0, heading 0, surge differ from those of the other series (0.2, 0.5, 1)",
    ),
    ("no 180", lambda: table_text([0, 90]), "headings 0..90 deg must include 0 and reach 180"),
    ("no 0", lambda: table_text([90, 180]), "must include 0"),
]


@pytest.mark.parametrize("name, text, expected", BAD_TABLES, ids=[b[0] for b in BAD_TABLES])
def test_malformed_tables_are_refused_in_one_line_naming_file_and_line(tmp_path, name, text, expected):
    path = write(tmp_path, text())
    with pytest.raises(ConfigurationError) as error:
        load_ship_response({"rao_source": "table", "rao_file": str(path)})
    message = str(error.value)
    assert "\n" not in message and f"rao_file '{path}'" in message and expected in message, message


def test_undecodable_file_is_refused(tmp_path):
    path = tmp_path / "binary.csv"
    path.write_bytes(b"\xff\xfe\x00omega\x9c\n")
    with pytest.raises(ConfigurationError) as error:
        load_table_response(path)
    assert "cannot be read" in str(error.value) and str(path) in str(error.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files whatever their permissions")
def test_unreadable_file_is_refused(tmp_path):
    path = write(tmp_path, table_text([0, 180]))
    path.chmod(0)
    with pytest.raises(ConfigurationError) as error:
        load_table_response(path)
    assert "cannot be read" in str(error.value)

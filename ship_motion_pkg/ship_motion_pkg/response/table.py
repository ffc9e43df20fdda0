"""RAOs from a plain CSV table that a user fills from their own seakeeping code.

The narrative (what it does and why) is in docs/ship_motion.md.
"""

import csv
import math
from collections import Counter

import numpy as np
from shipsim_common.errors import ConfigurationError

from ship_motion_pkg.response.grid import RaoGrid

COLUMNS = ("omega", "heading_deg", "speed", "dof", "amplitude", "phase_deg")
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def _rows(path):
    """(line number, fields) of the data rows after the header; errors name the file."""
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            lines = [
                (n, line)
                for n, line in enumerate(stream, start=1)
                if line.strip() and not line.lstrip().startswith("#")
            ]
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigurationError(f"rao_file '{path}': cannot be read ({error})") from None
    if not lines:
        raise ConfigurationError(f"rao_file '{path}': empty, needs the header {','.join(COLUMNS)} and rows")
    parsed = list(zip((n for n, _ in lines), csv.reader(line for _, line in lines)))
    number, header = parsed[0]
    if tuple(cell.strip() for cell in header) != COLUMNS:
        raise ConfigurationError(
            f"rao_file '{path}', line {number}: header is {','.join(header)!r}, needs {','.join(COLUMNS)}"
        )
    if len(parsed) == 1:
        raise ConfigurationError(f"rao_file '{path}': no data rows after the header")
    return parsed[1:]


def _parse(path, number, fields):
    where = f"rao_file '{path}', line {number}"
    if len(fields) != len(COLUMNS):
        raise ConfigurationError(
            f"{where}: {len(fields)} columns, needs {len(COLUMNS)} ({','.join(COLUMNS)})"
        )
    values = {}
    for name, text in zip(COLUMNS, fields):
        text = text.strip()
        if name == "dof":
            if text not in DOFS:
                raise ConfigurationError(f"{where}: dof {text!r} is not one of {', '.join(DOFS)}")
            values[name] = text
            continue
        try:
            value = float(text)
        except ValueError:
            raise ConfigurationError(f"{where}: {name} {text!r} is not a number") from None
        if not math.isfinite(value):
            raise ConfigurationError(f"{where}: {name} is {text}, needs a finite number")
        values[name] = value
    checks = [
        ("omega", values["omega"] > 0, "> 0 rad/s"),
        ("heading_deg", 0 <= values["heading_deg"] < 360, "in [0, 360)"),
        ("speed", values["speed"] >= 0, ">= 0 m/s"),
        ("amplitude", values["amplitude"] >= 0, ">= 0"),
    ]
    for name, ok, allowed in checks:
        if not ok:
            raise ConfigurationError(f"{where}: {name} {values[name]:g} outside the allowed range, {allowed}")
    return values


def load_table_response(path):
    """A RaoGrid from the CSV table at `path` (format above); ConfigurationError if malformed."""
    series = {}
    for number, fields in _rows(path):
        row = _parse(path, number, fields)
        key = (row["speed"], row["heading_deg"], row["dof"])
        points = series.setdefault(key, [])
        if points and row["omega"] <= points[-1][0]:
            raise ConfigurationError(
                f"rao_file '{path}', line {number}: omega {row['omega']:g} does not increase "
                f"(previous {points[-1][0]:g}) in the series speed {key[0]:g}, "
                f"heading {key[1]:g}, {key[2]}"
            )
        points.append((row["omega"], row["amplitude"] * np.exp(1j * math.radians(row["phase_deg"])), number))
    speeds = sorted({key[0] for key in series})
    headings = sorted({key[1] for key in series})
    # The frequency set most series share; the odd one out is the one to report.
    omega = list(Counter(tuple(w for w, _, _ in points) for points in series.values()).most_common(1)[0][0])
    for speed in speeds:
        for heading in headings:
            for dof in DOFS:
                points = series.get((speed, heading, dof))
                if points is None:
                    raise ConfigurationError(
                        f"rao_file '{path}': no rows for speed {speed:g}, "
                        f"heading {heading:g}, {dof} (the table must be a full grid)"
                    )
                if [w for w, _, _ in points] != omega:
                    line = next((n for (w, _, n), o in zip(points, omega) if w != o), points[-1][2])
                    raise ConfigurationError(
                        f"rao_file '{path}', line {line}: the frequencies for speed {speed:g}, heading "
                        f"{heading:g}, {dof} differ from those of the other series "
                        f"({', '.join(f'{o:g}' for o in omega)})"
                    )
    if len(omega) < 2:
        raise ConfigurationError(
            f"rao_file '{path}': needs at least 2 frequencies per series, has {len(omega)}"
        )
    if headings[0] != 0 or headings[-1] < 180:
        raise ConfigurationError(
            f"rao_file '{path}': headings {headings[0]:g}..{headings[-1]:g} deg must "
            "include 0 and reach 180 or beyond"
        )
    values = np.array(
        [
            [[[series[(s, h, d)][i][1] for d in DOFS] for s in speeds] for h in headings]
            for i in range(len(omega))
        ]
    )
    return RaoGrid(omega, np.radians(headings), speeds, values, source=f"rao_file '{path}'")

"""The operability report of a campaign's rows: the share of cases within a tip-error
tolerance per controller, polar operability diagrams (heading around, sea state or
significant wave height radially, colour = tip error) and the limiting sea state per
heading and controller. What it draws and why: docs/campaigns.md.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bringup_scripts.campaign.cases import FAILED, OK

METRES_PER_INCH = 0.0254
TIP_METRICS = tuple(
    f"tip_{frame}_{part}_m"
    for frame in ("deck", "world")
    for part in ("rms", "horizontal_rms", "horizontal_max", "vertical_rms", "vertical_max")
)
DEFAULT_METRIC = "tip_deck_rms_m"
# Columns that are not groups of the limiting table: the radial axis, the heading, the
# controller, and the seed (a cell holds the worst of its seeds).
NOT_GROUPS = (
    "controller",
    "wave_heading",
    "wave_heading_deg",
    "seed",
    "sea_state",
    "significant_wave_height",
)


def radial_axis(rows: list[dict]) -> str:
    """`sea_state` when every case names a Table 1 sea state, else `significant_wave_height`."""
    return "sea_state" if rows and all(r["sea_state"] >= 0 for r in rows) else "significant_wave_height"


def within(row: dict, metric: str, tolerance_m: float) -> bool:
    """A case is operable when it ran to the end and its tip error is within the tolerance."""
    return row["status"] == OK and row[metric] <= tolerance_m


def controllers(rows):
    return list(dict.fromkeys(r["controller"] for r in rows))


@dataclass
class PolarGrid:
    """One controller's cells: headings [deg] (columns), radial values (rows), `error` the
    worst tip error [m] over each cell's cases (nan: none ran to a result), `operable`
    whether every case of the cell is within the tolerance."""

    controller: str
    radial: str
    headings: np.ndarray
    radii: np.ndarray
    error: np.ndarray  # (len(radii), len(headings))
    operable: np.ndarray  # bool, same shape
    cases: np.ndarray  # int, same shape


def polar_grid(rows, controller, metric, tolerance_m, radial=None) -> PolarGrid:
    radial = radial or radial_axis(rows)
    mine = [r for r in rows if r["controller"] == controller]
    headings = np.array(sorted({r["wave_heading_deg"] for r in mine}))
    radii = np.array(sorted({r[radial] for r in mine}))
    shape = (len(radii), len(headings))
    error, operable, cases = np.full(shape, np.nan), np.ones(shape, bool), np.zeros(shape, int)
    for r in mine:
        i, j = int(np.searchsorted(radii, r[radial])), int(np.searchsorted(headings, r["wave_heading_deg"]))
        cases[i, j] += 1
        operable[i, j] &= within(r, metric, tolerance_m)
        if r["status"] != FAILED and r[metric] is not None and not math.isnan(r[metric]):
            error[i, j] = np.fmax(error[i, j], r[metric])
    operable &= cases > 0  # a cell no case ran in is not known to be operable
    return PolarGrid(controller, radial, headings, radii, error, operable, cases)


def limiting_value(radii, operable):
    """The highest radial value up to which every cell is operable; None if not the lowest."""
    limit = None
    for value, ok in zip(radii, operable):
        if not ok:
            break
        limit = value
    return limit


def limiting_table(rows, metric, tolerance_m, radial=None, swept=()):
    """{(group values..., heading deg): {controller: limit or None}} and the group names: the
    `swept` axes other than the heading, the radial axis, the controller and the seed."""
    radial = radial or radial_axis(rows)
    names = [n for n in swept if n not in NOT_GROUPS and n != radial]
    table = {}
    groups = sorted({tuple(r.get(n) for n in names) for r in rows}, key=repr)
    for group in groups:
        members = [r for r in rows if tuple(r.get(n) for n in names) == group]
        for controller in controllers(members):
            grid = polar_grid(members, controller, metric, tolerance_m, radial)
            for j, heading in enumerate(grid.headings):
                table.setdefault(group + (float(heading),), {})[controller] = limiting_value(
                    grid.radii, grid.operable[:, j]
                )
    return table, names


def _edges(centres, pad):
    centres = np.asarray(centres, dtype=float)
    if len(centres) == 1:
        return np.array([centres[0] - pad, centres[0] + pad])
    middle = (centres[1:] + centres[:-1]) / 2
    return np.concatenate(
        [[centres[0] - (middle[0] - centres[0])], middle, [centres[-1] + (centres[-1] - middle[-1])]]
    )


def polar_figure(grid: PolarGrid, tolerance_m: float, metric: str):
    """The matplotlib Figure of one controller's polar operability diagram: each cell
    coloured by `grid.error` in inches, cells outside the tolerance crossed."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.0, 5.2))
    axes = figure.add_subplot(projection="polar")
    axes.set_theta_zero_location("S")  # following seas (0 deg) at the bottom, head seas on top
    axes.set_theta_direction(-1)
    low, high = min(0.0, grid.headings[0]), max(180.0, grid.headings[-1])
    theta = np.radians(np.clip(_edges(grid.headings, 7.5), low, high))  # the half circle swept
    radius = _edges(grid.radii, 0.5 if grid.radial == "sea_state" else 0.25)
    radius = np.maximum(radius, 0.0)
    mesh = axes.pcolormesh(theta, radius, grid.error / METRES_PER_INCH, cmap="viridis", shading="flat")
    mesh.set_clim(
        0.0, max(np.nanmax(grid.error, initial=0.0) / METRES_PER_INCH, tolerance_m / METRES_PER_INCH)
    )
    outside = ~grid.operable
    if outside.any():
        rr, hh = np.meshgrid(grid.radii, grid.headings, indexing="ij")
        axes.scatter(
            np.radians(hh[outside]), rr[outside], marker="x", color="red", s=30, label="outside tolerance"
        )
        axes.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.12), fontsize=8)
    axes.set_rorigin(float(radius[0]) - (radius[-1] - radius[0]) * 0.4)
    axes.set_ylim(radius[0], radius[-1])
    axes.set_thetamin(float(low))
    axes.set_thetamax(float(high))
    axes.set_yticks(grid.radii)
    axes.set_xticks(np.radians(grid.headings))
    unit = "sea state" if grid.radial == "sea_state" else "H1/3 [m]"
    axes.set_title(f"{grid.controller}: wave heading [deg] around, {unit} radially", fontsize=10)
    bar = figure.colorbar(mesh, ax=axes, shrink=0.8, pad=0.1)
    bar.set_label(f"{metric.removesuffix('_m')} [in] (worst of a cell)")
    bar.ax.axhline(tolerance_m / METRES_PER_INCH, color="red", linewidth=1.5)
    return figure


def _value(value):
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def write_report(folder, rows, campaign_name, swept=(), metric=DEFAULT_METRIC, tolerance_in=1.0) -> Path:
    """DIR/report.md and DIR/polar_<controller>.png of `rows` (the results table's rows) of a
    campaign sweeping the axes `swept`; the path of report.md."""
    folder = Path(folder)
    tolerance_m = tolerance_in * METRES_PER_INCH
    radial = radial_axis(rows)
    counts = {s: sum(r["status"] == s for r in rows) for s in (OK, "stopped", FAILED)}
    lines = [
        f"# Campaign {campaign_name}: operability",
        "",
        f"{len(rows)} cases ({counts[OK]} ok, {counts['stopped']} stopped early, {counts[FAILED]} failed). "
        f"A case is within tolerance when it ran to the end with `{metric}` ≤ {tolerance_in:g} in "
        f"({tolerance_m * 1000:.1f} mm).",
        "",
        "## Cases within tolerance",
        "",
        "| controller | cases | within | % within | stopped | failed |",
        "|---|---|---|---|---|---|",
    ]
    for controller in controllers(rows):
        mine = [r for r in rows if r["controller"] == controller]
        inside = sum(within(r, metric, tolerance_m) for r in mine)
        lines.append(
            f"| {controller} | {len(mine)} | {inside} | {100.0 * inside / len(mine):.1f} | "
            f"{sum(r['status'] == 'stopped' for r in mine)} | {sum(r['status'] == FAILED for r in mine)} |"
        )
    lines += [
        "",
        "## Polar operability diagrams",
        "",
        f"Heading around (0° following seas at the bottom, 180° head seas on top), {radial} radially; "
        "colour: the worst tip error of the cell's cases (over seeds and any other axis); red crosses: "
        "a case of the cell is outside the tolerance or did not run to the end.",
        "",
    ]
    for controller in controllers(rows):
        grid = polar_grid(rows, controller, metric, tolerance_m, radial)
        figure = polar_figure(grid, tolerance_m, metric)
        name = f"polar_{controller}.png"
        figure.savefig(folder / name, dpi=110, bbox_inches="tight")
        lines += [f"![{controller}]({name})", ""]
    table, groups = limiting_table(rows, metric, tolerance_m, radial, swept)
    names = controllers(rows)
    lines += [
        f"## Limiting {radial} per heading",
        "",
        f"The highest {radial} up to which every case of the heading is within tolerance; "
        "“none”: not even the lowest swept; the highest swept: all within.",
        "",
        "| " + " | ".join([*groups, "heading [deg]", *names]) + " |",
        "|" + "---|" * (len(groups) + 1 + len(names)),
    ]
    for key, limits in table.items():
        cells = [_value(v) for v in key[:-1]] + [f"{key[-1]:g}"]
        cells += ["none" if limits.get(c) is None else _value(limits[c]) for c in names]
        lines.append("| " + " | ".join(cells) + " |")
    failed = [r for r in rows if r["status"] != OK]
    if failed:
        lines += [
            "",
            "## Cases that did not run to the end",
            "",
            "| case | status | error |",
            "|---|---|---|",
        ]
        lines += [f"| {r['case']} | {r['status']} | {r['error'].replace('|', '/')} |" for r in failed]
    path = folder / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path

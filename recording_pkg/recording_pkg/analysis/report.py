"""The report of one or several runs: report.md, a self-contained report.html and PNG figures.

The page is built once as a list of blocks (headings, paragraphs, tables, bullet lists,
rows of figures) and written both as Markdown and as HTML (images embedded as data
URIs, so the file travels alone). In reading order:

1. Summary: one row per run (experiment) with its controller(s), sea, reference point
   (a letter; the wording once, below) and the tip error RMS and peak, horizontal and
   vertical, in inches (deck frame), beside what the paper reports for that experiment;
   then the paper's findings against ours with a verdict each (findings.py).
2. Tip response figures like the paper's Figs. 6-9: per sea (runs sharing one sea are a
   family), the runs of one controller each overlaid on common axes, horizontal and
   vertical side by side; a run that switched controllers has its own, the switches
   marked.
3. Fig. 1: the Bretschneider spectra of Table 1's sea states (the model, sea_model.py)
   with the Welch estimate of each sea's recorded wave elevation and its 95 % band,
   and per sea the RAO-weighted deck-motion spectra with the records' estimates.
4. Ship motion per sea (shown once for the runs that share it): significant amplitude,
   RMS and peak per DOF in m and deg; the deck acceleration at the mount in m/s² and g;
   the recorded wave elevation.
5. Torques per run and joint (RMS, peak, share of the limit, saturated samples) and the
   control effort ratio between the controllers of a family.
6. Detail: the tip error in deck and world (m and in), the runs' files, the controller
   switches and watchdog events.

Every figure is FIGURE_SIZE_PX (or DECK_SPECTRA_SIZE_PX) pixels: two fit side by side on
a 1920 px screen at 100 %. Numbers come from metrics.json's entries, never typed in.
"""

import base64
import html
import json
import os
import re
from dataclasses import dataclass, field
from typing import List

import numpy as np
from matplotlib.figure import Figure  # without pyplot: no GUI backend, faster to import

from recording_pkg.analysis import findings as paper_findings
from recording_pkg.analysis import sea_model
from recording_pkg.analysis.metrics import (
    METRES_PER_FOOT,
    METRES_PER_INCH,
    PAPER_WINDOW_S,
    SHIP_DOFS,
    missing_states_text,
    ship_motion,
    spectrum_with_band,
    tip_errors,
)

FIGURE_DPI = 100
FIGURE_SIZE_PX = (920, 440)  # one plot: ≥ 900 px wide, two per row on a 1920 px screen
DECK_SPECTRA_SIZE_PX = (920, 760)  # two plots stacked, each the full width
PLOT_BUCKETS = 2000  # a line keeps each bucket's min and max: the envelope a figure can show
ELEVATION_SEGMENT_S = 40.0  # Welch segments of Fig. 1: 0.16 rad/s resolution, 5 segments in 120 s
SPECTRUM_OMEGA = np.linspace(0.05, 4.0, 800)  # rad/s, Fig. 1's axis
DECK_SPECTRA_OMEGA_MAX = 2.5  # rad/s: ship motion has no energy left above
DEGREES = 180.0 / np.pi


# ---- blocks -------------------------------------------------------------------------------


@dataclass
class Heading:
    level: int
    text: str


@dataclass
class Paragraph:
    text: str


@dataclass
class Table:
    header: List[str]
    rows: List[List[str]]
    name: str = ""  # an id for the HTML (tests find tables by it)


@dataclass
class Bullets:
    items: List[object]  # str, or (str, [sub-items])


@dataclass
class FigureRow:
    figures: List[tuple]  # (title, file name in figures/)


@dataclass
class Page:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks):
        self.blocks.extend(blocks)


def _cell_md(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(page):
    lines = [f"# {page.title}", ""]
    for block in page.blocks:
        if isinstance(block, Heading):
            lines += ["#" * block.level + " " + block.text, ""]
        elif isinstance(block, Paragraph):
            lines += [block.text, ""]
        elif isinstance(block, Table):
            if not block.rows:
                continue
            lines.append("| " + " | ".join(_cell_md(h) for h in block.header) + " |")
            lines.append("|" + "---|" * len(block.header))
            lines += ["| " + " | ".join(_cell_md(c) for c in row) + " |" for row in block.rows]
            lines.append("")
        elif isinstance(block, Bullets):
            for item in block.items:
                text, subs = item if isinstance(item, tuple) else (item, [])
                lines.append(f"- {text}")
                lines += [f"  - {sub}" for sub in subs]
            lines.append("")
        elif isinstance(block, FigureRow):
            lines += [" ".join(f"![{title}](figures/{name})" for title, name in block.figures), ""]
    return "\n".join(lines).rstrip() + "\n"


def _inline_html(text):
    text = html.escape(str(text), quote=False)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", text)


HTML_STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 16px; color: #222; font-size: 15px; }
h1 { font-size: 26px; margin: 0 0 8px 0; } h2 { margin-top: 28px; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 8px 0 16px 0; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eef2f7; } tr:nth-child(even) td { background: #fafafa; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
.figures { display: flex; flex-wrap: wrap; gap: 12px; margin: 8px 0 16px 0; }
.figures figure { margin: 0; } .figures img { display: block; }
figcaption { font-size: 13px; color: #555; }
"""

# Set on load: what the browser rendered, for a test to read from the DOM.
HTML_CHECK = """
window.addEventListener("load", function () {
  var images = Array.prototype.map.call(document.images, function (image) {
    return {alt: image.alt, width: image.naturalWidth, height: image.naturalHeight, complete: image.complete};
  });
  var tables = Array.prototype.map.call(document.querySelectorAll("table"), function (table) {
    var box = table.getBoundingClientRect();
    return {id: table.id, rows: table.rows.length, width: box.width, height: box.height};
  });
  document.getElementById("render-check").textContent = JSON.stringify({images: images, tables: tables});
});
"""


def _looks_numeric(text):
    return bool(re.fullmatch(r"[-+]?[0-9][0-9.,eE+\-]*( ?[x%])?", str(text).strip()))


def html_page(page, figures_folder):
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(page.title)}</title>",
        f"<style>{HTML_STYLE}</style>",
        f"<script>{HTML_CHECK}</script>",
        "</head><body>",
        f"<h1>{_inline_html(page.title)}</h1>",
    ]
    for block in page.blocks:
        if isinstance(block, Heading):
            out.append(f"<h{block.level}>{_inline_html(block.text)}</h{block.level}>")
        elif isinstance(block, Paragraph):
            out.append(f"<p>{_inline_html(block.text)}</p>")
        elif isinstance(block, Table):
            if not block.rows:
                continue
            identifier = f' id="{html.escape(block.name)}"' if block.name else ""
            out.append(
                f"<table{identifier}><thead><tr>"
                + "".join(f"<th>{_inline_html(h)}</th>" for h in block.header)
                + "</tr></thead><tbody>"
            )
            for row in block.rows:
                out.append(
                    "<tr>"
                    + "".join(
                        f'<td class="number">{_inline_html(c)}</td>'
                        if _looks_numeric(c)
                        else f"<td>{_inline_html(c)}</td>"
                        for c in row
                    )
                    + "</tr>"
                )
            out.append("</tbody></table>")
        elif isinstance(block, Bullets):
            out.append("<ul>")
            for item in block.items:
                text, subs = item if isinstance(item, tuple) else (item, [])
                inner = "".join(f"<li>{_inline_html(s)}</li>" for s in subs)
                out.append(f"<li>{_inline_html(text)}" + (f"<ul>{inner}</ul>" if subs else "") + "</li>")
            out.append("</ul>")
        elif isinstance(block, FigureRow):
            out.append('<div class="figures">')
            for title, name in block.figures:
                with open(os.path.join(figures_folder, name), "rb") as handle:
                    data = base64.b64encode(handle.read()).decode("ascii")
                width, height = png_size(os.path.join(figures_folder, name))
                out.append(
                    f'<figure><img alt="{html.escape(title)}" data-file="{html.escape(name)}" '
                    f'width="{width}" height="{height}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{_inline_html(title)}</figcaption></figure>"
                )
            out.append("</div>")
    out += ['<pre id="render-check" hidden></pre>', "</body></html>"]
    return "\n".join(out) + "\n"


def png_size(path):
    """(width, height) in pixels from a PNG's IHDR."""
    with open(path, "rb") as handle:
        head = handle.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


# ---- figures ------------------------------------------------------------------------------


def decimated(t, y):
    """(t, y) reduced to the minimum and maximum of PLOT_BUCKETS equal slices (as drawn)."""
    if len(t) <= 2 * PLOT_BUCKETS:
        return t, y
    edges = np.linspace(0, len(t), PLOT_BUCKETS + 1).astype(int)
    low = np.minimum.reduceat(y, edges[:-1])
    high = np.maximum.reduceat(y, edges[:-1])
    at = t[edges[:-1]]
    return np.repeat(at, 2), np.column_stack([low, high]).ravel()


def _figure(size_px):
    return Figure(
        figsize=(size_px[0] / FIGURE_DPI, size_px[1] / FIGURE_DPI), dpi=FIGURE_DPI, layout="constrained"
    )


def _save(figure, path):
    figure.savefig(path, dpi=FIGURE_DPI)


def _inches_with_metres(ax, what):
    ax.set_ylabel(f"{what} [in]")
    ax.secondary_yaxis(
        "right", functions=(lambda inch: inch * METRES_PER_INCH, lambda m: m / METRES_PER_INCH)
    ).set_ylabel(f"{what} [m]")
    ax.grid(True, alpha=0.3)


def _component(e, direction):
    return np.hypot(e[:, 0], e[:, 1]) if direction == "horizontal" else e[:, 2]


def response_figure(curves, path, direction, title, switches=(), window=None):
    """Tip error against time in the deck frame, every (label, t, e) of `curves` on one
    axes: horizontal |(e_x, e_y)| or vertical e_z, inches (metres on the right);
    `switches`: (time, controller) marked by dashed lines; `window`: (start, end, label)
    shaded."""
    figure = _figure(FIGURE_SIZE_PX)
    ax = figure.subplots()
    if window is not None:
        ax.axvspan(window[0], window[1], color="grey", alpha=0.12, linewidth=0, label=window[2])
    for label, t, e in curves:
        ax.plot(*decimated(t, _component(e, direction) / METRES_PER_INCH), linewidth=0.8, label=label)
    for time_s, controller in switches:
        ax.axvline(time_s, color="black", linestyle="--", linewidth=1.0)
        ax.annotate(
            f"→ {controller} at {time_s:.1f} s",
            (time_s, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(4, -14),
            textcoords="offset points",
            fontsize="small",
        )
    ax.set_xlabel("t [s]")
    _inches_with_metres(ax, "|(e_x, e_y)|" if direction == "horizontal" else "e_z")
    ax.set_title(title, fontsize="medium")
    if direction == "horizontal":
        ax.set_ylim(bottom=0)
    if curves:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize="small", frameon=False)
    _save(figure, path)


def wave_spectra_figure(path, table1, seas):
    """Fig. 1: Table 1's Bretschneider spectra (thin), each sea's model spectrum (bold) and
    its recorded elevation's Welch estimate with the 95 % band. `seas`: [(title,
    SeaSpectra or None, (ω, S, low, high, ν) or None)]."""
    figure = _figure(FIGURE_SIZE_PX)
    ax = figure.subplots()
    colours = iter(["tab:red", "tab:blue", "tab:green", "tab:purple"])
    top = 1e-3
    for state in table1:
        ax.plot(SPECTRUM_OMEGA, state.density, color="grey", linewidth=0.7, alpha=0.8)
        peak = int(np.argmax(state.density))
        if state.density[peak] > 1e-3:
            ax.annotate(
                str(state.number),
                (SPECTRUM_OMEGA[peak], state.density[peak]),
                fontsize="x-small",
                color="dimgrey",
                xytext=(0, 2),
                textcoords="offset points",
                ha="center",
            )
        top = max(top, float(state.density[peak]))
    if table1:
        ax.plot([], [], color="grey", linewidth=0.7, label="Table 1 sea states 1-9 (Eq. 1, midpoints)")
    for title, model, estimate in seas:
        colour = next(colours, "black")
        if model is not None:
            ax.plot(
                SPECTRUM_OMEGA,
                model.wave,
                color=colour,
                linewidth=2.0,
                label=f"model: {title} (H1/3 {model.significant_height_m:.2f} m)",
            )
        if estimate is not None:
            omega, density, low, high, nu = estimate
            keep = (omega > 0) & (omega <= SPECTRUM_OMEGA[-1])
            ax.fill_between(
                omega[keep],
                low[keep],
                high[keep],
                color=colour,
                alpha=0.2,
                linewidth=0,
                label=f"95 % band (ν = {nu:.1f})",
            )
            ax.plot(
                omega[keep],
                density[keep],
                color=colour,
                linestyle="--",
                marker=".",
                markersize=3,
                linewidth=1.0,
                label=f"recorded elevation, Welch: {title}",
            )
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 2 * top)
    ax.set_xlim(0, SPECTRUM_OMEGA[-1])
    ax.set(
        xlabel="ω [rad/s]",
        ylabel="S(ω) [m²·s/rad]",
        title="Wave spectra: Bretschneider (paper Eq. 1, Table 1; cf. Fig. 1) and the recorded sea",
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper right")
    _save(figure, path)


def deck_spectra_figure(path, title, model, records):
    """RAO-weighted deck-motion spectra |H_j|²·S (solid) and the record's Welch estimates
    (dashed): translations [m²·s/rad] above, rotations [deg²·s/rad] below."""
    figure = _figure(DECK_SPECTRA_SIZE_PX)
    axes = figure.subplots(2, 1, sharex=True)
    for row, (dofs, unit, scale) in enumerate(
        ((SHIP_DOFS[:3], "m²·s/rad", 1.0), (SHIP_DOFS[3:], "deg²·s/rad", DEGREES**2))
    ):
        ax = axes[row]
        for k, dof in enumerate(dofs):
            colour = f"C{k}"
            if model is not None:
                ax.plot(
                    SPECTRUM_OMEGA,
                    model.dofs[dof] * scale,
                    color=colour,
                    linewidth=1.6,
                    label=f"{dof}: |H|²·S (model)",
                )
            if dof in records:
                omega, density = records[dof]
                keep = (omega > 0) & (omega <= SPECTRUM_OMEGA[-1])
                ax.plot(
                    omega[keep],
                    density[keep] * scale,
                    color=colour,
                    linestyle="--",
                    linewidth=1.0,
                    label=f"{dof}: recorded (Welch)",
                )
        ax.set_ylabel(f"S(ω) [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper right", ncol=2)
    axes[1].set_xlabel("ω [rad/s]")
    axes[0].set_xlim(0, DECK_SPECTRA_OMEGA_MAX)
    axes[0].set_title(f"Deck motion spectra at the mount: {title}", fontsize="medium")
    _save(figure, path)


# ---- tables and text ----------------------------------------------------------------------


def _number(value, digits=4):
    """`digits` significant digits, without an exponent for large numbers (torques in N·m)."""
    if value is None:
        return "—"
    if abs(value) >= 10**digits:
        return f"{value:.0f}"
    return f"{value:.{digits}g}"


def _inches(value):
    return "—" if value is None else f"{value:.3g}"


def _slug(text):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "run"


def sea_title(sea):
    """A short name of a run's sea from its parameters (metrics `sea`)."""
    p = sea.get("parameters") or {}
    if not p:
        return "sea of the recording (no sea_state parameters in its metadata)"
    if p.get("motion_model") == "regular":
        periods = sorted({float(x) for x in p.get("regular_periods", [6.0] * 6)})
        return "regular waves: one sinusoid per DOF, period " + ", ".join(f"{x:g}" for x in periods) + " s"
    if p.get("sea_state", 5) >= 0:
        wave = f"sea state {p.get('sea_state', 5)} of Table 1"
    else:
        height = float(p.get("significant_wave_height", 2.134))
        wave = (
            f"H1/3 {height:.2f} m ({height / METRES_PER_FOOT:.1f} ft), "
            f"{p.get('period_kind', 'mean')} period {float(p.get('wave_period', 6.0)):g} s"
        )
    heading = np.degrees(float(p.get("wave_heading", np.pi)))
    return (
        f"irregular waves: {p.get('spectrum', 'bretschneider')}, {wave}, {p.get('vessel', 'frigate')}, "
        f"heading {heading:.0f}°, seed {p.get('seed', 1)}"
    )


def sea_groups(metrics):
    """[(key, [run indices])] in the order of the runs: runs on one sea share a group."""
    groups = {}
    for i, m in enumerate(metrics):
        key = (m.get("sea") or {}).get("key") or f"run {i}"
        groups.setdefault(key, []).append(i)
    return list(groups.items())


def switches_of(m):
    return paper_findings.effective_switches(m["controller_switches"])


def controllers_text(m):
    switches = switches_of(m)
    if not switches:
        return "—"
    if len(switches) == 1:
        return switches[0]["controller"]
    return " → ".join(f"{s['controller']} ({s['time_s']:.1f} s)" for s in switches)


_CONTROLLER_PREFIX = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*: ")


def reference_wording(m):
    """The run's reference in words, each point once: consecutive pieces holding the same
    point in the same frame merged, the controller that holds it left out (the summary
    names the controllers)."""
    error = m["tip_error"]
    pieces = error.get("reference") or []
    if not pieces or error.get("reference_pieces", len(pieces)) > len(pieces):
        return error.get("setpoint", "—")
    merged = []
    for piece in pieces:
        if (
            merged
            and piece["frame"] == merged[-1]["frame"]
            and piece["point_m"] == merged[-1]["point_m"]
            and piece["point_m"] is not None
        ):
            continue
        merged.append(piece)
    texts = [_CONTROLLER_PREFIX.sub("", piece["source"]) for piece in merged]
    if len(merged) == 1:
        return texts[0]
    return "; ".join(f"from {piece['start_s'] or 0.0:.3f} s: {text}" for piece, text in zip(merged, texts))


def reference_letters(metrics):
    """({reference wording: letter}, [letter per run]): each distinct reference once."""
    letters, per_run = {}, []
    for m in metrics:
        wording = reference_wording(m)
        if wording not in letters:
            letters[wording] = chr(ord("A") + len(letters)) if len(letters) < 26 else f"R{len(letters) + 1}"
        per_run.append(letters[wording])
    return letters, per_run


def summary_table(metrics, labels, groups, letters):
    sea_of = {}
    for number, (_, members) in enumerate(groups, start=1):
        for i in members:
            sea_of[i] = f"S{number}"
    rows = []
    for i, (m, label) in enumerate(zip(metrics, labels)):
        deck = m["tip_error"].get("deck")
        cells = [
            _inches(deck[d][f"{s}_in"]) if deck else "—"
            for d in ("horizontal", "vertical")
            for s in ("rms", "max")
        ]
        rows.append(
            [label, controllers_text(m), sea_of[i], letters[i]]
            + cells
            + [paper_findings.paper_beside(dict(m, label=label))]
        )
    return Table(
        [
            "experiment",
            "controller",
            "sea",
            "reference",
            "horizontal RMS [in]",
            "horizontal peak [in]",
            "vertical RMS [in]",
            "vertical peak [in]",
            "the paper reports",
        ],
        rows,
        "summary",
    )


def findings_table(found):
    rows = [[f.title, f"“{f.paper}”", f.citation, f.paper_figure, f.ours, f.verdict] for f in found]
    return Table(["finding", "the paper's statement", "where", "paper", "ours", "verdict"], rows, "findings")


def delay_pairs(metrics):
    """[(index with delay 0, index with delay 1)] of runs on the same sea with the same
    controller that differ in the simulator's command_delay_steps (0 and 1)."""
    runs = {}
    for i, m in enumerate(metrics):
        delay = m.get("command_delay_steps")
        if delay in (0, 1):
            key = ((m.get("sea") or {}).get("key"), controllers_text(m))
            runs.setdefault(key, {}).setdefault(delay, i)
    return [(pair[0], pair[1]) for pair in runs.values() if len(pair) == 2]


def delay_table(metrics, labels, pairs):
    """Tip error RMS with and without the computation delay, per pair of delay_pairs."""
    rows = []
    for without, with_delay in pairs:
        cells = []
        for d in ("horizontal", "vertical"):
            rms = [
                metrics[i]["tip_error"].get("deck", {}).get(d, {}).get("rms_in")
                for i in (without, with_delay)
            ]
            cells += [_inches(rms[0]), _inches(rms[1])]
            cells.append(f"{rms[1] / rms[0]:.3g}" if None not in rms and rms[0] > 0 else "—")
        rows.append(
            [f"{labels[without]} / {labels[with_delay]}", controllers_text(metrics[with_delay])] + cells
        )
    return Table(
        [
            "runs (delay 0 / 1)",
            "controller",
            "horizontal RMS, 0 [in]",
            "horizontal RMS, 1 [in]",
            "ratio 1/0",
            "vertical RMS, 0 [in]",
            "vertical RMS, 1 [in]",
            "ratio 1/0",
        ],
        rows,
        "delay",
    )


def error_table(metrics, labels):
    rows = []
    for m, label in zip(metrics, labels):
        for frame in ("deck", "world"):
            entry = m["tip_error"].get(frame)
            if entry is None:
                continue
            cells = [
                f"{_number(entry[d][s + '_m'])} m ({_number(entry[d][s + '_in'], 3)} in)"
                for d in ("horizontal", "vertical")
                for s in ("rms", "max")
            ]
            rows.append([label, frame] + cells)
    return Table(
        ["run", "frame", "horizontal RMS", "horizontal max", "vertical RMS", "vertical max"],
        rows,
        "tip-error",
    )


def ship_motion_table(metrics, labels, groups):
    """One row per sea and DOF (a sea shown once for the runs sharing it), angles in deg."""
    rows = []
    for number, (_, members) in enumerate(groups, start=1):
        m = metrics[members[0]]
        for dof in SHIP_DOFS:
            s = m["ship_motion"].get(dof)
            if s is None:
                continue
            shown = s["display"]
            rows.append(
                [
                    f"S{number}",
                    dof,
                    shown["unit"],
                    _number(shown["significant_amplitude"]),
                    _number(shown["rms"]),
                    _number(shown["peak"]),
                    _number(s["peak_period_s"], 3),
                ]
            )
    return Table(
        ["sea", "DOF", "unit", "significant amplitude (2σ)", "RMS (σ)", "peak |x − mean|", "peak period [s]"],
        rows,
        "ship-motion",
    )


def acceleration_table(metrics, groups):
    rows = []
    for number, (_, members) in enumerate(groups, start=1):
        accel = metrics[members[0]].get("deck_acceleration") or {}
        for component in ("vertical", "horizontal", "total"):
            a = accel.get(component)
            if a is None:
                continue
            rows.append(
                [
                    f"S{number}",
                    component,
                    _number(a["rms_mps2"]),
                    _number(a["peak_mps2"]),
                    _number(a["rms_g"], 3),
                    _number(a["peak_g"], 3),
                ]
            )
    return Table(
        ["sea", "deck acceleration at the mount", "RMS [m/s²]", "peak [m/s²]", "RMS [g]", "peak [g]"],
        rows,
        "deck-acceleration",
    )


def elevation_table(metrics, groups, models):
    rows = []
    for number, (key, members) in enumerate(groups, start=1):
        if (metrics[members[0]].get("sea") or {}).get("motion_model") == "regular":
            continue  # sinusoids per DOF: no wave
        w = metrics[members[0]].get("wave_elevation") or {}
        model = models.get(key)
        if not w and model is None:
            continue
        model_height = (
            f"{model.significant_height_m:.3g} m ({model.significant_height_m / METRES_PER_FOOT:.3g} ft)"
            if model is not None
            else "—"
        )
        recorded = (
            f"{w['significant_height_m']:.3g} m ({w['significant_height_ft']:.3g} ft)"
            if w
            else "not recorded"
        )
        rows.append([f"S{number}", model_height, recorded, _number(w.get("rms_m")), _number(w.get("peak_m"))])
    return Table(
        ["sea", "H1/3 of the model (4√m0)", "H1/3 recorded (4σ)", "RMS [m]", "peak [m]"],
        rows,
        "wave-elevation",
    )


def torque_table(metrics, labels):
    rows = []
    for m, label in zip(metrics, labels):
        commands = m["torque"]["commands"]
        for joint, stats in m["torque"]["applied"].items():
            beyond = ", ".join(
                f"{name} {joints[joint]['beyond_limit_samples']}"
                for name, joints in sorted(commands.items())
                if "beyond_limit_samples" in joints.get(joint, {})
            )
            share = stats.get("peak_share_of_limit")
            rows.append(
                [
                    label,
                    joint,
                    _number(stats["rms_Nm"]),
                    _number(stats["peak_Nm"]),
                    _number(stats.get("limit_Nm")),
                    "—" if share is None else f"{100 * share:.1f} %",
                    str(stats.get("saturated_samples", "—")),
                    beyond or "—",
                ]
            )
    return Table(
        [
            "run",
            "joint",
            "RMS [N·m]",
            "peak [N·m]",
            "limit [N·m]",
            "peak / limit",
            "samples at the limit",
            "commands beyond the limit (per controller)",
        ],
        rows,
        "torque",
    )


def effort_table(metrics, labels, groups):
    """Per family: each run's effort RMS |τ| and its ratio to the family's PD run."""
    rows = []
    for number, (_, members) in enumerate(groups, start=1):
        baseline = next(
            (
                metrics[i]["torque"].get("effort_rms_Nm")
                for i in members
                if paper_findings.controller_of(metrics[i]) == "pd"
            ),
            None,
        )
        for i in members:
            effort = metrics[i]["torque"].get("effort_rms_Nm")
            ratio = f"{effort / baseline:.3g}" if effort is not None and baseline else "—"
            rows.append([f"S{number}", labels[i], controllers_text(metrics[i]), _number(effort), ratio])
    return Table(["sea", "run", "controller", "effort: RMS of |τ| [N·m]", "effort / PD's"], rows, "effort")


def run_note(m):
    """What a reader of the tables must know about the recording itself."""
    notes = [
        "truncated: recovered complete chunks" if m["truncated"] else "",
        missing_states_text(m["missing_states"]),
    ]
    return "; ".join(note for note in notes if note)


# ---- the report ---------------------------------------------------------------------------


@dataclass
class Written:
    report: str
    html: str
    figures: dict  # file name -> (width, height) expected


def _model_spectra(groups, metrics, notes):
    models = {}
    for key, members in groups:
        parameters = (metrics[members[0]].get("sea") or {}).get("parameters") or {}
        if not parameters:
            continue
        try:
            model = sea_model.run_sea_spectra(parameters, SPECTRUM_OMEGA)
        except sea_model.ModelUnavailable as error:
            notes.append(f"model spectra of {sea_title(metrics[members[0]]['sea'])}: {error}")
            continue
        if model is not None:
            models[key] = model
    return models


def write_report(runs, metrics, labels, folder):
    """Write metrics.json, report.md, report.html and figures/*.png into `folder`; return
    the report.md path (write_report_files returns all of them)."""
    return write_report_files(runs, metrics, labels, folder).report


def write_report_files(runs, metrics, labels, folder):
    figures = os.path.join(folder, "figures")
    os.makedirs(figures, exist_ok=True)
    with open(os.path.join(folder, "metrics.json"), "w") as handle:
        json.dump({"runs": [dict(m, label=label) for m, label in zip(metrics, labels)]}, handle, indent=2)
    labelled = [dict(m, label=label) for m, label in zip(metrics, labels)]
    groups = sea_groups(metrics)
    letters, per_run = reference_letters(metrics)
    drawn, notes = {}, []

    page = Page("Shipboard manipulator runs")
    page.add(
        Paragraph(
            "Tip error of the arm held still relative to the deck, against the paper the simulator "
            'implements (Love, Jansen & Pin, "On the modeling of robots operating on ships"; §IV, '
            "Figs. 6-9: a 3-DOF arm with a 500 lb payload in sea state 5). Horizontal = |(e_x, e_y)|, "
            "vertical = e_z, in the deck frame, inches (the paper's unit)."
        )
    )
    page.add(Heading(2, "Summary"), summary_table(metrics, labels, groups, per_run))
    page.add(
        Paragraph(
            "Seas: "
            + "; ".join(
                f"**S{n}** {sea_title(metrics[members[0]].get('sea') or {})} "
                f"({', '.join(labels[i] for i in members)})"
                for n, (_, members) in enumerate(groups, start=1)
            )
            + "."
        )
    )
    page.add(
        Heading(3, "The paper's findings against ours"), findings_table(paper_findings.findings(labelled))
    )
    reference_items = []
    for wording, letter in letters.items():
        users = [label for label, mine in zip(labels, per_run) if mine == letter]
        reference_items.append((f"**{letter}** ({', '.join(users)}): {wording}", []))
    for m, label in zip(metrics, labels):
        for frame, why in m["tip_error"].get("left_out", {}).items():
            reference_items.append(f"{label}: {frame} left out: {why}")
    page.add(
        Heading(3, "Reference points"),
        Paragraph("What the tip error is measured from:"),
        Bullets(reference_items),
    )

    # Tip response, per sea: single-controller runs overlaid, switched runs on their own.
    page.add(Heading(2, "Tip response (cf. the paper's Figs. 6-9)"))
    errors = [tip_errors(run)[0].get("deck") for run in runs]
    for number, (_, members) in enumerate(groups, start=1):
        title = sea_title(metrics[members[0]].get("sea") or {})
        single = [i for i in members if len(switches_of(metrics[i])) <= 1 and errors[i] is not None]
        switched = [i for i in members if len(switches_of(metrics[i])) > 1 and errors[i] is not None]
        if single:
            page.add(Heading(3, f"S{number}: {title}"))
            row = []
            for direction in ("horizontal", "vertical"):
                name = f"S{number}_{direction}.png"
                curves = [(f"{labels[i]} ({controllers_text(metrics[i])})", *errors[i]) for i in single]
                irregular = (metrics[members[0]].get("sea") or {}).get("motion_model") == "irregular"
                response_figure(
                    curves,
                    os.path.join(figures, name),
                    direction,
                    f"{direction.capitalize()} tip error in the deck frame, S{number}",
                    window=(*PAPER_WINDOW_S, "90-120 s: RLC's benefit in the paper (§IV)")
                    if irregular
                    else None,
                )
                drawn[name] = FIGURE_SIZE_PX
                row.append((f"S{number} {direction} tip error", name))
            page.add(FigureRow(row))
        for i in switched:
            page.add(Heading(3, f"{labels[i]}: {controllers_text(metrics[i])} (S{number})"))
            row = []
            switches = [(s["time_s"], s["controller"]) for s in switches_of(metrics[i])[1:]]
            for direction in ("horizontal", "vertical"):
                name = f"{_slug(labels[i])}_{direction}.png"
                response_figure(
                    [(labels[i], *errors[i])],
                    os.path.join(figures, name),
                    direction,
                    f"{direction.capitalize()} tip error, {labels[i]} (switch marked)",
                    switches,
                )
                drawn[name] = FIGURE_SIZE_PX
                row.append((f"{labels[i]} {direction} tip error", name))
            page.add(FigureRow(row))

    # Fig. 1: the spectra.
    page.add(Heading(2, "Sea and ship-motion spectra (cf. the paper's Fig. 1)"))
    models = _model_spectra(groups, metrics, notes)
    try:
        table1 = sea_model.table1_spectra(SPECTRUM_OMEGA)
    except sea_model.ModelUnavailable as error:
        table1 = []
        notes.append(f"Table 1 spectra: {error}")
    seas, deck_rows = [], []
    for number, (key, members) in enumerate(groups, start=1):
        run = runs[members[0]]
        estimate = None
        regular = (metrics[members[0]].get("sea") or {}).get("motion_model") == "regular"
        if (
            run.wave_elevation is not None
            and len(run.wave_elevation.t) > 64
            and not regular
            and np.std(run.wave_elevation.values) > 0
        ):
            estimate = spectrum_with_band(
                run.wave_elevation.t, np.asarray(run.wave_elevation.values, dtype=float), ELEVATION_SEGMENT_S
            )
        if key in models or estimate is not None:
            seas.append((f"S{number}", models.get(key), estimate))
        motion = ship_motion(run)
        records = {}
        if motion is not None and len(motion[0]) > 64:
            t, dofs = motion
            for k, dof in enumerate(SHIP_DOFS):
                omega, density, *_ = spectrum_with_band(t, dofs[:, k], ELEVATION_SEGMENT_S)
                records[dof] = (omega, density)
        if key in models or (
            records and (metrics[members[0]].get("sea") or {}).get("motion_model") != "regular"
        ):
            name = f"S{number}_deck_spectra.png"
            deck_spectra_figure(os.path.join(figures, name), f"S{number}", models.get(key), records)
            drawn[name] = DECK_SPECTRA_SIZE_PX
            deck_rows.append((f"S{number} deck-motion spectra", name))
    wave_name = "fig1_wave_spectra.png"
    if table1 or seas:
        wave_spectra_figure(os.path.join(figures, wave_name), table1, seas)
        drawn[wave_name] = FIGURE_SIZE_PX
    page.add(
        Paragraph(
            "Left: the Bretschneider spectrum (paper §II, Eq. 1) of each sea state of Table 1 at its "
            "midpoints (grey, numbered), each irregular sea's model spectrum (bold) and the Welch "
            f"estimate of its recorded wave elevation (/ship/wave_elevation; Hann segments of "
            f"{ELEVATION_SEGMENT_S:g} s, half overlap) with its 95 % confidence band. Right: the deck's "
            "motion spectra at the mount, |H_j|²·S from the ship response (RAOs) of the run's "
            "parameters, with the Welch estimates of the recorded motion (dashed). A regular sea has no "
            "spectrum: its sinusoids are in the ship-motion table."
        )
    )
    row = ([("Wave spectra (Fig. 1)", wave_name)] if wave_name in drawn else []) + deck_rows
    for start in range(0, len(row), 2):
        page.add(FigureRow(row[start : start + 2]))
    if notes:
        page.add(Bullets(notes))

    # Ship motion in a seakeeping engineer's units.
    page.add(Heading(2, "Ship motion"))
    page.add(
        Paragraph(
            "Each sea once, for the runs that share it (S numbers as in the summary); motion of the deck "
            "origin (the mount) in world: surge, sway, heave in m, roll, pitch, yaw in deg; significant "
            "amplitude 2σ (half the significant double amplitude, cf. Table 1's significant wave height), "
            "RMS about the mean, peak deviation from the mean."
        )
    )
    page.add(
        ship_motion_table(metrics, labels, groups),
        acceleration_table(metrics, groups),
        elevation_table(metrics, groups, models),
    )

    pairs = delay_pairs(metrics)
    if pairs:
        page.add(
            Heading(2, "Computation delay"),
            Paragraph(
                "The same sea and controller with the simulator's `command_delay_steps` 0 (a command acts "
                "over the step of the state it answers) and 1 (the step after, as on a real controller, "
                "and what the PD is designed for: docs/controllers.md). Deck frame."
            ),
            delay_table(metrics, labels, pairs),
        )
    page.add(Heading(2, "Joint torque and control effort"))
    page.add(
        Paragraph(
            "Applied torque (/joint_states effort) per run and joint; the limit is the URDF's effort "
            "limit, which the simulator clips to (samples at the limit: saturated). Effort: the RMS over "
            "time of |τ| over the joints; its ratio to the PD run of the same sea."
        )
    )
    page.add(torque_table(metrics, labels), effort_table(metrics, labels, groups))

    page.add(Heading(2, "Detail"), Heading(3, "Tip error in deck and world"), error_table(metrics, labels))
    page.add(
        Heading(3, "Runs"),
        Table(
            ["run", "file", "duration [s]", "seed", "git commit", "note"],
            [
                [
                    label,
                    os.path.basename(m["file"]),
                    f"{m['duration_s']:.3f}",
                    m["seed"] or "—",
                    (m["git_commit"] or "—")[:12],
                    run_note(m) or "—",
                ]
                for m, label in zip(metrics, labels)
            ],
            "runs",
        ),
    )
    page.add(Heading(3, "Controller switches and watchdog events"))
    items = []
    for m, label in zip(metrics, labels):
        switches = (
            ", ".join(f"{s['controller']} at {s['time_s']:.3f} s" for s in m["controller_switches"])
            or "none recorded"
        )
        items.append(
            (
                f"{label}: controllers {switches}; {len(m['watchdog_events'])} watchdog events, "
                f"{len(m['diagnostic_events'])} non-OK diagnostics",
                [
                    f"{e['time_s']:.3f} s {e['level']} {e['name']}: {e['message']}"
                    for e in m["watchdog_events"][:10]
                ]
                + [
                    f"{name} silent for {gap['largest_gap_s']:.3f} s after t = {gap['at_s']:.3f} s "
                    f"({gap['count']} states not answered)"
                    for name, gap in sorted(m["torque"].get("command_gaps", {}).items())
                    if gap["count"]
                ],
            )
        )
    page.add(Bullets(items))

    report = os.path.join(folder, "report.md")
    with open(report, "w") as handle:
        handle.write(markdown(page))
    page_html = os.path.join(folder, "report.html")
    with open(page_html, "w") as handle:
        handle.write(html_page(page, figures))
    return Written(report, page_html, drawn)

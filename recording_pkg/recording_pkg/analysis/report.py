"""The Markdown report and its PNG figures, one or several runs side by side.

Figures follow the paper's: Fig. 1 (a spectrum, here of the recorded heave and pitch),
Figs. 6-9 (horizontal and vertical tip response; here the error from the setpoint, one
column per run, e.g. without and with RLC), errors in inches with metres on the right
axis.
"""

import json
import os

import numpy as np
from matplotlib.figure import Figure  # without pyplot: no GUI backend, faster to import

from recording_pkg.analysis.metrics import (
    METRES_PER_INCH,
    missing_states_text,
    motion_spectrum,
    ship_motion,
    tip_errors,
)

FIGURE_DPI = 110
PLOT_BUCKETS = 2000  # a line keeps each bucket's min and max: the envelope a figure can show


def decimated(t, y):
    """(t, y) reduced to the minimum and maximum of PLOT_BUCKETS equal slices (as drawn)."""
    if len(t) <= 2 * PLOT_BUCKETS:
        return t, y
    edges = np.linspace(0, len(t), PLOT_BUCKETS + 1).astype(int)
    low = np.minimum.reduceat(y, edges[:-1])
    high = np.maximum.reduceat(y, edges[:-1])
    at = t[edges[:-1]]
    return np.repeat(at, 2), np.column_stack([low, high]).ravel()


def _inches_with_metres(ax):
    ax.set_ylabel("error [in]")
    ax.secondary_yaxis(
        "right", functions=(lambda inch: inch * METRES_PER_INCH, lambda m: m / METRES_PER_INCH)
    ).set_ylabel("[m]")
    ax.grid(True, alpha=0.3)


def spectrum_figure(runs, labels, path):
    """Fig. 1 analogue: PSD of heave [m²·s/rad] and pitch [rad²·s/rad] against ω."""
    figure = Figure(figsize=(10, 3.6), layout="constrained")
    axes = figure.subplots(1, 2)
    drawn = False
    for run, label in zip(runs, labels):
        motion = ship_motion(run)
        if motion is None or len(motion[0]) < 16:
            continue
        t, dofs = motion
        for ax, column in zip(axes, (2, 4)):
            omega, psd = motion_spectrum(t, dofs[:, column])
            keep = omega <= 4.0
            ax.plot(omega[keep], psd[keep], label=label)
            drawn = True
    axes[0].set(title="heave", xlabel="ω [rad/s]", ylabel="S(ω) [m²·s/rad]")
    axes[1].set(title="pitch", xlabel="ω [rad/s]", ylabel="S(ω) [rad²·s/rad]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if drawn:
            ax.legend()
    figure.suptitle("Recorded ship motion spectrum (cf. paper Fig. 1)")
    figure.savefig(path, dpi=FIGURE_DPI)
    return drawn


def response_figure(errors, labels, path, vertical):
    """Figs. 6-9 analogue: tip error vs time, a column per run, rows deck and world.

    `errors` holds metrics.tip_errors(run)[0] of each run."""
    frames = [f for f in ("deck", "world") if any(f in e for e in errors)]
    if not frames:
        return False
    figure = Figure(figsize=(max(7.5, 4.2 * len(errors) + 1), 2.8 * len(frames)), layout="constrained")
    axes = figure.subplots(len(frames), len(errors), squeeze=False, sharex="col", sharey="row")
    components = ((2, "z"),) if vertical else ((0, "x"), (1, "y"))
    for column, (run_errors, label) in enumerate(zip(errors, labels)):
        for row, frame in enumerate(frames):
            ax = axes[row][column]
            if frame in run_errors:
                t, e = run_errors[frame]
                for k, name in components:
                    ax.plot(*decimated(t, e[:, k] / METRES_PER_INCH), linewidth=0.8, label=f"e_{name}")
                ax.legend(loc="upper right", fontsize="small")
            ax.set_title(f"{label} — {frame}", fontsize="medium")
            _inches_with_metres(ax)
            if row == len(frames) - 1:
                ax.set_xlabel("t [s]")
    kind = "Vertical" if vertical else "Horizontal"
    figure.suptitle(
        f"{kind} tip response: error from the setpoint (cf. paper Figs. {'7, 9' if vertical else '6, 8'})"
    )
    figure.savefig(path, dpi=FIGURE_DPI)
    return True


def _number(value, digits=4):
    return "—" if value is None else f"{value:.{digits}g}"


def _error_table(metrics, labels):
    lines = [
        "| run | frame | horizontal RMS | horizontal max | vertical RMS | vertical max |",
        "|---|---|---|---|---|---|",
    ]
    for m, label in zip(metrics, labels):
        for frame in ("deck", "world"):
            entry = m["tip_error"].get(frame)
            if entry is None:
                continue
            cells = []
            for direction in ("horizontal", "vertical"):
                for stat in ("rms", "max"):
                    cells.append(
                        f"{_number(entry[direction][stat + '_m'])} m ({_number(entry[direction][stat + '_in'], 3)} in)"
                    )
            lines.append(f"| {label} | {frame} | " + " | ".join(cells) + " |")
    return lines


def _reference_lines(metrics, labels):
    """Per run: what the tip error is measured from, the tips used, and what is left out."""
    lines = []
    for m, label in zip(metrics, labels):
        error = m["tip_error"]
        tips = ", ".join(f"{frame} from {source}" for frame, source in error["tip_source"].items())
        lines.append(f"- {label}: reference: {error['setpoint']}; tip {tips or 'not recorded'}")
        for frame, why in error.get("left_out", {}).items():
            lines.append(f"  - {frame}: left out: {why}")
    return lines


def _torque_table(metrics, labels):
    lines = ["| run | source | joint | RMS [N·m] | peak [N·m] |", "|---|---|---|---|---|"]
    for m, label in zip(metrics, labels):
        sources = [("applied", m["torque"]["applied"])] + sorted(m["torque"]["commands"].items())
        for source, joints in sources:
            for joint, stats in joints.items():
                lines.append(
                    f"| {label} | {source} | {joint} | {_number(stats['rms_Nm'])} | {_number(stats['peak_Nm'])} |"
                )
    return lines


def _ship_table(metrics, labels):
    lines = [
        "| run | motion | mean | std | min | max | 4σ | peak period [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m, label in zip(metrics, labels):
        for dof, s in m["ship_motion"].items():
            lines.append(
                f"| {label} | {dof} [{s['unit']}] | {_number(s['mean'])} | {_number(s['std'])} | "
                f"{_number(s['min'])} | {_number(s['max'])} | {_number(s['significant_double_amplitude'])} | "
                f"{_number(s['peak_period_s'], 3)} |"
            )
    return lines


def _run_note(m):
    """What a reader of the table must know about the recording itself."""
    notes = [
        "truncated: recovered complete chunks" if m["truncated"] else "",
        missing_states_text(m["missing_states"]),
    ]
    return "; ".join(note for note in notes if note)


def write_report(runs, metrics, labels, folder):
    """Write metrics.json, report.md and figures/*.png into `folder`; return the report path."""
    figures = os.path.join(folder, "figures")
    os.makedirs(figures, exist_ok=True)
    with open(os.path.join(folder, "metrics.json"), "w") as handle:
        json.dump({"runs": [dict(m, label=label) for m, label in zip(metrics, labels)]}, handle, indent=2)
    errors = [tip_errors(run)[0] for run in runs]
    drawn = {
        "ship_motion_spectrum.png": spectrum_figure(
            runs, labels, os.path.join(figures, "ship_motion_spectrum.png")
        ),
        "horizontal_response.png": response_figure(
            errors, labels, os.path.join(figures, "horizontal_response.png"), False
        ),
        "vertical_response.png": response_figure(
            errors, labels, os.path.join(figures, "vertical_response.png"), True
        ),
    }
    lines = [
        "# Shipboard manipulator runs",
        "",
        "| run | file | duration [s] | seed | git commit | setpoint | note |",
        "|---|---|---|---|---|---|---|",
    ]
    for m, label in zip(metrics, labels):
        lines.append(
            f"| {label} | {os.path.basename(m['file'])} | {m['duration_s']:.3f} | {m['seed'] or '—'} | "
            f"{(m['git_commit'] or '—')[:12]} | {m['tip_error'].get('setpoint', '—')} | "
            f"{_run_note(m)} |"
        )
    lines += (
        [
            "",
            "## Tip error",
            "",
            "Horizontal = |(e_x, e_y)|, vertical = e_z, from the reference; metres "
            "and inches (the paper's unit).",
            "",
        ]
        + _reference_lines(metrics, labels)
        + [""]
        + _error_table(metrics, labels)
    )
    for name, title in (
        ("horizontal_response.png", "Horizontal response"),
        ("vertical_response.png", "Vertical response"),
    ):
        if drawn[name]:
            lines += ["", f"![{title}](figures/{name})"]
    lines += ["", "## Joint torque", ""] + _torque_table(metrics, labels)
    lines += ["", "## Ship motion", ""] + _ship_table(metrics, labels)
    if drawn["ship_motion_spectrum.png"]:
        lines += ["", "![Ship motion spectrum](figures/ship_motion_spectrum.png)"]
    lines += ["", "## Controller switches and watchdog events", ""]
    for m, label in zip(metrics, labels):
        switches = (
            ", ".join(f"{s['controller']} at {s['time_s']:.3f} s" for s in m["controller_switches"])
            or "none recorded"
        )
        lines.append(
            f"- {label}: controllers {switches}; {len(m['watchdog_events'])} watchdog events, "
            f"{len(m['diagnostic_events'])} non-OK diagnostics"
        )
        for event in m["watchdog_events"][:10]:
            lines.append(f"  - {event['time_s']:.3f} s {event['level']} {event['name']}: {event['message']}")
    path = os.path.join(folder, "report.md")
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
    return path

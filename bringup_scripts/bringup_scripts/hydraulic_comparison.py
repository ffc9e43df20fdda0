"""`python -m bringup_scripts.hydraulic_comparison -o DIR`: the paper's experiments with
ideal torques and with hydraulic joints, side by side, in process.

The experiments of Sec. IV (regular waves with PD and RLC, irregular with PD, RLC and
ship_ff; bringup_scripts.experiments), each run twice on the same sea: every joint
`ideal_torque`, then every joint `hydraulic` (docs/hydraulics.md). Writes DIR/report.md
(the tip error of each pair, the pressures, valve currents and saturation of the
hydraulic runs) and DIR/figures/*.png (chamber pressures, valve currents, tip error).
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from shipsim_common.argument_types import positive_number
from shipsim_common.errors import ConfigurationError

from bringup_scripts.experiments import EXPERIMENTS
from bringup_scripts.inprocess_runner import run_scenario, sea_state_feed
from bringup_scripts.progress import Progress
from bringup_scripts.scenario import load_scenario

COMPARED = ("regular_pd", "regular_rlc", "irregular_pd", "irregular_rlc", "irregular_ship_ff")
INCH = 0.0254
ACTUATIONS = ("ideal_torque", "hydraulic")


def _tip_errors(result):
    """(horizontal |(e_x, e_y)|, vertical e_z) in the deck frame, m, from the start point."""
    error = result.tip_deck - result.tip_deck[0]
    return np.hypot(error[:, 0], error[:, 1]), error[:, 2]


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def run_pair(experiment, duration, ship_ff_lag=True):
    """{actuation: RunResult} of `experiment` over `duration` s, both on one sea."""

    def scenario_of(experiment):
        scenario = load_scenario(experiment.scenario)
        for section, values in getattr(experiment, "overrides", {}).items():
            scenario.setdefault(section, {}).update(values)
        return scenario

    sea = sea_state_feed(scenario_of(experiment), keep=True)
    results = {}
    for actuation in ACTUATIONS:
        scenario = scenario_of(experiment)
        scenario["simulator"]["actuator"] = actuation
        if actuation == "hydraulic" and ship_ff_lag and "ship_ff" in experiment.controllers:
            # The force loop's time constant (hydraulic_force_bandwidth, 10 Hz).
            bandwidth = scenario["simulator"].get("hydraulic_force_bandwidth", 10.0)
            scenario.setdefault("ship_ff", {})["actuator_lag"] = 1.0 / (2.0 * np.pi * bandwidth)
        results[actuation] = run_scenario(
            scenario,
            duration,
            schedule=experiment.schedule,
            controllers=list(experiment.controllers),
            sea=sea,
        )
    return results


def metrics(name, results):
    """One row of the comparison: tip errors of both runs, the hydraulic run's pressures and currents."""
    row = {"experiment": name}
    for actuation, result in results.items():
        horizontal, vertical = _tip_errors(result)
        row[actuation] = {
            "horizontal_rms_in": _rms(horizontal) / INCH,
            "horizontal_peak_in": float(np.abs(horizontal).max()) / INCH,
            "vertical_rms_in": _rms(vertical) / INCH,
            "vertical_peak_in": float(np.abs(vertical).max()) / INCH,
            "stopped": result.stopped,
        }
    hydraulic = results["hydraulic"]
    states = hydraulic.actuators
    pressures = states[:, :, 6:8]
    current = states[:, :, 5]
    rated = float(np.abs(current).max()) if current.size else 0.0
    row["hydraulic"].update(
        {
            "peak_pressure_bar": float(pressures.max()) / 1e5,
            "least_pressure_bar": float(pressures.min()) / 1e5,
            "peak_current_ma": rated,
            "peak_force_kn": {
                j: float(np.abs(states[:, i, 2]).max()) / 1e3 for i, j in enumerate(hydraulic.actuator_joints)
            },
        }
    )
    return row


def _figures(name, results, folder):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hydraulic = results["hydraulic"]
    t = hydraulic.t
    figure, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for i, joint in enumerate(hydraulic.actuator_joints):
        axes[0].plot(t, hydraulic.actuators[:, i, 6] / 1e5, label=f"{joint} p_A")
        axes[0].plot(t, hydraulic.actuators[:, i, 7] / 1e5, "--", label=f"{joint} p_B")
        axes[1].plot(t, hydraulic.actuators[:, i, 5], label=joint)
    axes[0].set_ylabel("chamber pressure [bar abs]")
    axes[0].legend(ncol=3, fontsize=8)
    axes[1].set_ylabel("valve current [mA]")
    axes[1].legend(fontsize=8)
    for actuation, result in results.items():
        horizontal, vertical = _tip_errors(result)
        axes[2].plot(result.t, vertical / INCH, label=f"vertical, {actuation}")
        axes[2].plot(result.t, horizontal / INCH, ":", label=f"horizontal, {actuation}")
    axes[2].set_ylabel("tip error in deck [in]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=8)
    figure.suptitle(f"{name}: hydraulic joints (pressures, currents) and the tip error beside ideal torque")
    figure.tight_layout()
    path = folder / f"{name}_hydraulic.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def report(rows, figures, duration):
    lines = [
        "# The paper's experiments with hydraulic joints",
        "",
        f"Each experiment run {duration:g} s twice on the same sea, every joint `ideal_torque` and every joint "
        "`hydraulic` (docs/hydraulics.md: 210 bar supply, 60 Hz valves, 10 Hz force loops; ship_ff with "
        "`actuator_lag` at the force loop's time constant). Tip error in the deck frame from the start point, "
        "inches (RMS / peak).",
        "",
        "| experiment | horizontal, ideal | horizontal, hydraulic | vertical, ideal | vertical, hydraulic | "
        "pressures [bar] | peak current [mA] |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        ideal, hydraulic = row["ideal_torque"], row["hydraulic"]

        def pair(side, key):
            return f"{side[key + '_rms_in']:.3f} / {side[key + '_peak_in']:.3f}"

        lines.append(
            f"| {row['experiment']} | {pair(ideal, 'horizontal')} | {pair(hydraulic, 'horizontal')} | "
            f"{pair(ideal, 'vertical')} | {pair(hydraulic, 'vertical')} | "
            f"{hydraulic['least_pressure_bar']:.0f}..{hydraulic['peak_pressure_bar']:.0f} | "
            f"{hydraulic['peak_current_ma']:.1f} |"
        )
    stopped = [
        f"{row['experiment']} ({side}): {row[side]['stopped']}"
        for row in rows
        for side in ACTUATIONS
        if row[side]["stopped"]
    ]
    if stopped:
        lines += ["", "Stopped early: " + "; ".join(stopped)]
    lines += [""] + [f"![{path.stem}](figures/{path.name})" for path in figures]
    return "\n".join(lines) + "\n"


def build_parser():
    parser = argparse.ArgumentParser(
        prog="hydraulic_comparison",
        description="Run the paper's experiments with ideal torques and with hydraulic joints, in process, and "
        "write a side-by-side report (tip errors, chamber pressures, valve currents).",
    )
    parser.add_argument(
        "-o", "--output", required=True, help="folder for report.md, metrics.json and figures/"
    )
    parser.add_argument(
        "--duration",
        type=positive_number("seconds"),
        default=120.0,
        help="sim seconds per run (default: 120, the paper's)",
    )
    parser.add_argument(
        "--experiments",
        nargs="+",
        default=list(COMPARED),
        metavar="NAME",
        help=f"default: {' '.join(COMPARED)}",
    )
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    known = {e.name: e for e in EXPERIMENTS}
    unknown = [name for name in args.experiments if name not in known]
    if unknown:
        print(
            f"hydraulic_comparison: unknown experiment {unknown[0]!r} (known: {', '.join(COMPARED)})",
            file=sys.stderr,
        )
        return 2
    output = Path(args.output)
    (output / "figures").mkdir(parents=True, exist_ok=True)
    rows, figures = [], []
    try:
        for k, name in enumerate(args.experiments):
            progress = Progress(k + 1, len(args.experiments), name)  # on a terminal only
            progress.show(0.0, args.duration)
            results = run_pair(known[name], args.duration)
            rows.append(metrics(name, results))
            figures.append(_figures(name, results, output / "figures"))
            progress.show(args.duration, args.duration)
    except ConfigurationError as error:
        print(f"hydraulic_comparison: {error}", file=sys.stderr)
        return 2
    (output / "metrics.json").write_text(json.dumps(rows, indent=2))
    (output / "report.md").write_text(report(rows, figures, args.duration))
    print(f"hydraulic_comparison: wrote {output / 'report.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

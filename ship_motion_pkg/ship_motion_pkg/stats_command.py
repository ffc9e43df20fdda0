"""Command `sea_stats`: generate a sea and ship-motion record, print its statistics
against the targets and the paper's Table 2 comparison, and draw the pictures."""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError

from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from ship_motion_pkg.record_statistics import PEAK_RESOLUTION
from ship_motion_pkg.sea_statistics import generate_record, sea_statistics
from ship_motion_pkg.ship_motion import ELEVATION
from ship_motion_pkg.response import DOF_NAMES
from ship_motion_pkg.table2_comparison import PRIMARY_RECIPE, comparison_markdown, table2_comparison
from ship_motion_pkg.waves.components import frequency_range

PARAMETER_NAMES = {spec.name for spec in SEA_STATE_PARAMETERS}


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        prog="sea_stats",
        description="Generate a wave and ship-motion record from sea_state parameters; print Hs (4 sqrt(m0) and "
        "from the record), Tp, Tz and the significant amplitude of each DOF against their targets, "
        "the paper's Table 2 comparison, and write PNGs of the spectrum, RAOs and motions.",
    )
    parser.add_argument(
        "--params-file",
        type=Path,
        help="ROS parameters YAML (scenario); keys of '/**' and 'sea_state' ros__parameters are used",
    )
    parser.add_argument(
        "--param",
        "-p",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a sea_state parameter, e.g. -p sea_state=6 -p wave_heading=1.57 (repeatable)",
    )
    parser.add_argument("--duration", type=float, default=3600.0, help="record length [s] (default 3600)")
    parser.add_argument(
        "--dt", type=float, default=None, help="sample interval [s] (default: mean period / 20)"
    )
    parser.add_argument(
        "--output", type=Path, default=None, help="directory for spectrum.png, raos.png, motion.png"
    )
    parser.add_argument("--no-table2", action="store_true", help="skip the Table 2 comparison of the presets")
    return parser.parse_args(argv)


def read_parameters(params_file, assignments):
    """Parameters from a ROS params YAML and NAME=VALUE assignments (these win)."""
    params = {}
    if params_file is not None:
        try:
            document = yaml.safe_load(params_file.read_text()) or {}
        except (OSError, yaml.YAMLError) as error:
            raise ConfigurationError(f"--params-file '{params_file}': {error}") from None
        shared = (document.get("/**") or {}).get("ros__parameters") or {}
        params.update({k: v for k, v in shared.items() if k in PARAMETER_NAMES})
        params.update((document.get("sea_state") or {}).get("ros__parameters") or {})
    for assignment in assignments:
        name, equals, text = assignment.partition("=")
        if not equals:
            raise ConfigurationError(f"--param '{assignment}': expected NAME=VALUE")
        params[name.strip()] = yaml.safe_load(text)
    return params


def statistics_table(rows):
    lines = ["| quantity | unit | target | record | record/target |", "|---|---|---|---|---|"]
    lines += [f"| {r.name} | {r.unit} | {r.target:.4g} | {r.record:.4g} | {r.ratio:.3f} |" for r in rows]
    return "\n".join(lines)


def draw_pictures(record, output):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot
    from scipy import signal

    output.mkdir(parents=True, exist_ok=True)
    spectrum, p = record.spectrum, record.params
    omega = np.linspace(0.01, 4.0 * spectrum.peak_frequency, 800)
    figure, axes = pyplot.subplots(figsize=(7, 4))
    axes.plot(omega, spectrum.density(omega), label="spectrum S(ω)")
    dt = record.t[1] - record.t[0]
    peak_hz = spectrum.peak_frequency / (2.0 * np.pi)
    f, s = signal.welch(
        record.fixed_point_elevation,
        fs=1.0 / dt,
        nperseg=min(len(record.t), int(1.0 / (PEAK_RESOLUTION * peak_hz * dt))),
    )
    axes.plot(2 * np.pi * f, s / (2 * np.pi), ".", markersize=3, label="record at a fixed point (Welch)")
    for edge in frequency_range(spectrum):
        axes.axvline(edge, color="grey", linestyle=":")
    axes.set(
        xlabel="ω [rad/s]",
        ylabel="S(ω) [m²·s/rad]",
        xlim=(0, omega[-1]),
        title=f"Wave spectrum: Hs = {spectrum.significant_height:.2f} m, Tp = {spectrum.peak_period:.2f} s",
    )
    axes.legend()
    figure.tight_layout()
    figure.savefig(output / "spectrum.png", dpi=120)
    pyplot.close(figure)

    figure, axes = pyplot.subplots(2, 1, figsize=(7, 6), sharex=True)
    transfer = np.asarray(record.response.transfer(omega, p["wave_heading"], p["ship_speed"]))
    for j in (0, 1, 2):
        axes[0].plot(omega, np.abs(transfer[:, j]), label=DOF_NAMES[j])
    for j in (3, 4, 5):
        axes[1].plot(omega, np.degrees(np.abs(transfer[:, j])), label=DOF_NAMES[j])
    axes[0].set(
        ylabel="|H| [m/m]",
        title=f"RAOs at heading {np.degrees(p['wave_heading']):.0f}°, speed {p['ship_speed']:g} m/s",
    )
    axes[1].set(ylabel="|H| [deg/m]", xlabel="wave frequency ω [rad/s]")
    for a in axes:
        a.legend()
    figure.tight_layout()
    figure.savefig(output / "raos.png", dpi=120)
    pyplot.close(figure)

    shown = record.t <= min(record.t[-1], 120.0)
    figure, axes = pyplot.subplots(3, 1, figsize=(8, 7), sharex=True)
    axes[0].plot(record.t[shown], record.motion[shown, ELEVATION], label="wave elevation at the ship")
    for j in (0, 1, 2):
        axes[1].plot(record.t[shown], record.motion[shown, j], label=DOF_NAMES[j])
    for j in (3, 4, 5):
        axes[2].plot(record.t[shown], np.degrees(record.motion[shown, j]), label=DOF_NAMES[j])
    axes[0].set(ylabel="[m]", title="Wave and ship motion at the reference point")
    axes[1].set(ylabel="[m]")
    axes[2].set(ylabel="[deg]", xlabel="t [s]")
    for a in axes:
        a.legend(loc="upper right")
    figure.tight_layout()
    figure.savefig(output / "motion.png", dpi=120)
    pyplot.close(figure)


class RecordProgress:
    """`sea_stats: record 40 % of 3600 s, ETA 12 s` on a terminal (stderr), rewritten in
    place at most every `period` s; nothing in a pipe or a file."""

    def __init__(self, duration, stream=None, period=0.5, clock=time.monotonic):
        self.duration, self.period, self.clock = duration, period, clock
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.started = clock()
        self.shown = -float("inf")

    def __call__(self, fraction):
        now = self.clock()
        if not self.enabled or (now - self.shown < self.period and fraction < 1.0):
            return
        self.shown = now
        elapsed = now - self.started
        eta = f", ETA {elapsed * (1.0 - fraction) / fraction:.0f} s" if 0.0 < fraction < 1.0 else ""
        text = f"sea_stats: record {100.0 * fraction:.0f} % of {self.duration:g} s{eta}"
        self.stream.write("\r" + text + "\033[K" + ("\n" if fraction >= 1.0 else ""))
        self.stream.flush()


def main(argv=None):
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    try:
        record = generate_record(
            read_parameters(args.params_file, args.param),
            args.duration,
            args.dt,
            progress=RecordProgress(args.duration),
        )
        rows = sea_statistics(record)
    except (ParameterError, ConfigurationError, ValueError) as error:
        print(f"sea_stats: {error}", file=sys.stderr)
        return 2
    p = record.params
    print(
        f"Record: {args.duration:g} s, sea_state {p['sea_state']}, {p['spectrum']}, {p['component_count']} "
        f"components x {p['direction_count']} directions, seed {p['seed']}, vessel {p['vessel']} "
        f"({p['rao_source']}), heading {p['wave_heading']:.3f} rad, speed {p['ship_speed']:g} m/s"
    )
    print(statistics_table(rows))
    if not args.no_table2:
        print(
            "\nThe paper's Table 2 against the vessel presets: computed / Table 2 (ratio), "
            f"* outside a factor of 2\nSea: {PRIMARY_RECIPE.title}"
        )
        print(comparison_markdown(table2_comparison()))
    if args.output is not None:
        draw_pictures(record, args.output)
        print(
            f"\nPictures: {args.output / 'spectrum.png'}, {args.output / 'raos.png'}, {args.output / 'motion.png'}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

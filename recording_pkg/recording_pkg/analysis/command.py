"""analyze: metrics.json, report.md and report.html with figures from one or more MCAP runs.

    analyze RUN.mcap [RUN2.mcap ...] -o OUTDIR [--labels A B ...] [--screenshot]

metrics.json is {"runs": [one entry per run, see metrics.run_metrics, plus "label"]};
the report (report.py) is the one `make demo` writes, for whatever runs are given.
--screenshot also writes report.png, the first screen of report.html in headless
Chromium (browser.py; a warning where none is installed).
A file that is not a run stops with one line naming it (status 2); a truncated file is
analysed up to its last complete chunk, with a one-line warning.
"""

import argparse
import os
import subprocess
import sys

from recording_pkg.analysis.metrics import missing_states_text, run_metrics
from recording_pkg.analysis import browser
from recording_pkg.analysis.report import write_report_files
from recording_pkg.run_file.reader import RunFileError
from recording_pkg.analysis.run_series import load_run_series


def command_line_parser():
    parser = argparse.ArgumentParser(
        prog="analyze",
        description="Tip error (deck and world, metres and inches) against the paper's findings, torques and "
        "effort, ship motion in m and deg, deck accelerations, controller switches and watchdog events "
        "of MCAP runs, as metrics.json, report.md and a self-contained report.html with figures like "
        "the paper's Fig. 1 and Figs. 6-9 (the runs of one sea overlaid).",
    )
    parser.add_argument("runs", nargs="+", metavar="RUN.mcap", help="MCAP files recorded from the simulator")
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUTDIR",
        help="folder for metrics.json, report.md and figures/ (created if missing)",
    )
    parser.add_argument(
        "--labels",
        nargs="+",
        metavar="LABEL",
        help="one name per run for tables and figures (default: file names)",
    )
    parser.add_argument(
        "--screenshot",
        action="store_true",
        help="also write report.png, the first screen of report.html in headless Chromium",
    )
    return parser


def analyze(paths, output, labels=None, screenshot=False):
    """Analyse `paths` into `output`; returns the report path. RunFileError/ValueError on bad
    input. `screenshot`: also report.png (a one-line warning when no browser can write it)."""
    if labels is not None and len(labels) != len(paths):
        raise ValueError(f"--labels: {len(labels)} labels for {len(paths)} runs")
    labels = labels or [os.path.splitext(os.path.basename(p))[0] for p in paths]
    runs = []
    # Progress on a terminal only, rewritten in place: a pipe or a log gets the warnings
    # and nothing else.
    terminal = sys.stderr.isatty()
    for k, path in enumerate(paths, 1):
        if terminal:
            print(
                f"\ranalyze: reading run {k}/{len(paths)}: {os.path.basename(path)}\033[K",
                end="",
                file=sys.stderr,
                flush=True,
            )
        series = load_run_series(path)
        if series.truncated:
            print(("\n" if terminal else "") + f"analyze: warning: {series.truncated}", file=sys.stderr)
        runs.append(series)
    if terminal and paths:
        print(f"\ranalyze: read {len(paths)} run(s)\033[K", file=sys.stderr, flush=True)
    metrics = []
    for run in runs:
        try:
            metrics.append(run_metrics(run))
        except ValueError as error:
            raise ValueError(f"{run.path}: {error}") from None
        if metrics[-1]["missing_states"]["count"]:
            print(
                f"analyze: warning: {run.path}: {missing_states_text(metrics[-1]['missing_states'])}",
                file=sys.stderr,
            )
    written = write_report_files(runs, metrics, labels, output)
    if screenshot:
        try:
            browser.screenshot(written.html)
        except (RuntimeError, OSError, subprocess.SubprocessError) as error:
            print(f"analyze: warning: no report.png: {error}", file=sys.stderr)
    return written.report


def main(args=None):
    options = command_line_parser().parse_args(sys.argv[1:] if args is None else args)
    try:
        report = analyze(options.runs, options.output, options.labels, options.screenshot)
    except (RunFileError, ValueError) as error:
        print(f"analyze: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"analyze: cannot write {options.output}: {error.strerror}", file=sys.stderr)
        return 2
    print(f"analyze: wrote {report}, report.html and {os.path.join(options.output, 'metrics.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

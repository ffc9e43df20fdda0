"""`campaign CAMPAIGN.yaml -o DIR`: a sweep of the in-process runner, locally or on Ray."""

import argparse
import sys

from shipsim_common.argument_types import positive_count, positive_number
from shipsim_common.errors import ConfigurationError

from bringup_scripts.campaign.campaign_file import load_campaign
from bringup_scripts.campaign.cases import campaign_cases
from bringup_scripts.campaign.engines import WorkerDied, every_core, make_engine
from bringup_scripts.campaign.operability import DEFAULT_METRIC, TIP_METRICS
from bringup_scripts.campaign.results import CSV, PARQUET
from bringup_scripts.campaign.sweep import run_campaign


def parser():
    result = argparse.ArgumentParser(
        prog="campaign",
        description="Run a campaign: every case of a sweep (sea state, heading, speed, vessel, controller, "
        "seed, any node parameter) through the in-process runner, on every core or a Ray cluster. Writes "
        f"DIR/{PARQUET}, DIR/{CSV}, DIR/report.md with polar operability diagrams; a rerun skips the "
        "cases whose results exist. The file format: docs/campaigns.md.",
        epilog="Examples: campaign paper_controllers -o runs/paper; campaign my_sweep.yaml -o runs/sweep "
        "--engine ray --address 10.0.0.5:6379",
    )
    result.add_argument("campaign", help="campaign YAML file, or a packaged one (paper_controllers, vessels)")
    result.add_argument(
        "-o", "--output", required=True, metavar="DIR", help="results folder (made if missing)"
    )
    result.add_argument(
        "--engine", choices=("local", "ray"), default="local", help="where cases run (default: local)"
    )
    result.add_argument(
        "--workers",
        type=positive_count,
        default=None,
        metavar="N",
        help=f"worker processes, or the CPUs of a local Ray cluster (default: every core, {every_core()} here; "
        "not with --address: a joined cluster uses all its CPUs)",
    )
    result.add_argument(
        "--address",
        default=None,
        metavar="HOST:PORT",
        help="join the Ray cluster there (default: a local one starts and stops with the command)",
    )
    result.add_argument("--record", action="store_true", help="write each case's MCAP to DIR/runs/")
    result.add_argument(
        "--tolerance",
        type=positive_number("inches"),
        default=1.0,
        metavar="INCHES",
        help="tip-error tolerance of the operability report (default: 1 inch)",
    )
    result.add_argument(
        "--metric",
        choices=TIP_METRICS,
        default=DEFAULT_METRIC,
        metavar="COLUMN",
        help=f"the tip error held against the tolerance: {', '.join(TIP_METRICS)} (default: {DEFAULT_METRIC}, "
        "the 3-D RMS relative to the deck)",
    )
    result.add_argument("--dry-run", action="store_true", help="list the cases and their keys, run nothing")
    return result


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        campaign = load_campaign(args.campaign)
        if args.dry_run:
            cases = campaign_cases(campaign)
            for case in cases:
                print(f"{case.index}\t{case.key}\t{case.controller}\t{case.duration:g} s\t{case.values}")
            print(
                f"campaign {campaign.name}: {len(cases)} cases, swept: {', '.join(campaign.swept) or 'nothing'}"
            )
            return 0
        engine = make_engine(args.engine, args.workers, args.address)
        run = run_campaign(
            campaign, args.output, engine, args.record, args.metric, args.tolerance, stream=sys.stderr
        )
    except ConfigurationError as error:
        print(f"campaign: {error}", file=sys.stderr)
        return 2
    except WorkerDied as error:
        print(f"campaign: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            "campaign: interrupted; the finished cases are kept, a rerun goes on from there", file=sys.stderr
        )
        return 130
    ran = (
        "nothing to run"
        if not run.ran
        else (
            f"{run.ran} run ({run.failed} failed{f', {run.retried} retried' if run.retried else ''}) on "
            f"{engine.name} ({engine.workers} workers) in {run.wall_s:.1f} s "
            f"({run.ran / max(run.wall_s, 1e-9) * 60.0:.1f} cases/min; start-up {run.startup_s:.1f} s)"
        )
    )
    print(
        f"campaign {campaign.name}: {run.total} cases, {run.skipped} skipped (results kept), {ran}; "
        f"wrote {args.output}/{PARQUET}, {CSV}" + (f", {run.report.name}" if run.report else "")
    )
    return 1 if run.failed else 0


if __name__ == "__main__":
    raise SystemExit(main())

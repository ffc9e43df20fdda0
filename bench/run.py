"""`make bench`: run every benchmark module in bench/, print one table, write results.json.

A module contributes `run() -> list[dict]` with rows {name, value, unit, target, note};
`target` is a short text such as '>= 200 x' or '<= 20 us'. Figures measured in one run
on a shared machine are noisy: compare ratios within the run, not across runs.
"""

import argparse
import importlib
import json
import pkgutil
import platform
import sys
import time
from pathlib import Path

import bench


NOT_BENCHMARKS = ("run", "soak")  # this table's command and `make soak` (half an hour)


def benchmark_modules(only=None):
    names = sorted(
        m.name
        for m in pkgutil.iter_modules(bench.__path__)
        if m.name not in NOT_BENCHMARKS and not m.name.startswith("_")
    )
    return [n for n in names if only is None or n in only]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="bench", description="Run the benchmarks and write a JSON table.")
    parser.add_argument("--output", default="bench/results.json")
    parser.add_argument("--only", nargs="*", help="benchmark modules to run (default: all)")
    args = parser.parse_args(argv)
    rows, failures = [], []
    for name in benchmark_modules(args.only):
        started = time.monotonic()
        try:
            module_rows = importlib.import_module(f"bench.{name}").run()
        except Exception as error:  # a broken benchmark is reported, the others still run
            failures.append(f"{name}: {type(error).__name__}: {error}")
            continue
        for row in module_rows:
            rows.append({"module": name, **row})
        print(f"bench: {name} done in {time.monotonic() - started:.1f} s", file=sys.stderr)
    width = max([len(r["name"]) for r in rows] + [10])
    print(f"{'benchmark':{width}}  {'value':>12} {'unit':10} {'target':14} note")
    for r in rows:
        print(
            f"{r['name']:{width}}  {r['value']:12.4g} {r['unit']:10} {r.get('target', ''):14} {r.get('note', '')}"
        )
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(
        json.dumps(
            {
                "machine": {"python": platform.python_version(), "platform": platform.platform()},
                "command": "make bench",
                "rows": rows,
                "failures": failures,
            },
            indent=2,
        )
    )
    for failure in failures:
        print(f"bench: FAILED {failure}", file=sys.stderr)
    print(f"bench: wrote {args.output}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

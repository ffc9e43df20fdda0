"""The simulator's real-time mode through the graph: step jitter, missed deadlines, answers.

The bringup's graph (sea_state, the simulator in real_time mode, pd and ship_ff, the
recorder) on the calm scenario at 100 Hz and at 1 kHz (dt = 1/rate, sea_state at
2/dt), each for WINDOW wall seconds after a warm-up; figures from bench/_graph_timing
(the lateness of each step against the wall clock, the simulator's missed deadlines,
skipped periods and catch-up steps, the steps owed at the end, the active controller's
answer latency), as a subscriber in this process sees them. The machine's
other load counts in: compare the two rates within one run.
"""

import os
import sys
import tempfile
import time
from pathlib import Path

from bench._graph_timing import TimingProbe, bringup_argv, start_bringup, stop_bringup, wait_running

RATES = (100, 1000)
WARM_UP = 3.0  # [s] wall after the first /clock before measuring
WINDOW = float(os.environ.get("REALTIME_BENCH_SECONDS", "20"))  # [s] wall measured per rate
CONTROLLERS = ("pd", "ship_ff")


def measure(rate, folder, window=WINDOW, controllers=CONTROLLERS):
    """The _graph_timing figures of one run at `rate`, and the bringup's exit status."""
    probe = TimingProbe(controllers)
    argv = bringup_argv(rate, controllers, folder / f"run-{rate}.mcap", folder / f"logs-{rate}")
    bringup = start_bringup(argv, folder / f"bringup-{rate}.log")
    try:
        if not wait_running(probe, bringup):
            raise RuntimeError(f"the graph did not run at {rate} Hz: see {folder / f'bringup-{rate}.log'}")
        time.sleep(WARM_UP)
        since = probe.mark()
        time.sleep(window)
        figures = probe.stats(1.0 / rate, since, active=probe.active or controllers[0])
    finally:
        status = stop_bringup(bringup)
        probe.close()
    figures["bringup_status"] = status
    return figures


def _count(value):
    """A simulator counter for the table: NaN when its /diagnostics did not carry it."""
    return float("nan") if value is None else value


def run():
    rows = []
    with tempfile.TemporaryDirectory(prefix="shipsim-realtime-") as scratch:
        for rate in RATES:
            f = measure(rate, Path(scratch))
            note = f"{f['steps']} steps in {f['wall_s']:.1f} s wall, recorder on, 2 controllers"
            rows += [
                {
                    "name": f"realtime {rate} Hz: step lateness p50",
                    "value": f["lateness_ms_p50"],
                    "unit": "ms",
                    "note": note,
                },
                {
                    "name": f"realtime {rate} Hz: step lateness p99",
                    "value": f["lateness_ms_p99"],
                    "unit": "ms",
                    "target": f"<= {1000 / rate:g} ms",
                },
                {
                    "name": f"realtime {rate} Hz: step lateness max",
                    "value": f["lateness_ms_max"],
                    "unit": "ms",
                },
                {
                    "name": f"realtime {rate} Hz: missed deadlines",
                    "value": _count(f["missed_deadlines"]),
                    "unit": "steps",
                    "target": "0",
                    "note": "steps that ended after their period (the simulator's count)",
                },
                {
                    "name": f"realtime {rate} Hz: skipped periods",
                    "value": _count(f["skipped_periods"]),
                    "unit": "steps",
                    "target": "0",
                    "note": "periods given up beyond the catch-up",
                },
                {
                    "name": f"realtime {rate} Hz: catch-up steps",
                    "value": _count(f["catch_up_steps"]),
                    "unit": "steps",
                    "note": "steps a late wake-up took after its first",
                },
                {
                    "name": f"realtime {rate} Hz: owed at the end",
                    "value": f["owed_steps"],
                    "unit": "steps",
                    "target": "0",
                    "note": "the wall clock's periods less the steps taken, as the probe sees it",
                },
                {
                    "name": f"realtime {rate} Hz: real-time factor",
                    "value": f["real_time_factor"],
                    "unit": "x",
                    "target": "1",
                },
                {
                    "name": f"realtime {rate} Hz: answer latency p50",
                    "value": f["answer_latency_ms_p50"],
                    "unit": "ms",
                },
                {
                    "name": f"realtime {rate} Hz: answer latency p99",
                    "value": f["answer_latency_ms_p99"],
                    "unit": "ms",
                    "target": f"<= {1000 / rate:g} ms",
                },
            ]
    return rows


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:45} {row['value']:10.4g} {row['unit']}", file=sys.stdout)

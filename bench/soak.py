"""`make soak`: the real-time graph for half an hour, watched for leaks, misses and drops.

The bringup's graph (sea_state, the simulator in real_time mode, pd and ship_ff swapped
every SWAP_PERIOD s, the recorder) on the calm scenario at SOAK_RATE steps per second
for SOAK_MINUTES; every SAMPLE_PERIOD s the resident memory of each node's process. At
the end: the timing figures of bench/_graph_timing over the run, each node's memory
growth (the last sample less the one after the warm-up), the watchdog events, and the
recording checked (finalised, every state from the first to the last, none missing).
Writes <output>/summary.json and <output>/memory.png; exit status 1 when a check fails
(memory growth at or over 50 MB, a watchdog event, a dropped state, a missed deadline,
an incomplete recording), 2 for bad options.
"""

import argparse
import json
import sys
import time
from pathlib import Path

from shipsim_common.argument_types import positive_number

from bench._graph_timing import (
    TimingProbe,
    bringup_argv,
    node_processes,
    resident_mb,
    start_bringup,
    stop_bringup,
    wait_running,
)

SWAP_PERIOD = 60.0  # [s] wall between controller swaps
SAMPLE_PERIOD = 10.0  # [s] wall between memory samples
WARM_UP = 20.0  # [s] wall before the memory baseline (imports, first allocations)
MEMORY_GROWTH_LIMIT = 50.0  # [MB] per process over the run
START_SETTLE = 3.0  # [s] wall after the first /clock before the run is measured
CONTROLLERS = ("pd", "ship_ff")


def recording_check(path):
    """{'finalised', 'states', 'missing_states', 'first_s', 'last_s'} of the recording."""
    from mcap.reader import make_reader

    with open(path, "rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        finalised = summary is not None and summary.statistics is not None
        stamps = sorted({m.publish_time for _, _, m in reader.iter_messages(topics=["/joint_states"])})
    if len(stamps) < 3:
        return {"finalised": finalised, "states": len(stamps), "missing_states": None}
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    dt = sorted(steps)[len(steps) // 2]
    missing = sum(round(s / dt) - 1 for s in steps if s > 1.5 * dt)
    return {
        "finalised": finalised,
        "states": len(stamps),
        "missing_states": int(missing),
        "first_s": stamps[0] * 1e-9,
        "last_s": stamps[-1] * 1e-9,
    }


def plot_memory(samples, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(8, 4))
    for name in sorted({n for _, values in samples for n in values}):
        points = [(t, values[name]) for t, values in samples if values.get(name) is not None]
        axes.plot([p[0] / 60 for p in points], [p[1] for p in points], label=name)
    axes.set_xlabel("wall time [min]")
    axes.set_ylabel("resident memory [MB]")
    axes.set_title("soak: resident memory of each node")
    axes.grid(True, alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def soak(minutes, rate, output, progress=print):
    output.mkdir(parents=True, exist_ok=True)
    recording = output / "run.mcap"
    if recording.exists():
        recording.unlink()
    probe = TimingProbe(CONTROLLERS)
    bringup = start_bringup(
        bringup_argv(rate, CONTROLLERS, recording, output / "logs"), output / "bringup.log"
    )
    samples, swaps = [], []
    try:
        if not wait_running(probe, bringup):
            raise RuntimeError(f"the graph did not start: see {output / 'bringup.log'}")
        # The first steps may come before the first answer (a watchdog event at t = 0), and
        # /diagnostics comes once a second: what happened by then is the start's.
        time.sleep(START_SETTLE)
        started = time.monotonic()
        since = probe.mark()
        watchdogs_at_start = probe.watchdog_events
        pids = node_processes(bringup.pid)
        next_sample = next_swap = started
        active = 0
        while time.monotonic() - started < minutes * 60 and bringup.poll() is None:
            now = time.monotonic()
            if now >= next_sample:
                samples.append((now - started, {name: resident_mb(pid) for name, pid in pids.items()}))
                next_sample += SAMPLE_PERIOD
            if now >= next_swap + SWAP_PERIOD:
                active = 1 - active
                probe.select(CONTROLLERS[active])
                swaps.append({"wall_s": now - started, "sim_s": probe.sim_time(), "to": CONTROLLERS[active]})
                next_swap = now
                progress(
                    f"soak: {(now - started) / 60:.1f} of {minutes:g} min, sim t = {probe.sim_time():.1f} s, "
                    f"swapped to {CONTROLLERS[active]}"
                )
            time.sleep(0.2)
        alive = bringup.poll() is None
        figures = probe.stats(1.0 / rate, since)
        figures["watchdog_events"] = probe.watchdog_events - watchdogs_at_start
        figures["watchdog_events_at_start"] = watchdogs_at_start
    finally:
        status = stop_bringup(bringup)
        probe.close()
    baseline = next((values for t, values in samples if t >= WARM_UP), samples[0][1] if samples else {})
    last = samples[-1][1] if samples else {}
    growth = {
        name: (last[name] - baseline[name]) if last.get(name) is not None and baseline.get(name) else None
        for name in baseline
    }
    record = recording_check(recording) if recording.exists() else {"finalised": False}
    summary = {
        "command": f"make soak SOAK_MINUTES={minutes:g} SOAK_RATE={rate:g}",
        "minutes": minutes,
        "rate_hz": rate,
        "controllers": list(CONTROLLERS),
        "swaps": len(swaps),
        "timing": figures,
        "memory_mb": {
            "baseline_after_s": WARM_UP,
            "first": samples[0][1] if samples else {},
            "last": last,
            "growth": growth,
            "limit": MEMORY_GROWTH_LIMIT,
        },
        "recording": record,
        "graph_ran_to_the_end": alive,
        "bringup_status": status,
    }
    checks = {
        "memory growth under 50 MB": all(g is not None and g < MEMORY_GROWTH_LIMIT for g in growth.values()),
        "no watchdog events": figures.get("watchdog_events", 1) == 0,
        "no missed deadlines": figures.get("missed_deadlines") == 0 and figures.get("skipped_periods") == 0,
        "no dropped states": record.get("missing_states") == 0,
        "recording finalised": bool(record.get("finalised")),
        "graph ran to the end, stopped with 0": alive and status == 0,
    }
    summary["checks"] = checks
    summary["passed"] = all(checks.values())
    (output / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    plot_memory(samples, output / "memory.png")
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="soak",
        description="Run the graph in real time (sea_state, simulator, pd and ship_ff swapped every minute, "
        "recorder) and check memory growth, missed deadlines, watchdog events and the recording.",
        epilog="make soak SOAK_MINUTES=30 SOAK_RATE=1000 runs this; writes OUTPUT/summary.json and memory.png.",
    )
    parser.add_argument(
        "--minutes", type=positive_number(), default=30.0, help="wall minutes to run (default 30)"
    )
    parser.add_argument(
        "--rate", type=positive_number(), default=1000.0, help="steps per second, 1/dt (default 1000)"
    )
    parser.add_argument("--output", default="runs/soak", help="folder for summary.json, memory.png, logs")
    args = parser.parse_args(argv)
    quiet = not sys.stdout.isatty()
    summary = soak(args.minutes, args.rate, Path(args.output), progress=(lambda _: None) if quiet else print)
    t = summary["timing"]
    print(
        f"soak: {summary['minutes']:g} min at {summary['rate_hz']:g} Hz: real-time factor "
        f"{t.get('real_time_factor', float('nan')):.3f}, missed deadlines {t.get('missed_deadlines')}, "
        f"skipped periods {t.get('skipped_periods')}, catch-up steps {t.get('catch_up_steps')}, "
        f"lateness p99 {t.get('lateness_ms_p99', float('nan')):.1f} ms, watchdog events {t.get('watchdog_events')}, "
        f"missing states {summary['recording'].get('missing_states')}, memory growth (MB) "
        + ", ".join(
            f"{n} {g:.1f}" for n, g in sorted(summary["memory_mb"]["growth"].items()) if g is not None
        )
    )
    for check, ok in summary["checks"].items():
        print(f"soak: {'ok  ' if ok else 'FAIL'} {check}")
    print(f"soak: wrote {Path(args.output) / 'summary.json'} and memory.png")
    return 0 if summary["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())

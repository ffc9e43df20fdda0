"""Campaign throughput: cases per minute of the packaged `paper_controllers` cases (120 s
of sim each, dt 10 ms, the in-process runner plus the row's metrics) on the local engine
with 1 and with 2 workers and on a local Ray cluster of 2, each without its start-up
(workers up, modules imported), which is reported beside it; and the whole
`paper_controllers` campaign (52 cases) on the local engine with every core, start-up,
tables and report included, with the workers' CPU time per case and the machine's load
average beside it (on a machine shared with other work the wall time says little alone).
Every measurement writes to a new folder, so nothing is skipped.
"""

import dataclasses
import os
import resource
import tempfile
import time
from pathlib import Path

from bringup_scripts.campaign import LocalEngine, RayEngine, load_campaign, run_campaign
from bringup_scripts.campaign.engines import every_core

SAMPLE = slice(0, 52, 7)  # 8 of the 52 cases, every controller among them


def _rate(campaign, engine, folder):
    """(cases per minute without the start-up, start-up s)."""
    startup = engine.start()
    try:
        run = run_campaign(campaign, folder, engine, report=False)
    finally:
        engine.stop()
    return run.ran / run.wall_s * 60.0, startup


def run():
    paper = load_campaign("paper_controllers")
    sample = dataclasses.replace(paper, points=paper.points[SAMPLE])
    count = len(sample.points)
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        one, one_up = _rate(sample, LocalEngine(1), scratch / "local1")
        two, two_up = _rate(sample, LocalEngine(2), scratch / "local2")
        ray, ray_up = _rate(sample, RayEngine(2), scratch / "ray2")
        load_before = os.getloadavg()[0]
        cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
        started = time.perf_counter()
        whole = run_campaign(paper, scratch / "paper", LocalEngine())  # its workers end with it
        wall = time.perf_counter() - started
        cpu = (resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - cpu_before) / whole.total
        load_after = os.getloadavg()[0]
    per_case = wall * every_core() / whole.total
    return [
        {
            "name": "campaign local, 1 worker",
            "value": one,
            "unit": "cases/min",
            "target": "",
            "note": f"{count} paper_controllers cases of 120 s; start-up {one_up:.1f} s not counted",
        },
        {
            "name": "campaign local, 2 workers",
            "value": two,
            "unit": "cases/min",
            "target": "",
            "note": f"same cases; start-up {two_up:.1f} s not counted",
        },
        {
            "name": "campaign local, 2 workers / 1 worker",
            "value": two / one,
            "unit": "ratio",
            "target": ">= 1.7",
            "note": "on the 2-core machine",
        },
        {
            "name": "campaign Ray, 2 workers",
            "value": ray,
            "unit": "cases/min",
            "target": "",
            "note": f"local cluster of 2 CPUs; its start-up {ray_up:.1f} s not counted",
        },
        {
            "name": "campaign Ray / local, 2 workers",
            "value": ray / two,
            "unit": "ratio",
            "target": ">= 0.75",
            "note": "within 25 % of the local engine",
        },
        {
            "name": "campaign paper_controllers, local",
            "value": wall,
            "unit": "s",
            "target": "<= 120 s",
            "note": f"{whole.total} cases of 120 s on {every_core()} workers, start-up ({whole.startup_s:.1f} s), "
            f"tables and report included; {per_case:.2f} s per case per core of wall time, {cpu:.2f} s of "
            f"worker CPU per case; load average {load_before:.1f} before, {load_after:.1f} after",
        },
    ]


if __name__ == "__main__":
    for row in run():
        print(row)

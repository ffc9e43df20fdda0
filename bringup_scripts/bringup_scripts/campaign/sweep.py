"""A campaign from its file to its results folder: the cases not yet done run on the
engine, each row is journalled as it comes, then the tables and the report are written."""

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from bringup_scripts.campaign.campaign_file import load_campaign
from bringup_scripts.campaign.cases import FAILED, campaign_cases
from bringup_scripts.campaign.operability import DEFAULT_METRIC, write_report
from bringup_scripts.campaign.results import ResultStore
from bringup_scripts.progress import CaseProgress


@dataclass
class CampaignRun:
    """What a campaign run did: cases in all, skipped (results kept), run, failed among
    them, the engine's start-up and the run's wall time [s], the table and the report."""

    total: int
    skipped: int
    ran: int
    failed: int
    startup_s: float
    wall_s: float
    table: object = None
    report: Path | None = None
    retried: int = 0
    rows: list = field(default_factory=list)


def run_campaign(
    campaign,
    folder,
    engine,
    record=False,
    metric=DEFAULT_METRIC,
    tolerance_in=1.0,
    stream=None,
    report=True,
) -> CampaignRun:
    """Run `campaign` (a Campaign, or a file or packaged name) into `folder` on `engine`
    (engines.LocalEngine or RayEngine, started and stopped here unless already started).
    ConfigurationError, before anything runs, for bad input."""
    campaign = load_campaign(campaign) if not hasattr(campaign, "points") else campaign
    folder = Path(folder)
    cases = campaign_cases(campaign, folder / "runs" if record else None)
    store = ResultStore(folder)
    unique = {}
    for case in cases:  # a case repeated in the campaign runs once
        unique.setdefault(case.key, case)
    todo = [
        c
        for c in unique.values()
        if not (store.finished(c.key) and (c.record is None or Path(c.record).exists()))
    ]
    retried = sum(1 for c in todo if c.key in store.done and store.done[c.key]["status"] == FAILED)
    skipped = len(unique) - len(todo)
    note = f"{skipped} skipped: results kept" if skipped else ""
    startup, failed, ran, wall = 0.0, 0, 0, 0.0
    if todo:
        own = not engine.running  # started here, stopped here
        if own:
            try:
                startup = engine.start()
            except BaseException:
                engine.stop()  # a cluster started before a refusal
                raise
        if record:
            (folder / "runs").mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        # Cases per minute from here: the start-up is not the cases' rate.
        progress = CaseProgress(
            len(unique), note, stream=stream if stream is not None else sys.stdout, skipped=skipped
        )
        try:
            progress.show(skipped)
            for row in engine.run(todo):
                store.add(row)
                ran += 1
                failed += row["status"] == FAILED
                progress.show(skipped + ran)
            wall = time.perf_counter() - started  # the last case's end, not the workers'
        finally:
            if own:
                engine.stop()
    table = store.write_tables(cases)
    rows = table.to_pylist()
    path = (
        write_report(folder, rows, campaign.name, campaign.swept, metric, tolerance_in)
        if report and rows
        else None
    )
    return CampaignRun(len(cases), skipped, ran, failed, startup, wall, table, path, retried, rows)

"""Campaigns: the file's axes and refusals, the same rows bit for bit on the local engine
(1 and 2 workers) and on a local Ray cluster of 2, resume after a kill, a failing case
recorded while the rest complete, the report's polar data against the table."""

import io
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from recording_pkg.analysis.metrics import run_metrics, ship_motion_metrics
from recording_pkg.analysis.run_series import Series, load_run_series

from bringup_scripts.campaign import (
    LocalEngine,
    RayEngine,
    campaign_cases,
    load_campaign,
    polar_grid,
    read_rows,
    run_campaign,
)
from bringup_scripts.campaign.command import main
from bringup_scripts.campaign.operability import METRES_PER_INCH, limiting_table, polar_figure
from bringup_scripts.campaign.results import JOURNAL
from bringup_scripts.progress import CaseProgress
from shipsim_common.errors import ConfigurationError

pytestmark = pytest.mark.slow

FOUR_CASES = {
    "name": "four",
    "scenario": "sea_state_5_irregular",
    "duration": 3.0,
    "grid": {"controller": ["pd", "ship_ff"], "wave_heading": {"values": [90, 180], "unit": "deg"}},
}


def write_campaign(folder, document, name="campaign.yaml"):
    path = folder / name
    path.write_text(yaml.safe_dump(document))
    return path


def row_texts(rows):
    """Each row as exact text (floats by repr, NaN included), for comparing bit for bit."""
    return [json.dumps(row, sort_keys=True) for row in rows]


@pytest.fixture(scope="module", autouse=True)
def no_resource_tracker_left():
    """The local engine's `spawn` start method starts multiprocessing's resource tracker,
    which lives as long as this process: stopped after the module, so the session's check
    for processes left behind finds none of ours."""
    yield
    from multiprocessing import resource_tracker

    resource_tracker._resource_tracker._stop()


@pytest.fixture(scope="module")
def ray_engine():
    engine = RayEngine(workers=2)
    engine.start()
    yield engine
    engine.stop()


# --- the file -----------------------------------------------------------------------------


def test_a_grid_expands_in_file_order_with_degrees_in_rad(tmp_path):
    campaign = load_campaign("paper_controllers")
    assert len(campaign.points) == 52 and campaign.swept == ["controller", "wave_heading"]
    headings = [p["wave_heading"] for p in campaign.points[:13]]
    assert headings == [k * 15 * math.pi / 180 for k in range(13)] and headings[-1] == pytest.approx(math.pi)
    assert [p["controller"] for p in campaign.points[::13]] == ["pd", "rlc", "adaptive_rlc", "ship_ff"]
    vessels = load_campaign("vessels")
    assert len(vessels.points) == 30 and {p["sea_state"] for p in vessels.points} == {4, 5, 6}
    # An explicit list crossed with a grid, and a controller's own parameter by its section.
    path = write_campaign(
        tmp_path,
        {
            "scenario": "sea_state_5_irregular",
            "duration": 2,
            "cases": [{"seed": 3}, {"seed": 4, "pd.crossover_frequency": 12}],
            "grid": {"ship_speed": {"from": 0, "to": 5, "step": 2.5}},
        },
    )
    crossed = load_campaign(path)
    assert [(p["seed"], p["ship_speed"]) for p in crossed.points] == [
        (3, 0),
        (3, 2.5),
        (3, 5),
        (4, 0),
        (4, 2.5),
        (4, 5),
    ]
    cases = campaign_cases(crossed)
    assert cases[3].parameters["pd"]["crossover_frequency"] == 12.0
    assert cases[0].parameters["pd"]["crossover_frequency"] == 10.0
    assert len({c.key for c in cases}) == 6  # every resolved case its own key


@pytest.mark.parametrize(
    "grid, says",
    [
        ({"wave_headin": [0.0]}, "axis 'wave_headin': unknown"),
        ({"wave_heading": [0.0, 7.0]}, "axis 'wave_heading': parameter 'wave_heading': 7.0 outside"),
        ({"ship_speed": []}, "axis 'ship_speed': no values"),
        ({"seed": {"from": 5, "to": 1}}, "axis 'seed': no values"),
        (
            {"phase_margin": [60.0]},
            "axis 'phase_margin': a controller parameter; name the controller's section",
        ),
        ({"controller": ["pd", "lqr"]}, "axis 'controller': 'lqr' is not one of"),
        ({"vessel": ["tugboat"]}, "axis 'vessel': parameter 'vessel': 'tugboat' is not"),
    ],
)
def test_bad_input_is_one_line_naming_it_and_nothing_runs(tmp_path, capsys, grid, says):
    path = write_campaign(tmp_path, {"scenario": "sea_state_5_irregular", "duration": 2, "grid": grid})
    out = tmp_path / "out"
    assert main([str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err
    assert not out.exists()


def test_an_axis_without_effect_and_an_unanswered_ray_address_are_refused(tmp_path, capsys):
    path = write_campaign(
        tmp_path,
        {
            "scenario": "sea_state_5_irregular",
            "duration": 2,
            "grid": {"sea_state": [4], "wave_period": [5.0, 7.0]},
        },
    )
    assert main([str(path), "-o", str(tmp_path / "a")]) == 2
    assert "axis 'wave_period' has no effect while sea_state is 4" in capsys.readouterr().err
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    good = write_campaign(tmp_path, FOUR_CASES, "four.yaml")
    out = tmp_path / "b"
    assert main([str(good), "-o", str(out), "--engine", "ray", "--address", f"127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert f"--address 127.0.0.1:{port}: no Ray cluster answers there" in err and err.count("\n") == 1, err
    assert not out.exists()
    workers = ["--engine", "ray", "--address", f"127.0.0.1:{port}", "--workers", "2"]
    assert main([str(good), "-o", str(out), *workers]) == 2
    err = capsys.readouterr().err
    assert "--workers: the Ray cluster at 127.0.0.1" in err and err.count("\n") == 1, err


def test_the_installed_command_finds_the_packaged_campaigns():
    venv = Path(sys.prefix)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the installed packages only
    listed = subprocess.run(
        [str(venv / "bin" / "shipsim-campaign"), "paper_controllers", "-o", "unused", "--dry-run"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert listed.returncode == 0, listed.stderr[-2000:]
    assert "campaign paper_controllers: 52 cases, swept: controller, wave_heading" in listed.stdout
    assert (venv / "share" / "bringup_scripts" / "campaigns" / "vessels.yaml").is_file()


def test_the_progress_line_counts_cases_on_a_terminal_and_is_quiet_in_a_pipe():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    now = [0.0]
    screen, pipe = Terminal(), io.StringIO()
    for stream in (screen, pipe):
        now[0] = 0.0
        progress = CaseProgress(10, "2 skipped: results kept", stream=stream, clock=lambda: now[0], skipped=2)
        now[0] = 30.0
        progress.show(5)  # 3 cases ran in 30 s (2 were kept): 6 cases/min, 5 left: 50 s
    assert "[5/10] cases (2 skipped: results kept), 6.0 cases/min, ETA 50 s" in screen.getvalue()
    assert pipe.getvalue() == ""


# --- running ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def four_local(tmp_path_factory):
    """The four-case campaign run by the command on 2 local workers: (campaign file, folder)."""
    folder = tmp_path_factory.mktemp("four")
    path = write_campaign(folder, FOUR_CASES)
    assert main([str(path), "-o", str(folder / "local2"), "--workers", "2"]) == 0
    return path, folder


def test_the_same_campaign_gives_the_same_rows_on_every_engine_and_worker_count(four_local, ray_engine):
    path, folder = four_local
    local2 = read_rows(folder / "local2")
    assert [r["status"] for r in local2] == ["ok"] * 4
    assert all(0 < r["tip_deck_rms_m"] < 0.5 and r["ship_roll_std"] > 0 for r in local2)
    run_campaign(path, folder / "local1", LocalEngine(1), report=False)
    run_campaign(path, folder / "ray2", ray_engine, report=False)
    assert row_texts(read_rows(folder / "local1")) == row_texts(local2)
    assert row_texts(read_rows(folder / "ray2")) == row_texts(local2)
    # The rows differ between cases: the heading and the controller change the numbers.
    assert len({r["tip_deck_rms_m"] for r in local2}) == 4


def test_the_command_joins_a_running_ray_cluster_by_its_address(four_local, ray_engine):
    import ray

    path, folder = four_local
    address = ray.get_runtime_context().gcs_address
    out = folder / "joined"
    done = subprocess.run(
        [sys.executable, "-m", "bringup_scripts.campaign.command", str(path), "-o", str(out)]
        + ["--engine", "ray", "--address", address],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    cpus = int(ray.cluster_resources()["CPU"])
    assert f"4 run (0 failed) on ray ({cpus} workers)" in done.stdout, done.stdout
    assert row_texts(read_rows(out)) == row_texts(read_rows(folder / "local2"))
    assert ray.is_initialized()  # the cluster it joined is still up
    joined = RayEngine(workers=5)  # already connected: the cluster's CPUs, not the 5 asked for
    joined.start()
    assert joined.workers == cpus != 5
    joined.stop()


def test_a_killed_campaign_resumes_without_rerunning_finished_cases(tmp_path, ray_engine):
    # Two short cases, then long ones: the kill lands while a long one runs.
    document = dict(FOUR_CASES, grid={"duration": [1.0, 1.5, 20.0, 21.0, 22.0]})
    path = write_campaign(tmp_path, document)
    out = tmp_path / "out"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "bringup_scripts.campaign.command",
            str(path),
            "-o",
            str(out),
            "--workers",
            "1",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    journal = out / JOURNAL
    deadline = time.monotonic() + 300  # a loaded machine starts a process slowly
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if journal.exists() and journal.read_text().count("\n") >= 2:
                break
            time.sleep(0.01)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    before = journal.read_text().splitlines()
    assert 2 <= len(before) < 5, "the campaign was not killed midway"
    run = run_campaign(path, out, ray_engine, report=False)  # another engine: the same keys
    after = journal.read_text().splitlines()
    assert (run.skipped, run.ran) == (len(before), 5 - len(before))
    assert after[: len(before)] == before  # the finished rows kept as they were
    keys = [json.loads(line)["key"] for line in after]
    assert len(keys) == len(set(keys)) == 5  # no case ran twice
    assert [r["status"] for r in read_rows(out)] == ["ok"] * 5


def test_a_failing_case_is_recorded_and_the_rest_complete(tmp_path, ray_engine):
    # A look-ahead shorter than a step is within the parameter's range, but sea_state refuses it.
    document = dict(FOUR_CASES, grid={"seed": [1, 2, 3]}, cases=[{}, {"sea_state.lookahead": 0.001}])
    path = write_campaign(tmp_path, document)
    run = run_campaign(path, tmp_path / "out", ray_engine)
    rows = read_rows(tmp_path / "out")
    assert [r["status"] for r in rows] == ["ok"] * 3 + ["failed"] * 3 and run.failed == 3
    assert all("lookahead" in r["error"] and r["tip_deck_rms_m"] is None for r in rows[3:])
    assert "## Cases that did not run to the end" in run.report.read_text()
    again = run_campaign(path, tmp_path / "out", ray_engine, report=False)
    assert (again.skipped, again.ran, again.retried) == (3, 3, 3)  # a failed case is tried again


def _dies_on_seed_2(case):
    """A case function whose worker process is killed on the case of seed 2 (as the kernel's
    out-of-memory killer would); module level, so a spawned worker can import it."""
    if case.values.get("seed") == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    from bringup_scripts.campaign.cases import run_case

    return run_case(case)


THREE_SEEDS = dict(FOUR_CASES, duration=1.0, grid={"seed": [1, 2, 3]})


def test_a_dead_local_worker_ends_the_run_in_one_line_and_a_rerun_goes_on(tmp_path, capsys, monkeypatch):
    import bringup_scripts.campaign.command as command

    path = write_campaign(tmp_path, THREE_SEEDS)
    out = tmp_path / "out"
    monkeypatch.setattr(command, "make_engine", lambda *args: LocalEngine(1, task=_dies_on_seed_2))
    assert main([str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "campaign: a worker process died" in err and "run the command again" in err, err
    assert "Traceback" not in err and err.count("\n") <= 2, err  # the progress line, then the reason
    kept = [json.loads(line) for line in (out / JOURNAL).read_text().splitlines()]
    assert [r["seed"] for r in kept] == [1] and kept[0]["status"] == "ok"
    monkeypatch.undo()
    assert main([str(path), "-o", str(out)]) == 0
    assert "1 skipped" in capsys.readouterr().out
    assert [r["status"] for r in read_rows(out)] == ["ok"] * 3


def test_a_dead_ray_worker_fails_its_case_and_the_rest_complete(tmp_path, ray_engine):
    def dies_on_seed_2(case):  # pickled by value: a Ray worker need not import the tests
        import os
        import signal

        from bringup_scripts.campaign.cases import run_case

        if case.values.get("seed") == 2:
            os.kill(os.getpid(), signal.SIGKILL)
        return run_case(case)

    path = write_campaign(tmp_path, THREE_SEEDS)
    run = run_campaign(path, tmp_path / "out", RayEngine(task=dies_on_seed_2), report=False)
    rows = read_rows(tmp_path / "out")
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"] and run.failed == 1
    assert rows[1]["error"].startswith("worker died: WorkerCrashedError"), rows[1]["error"]
    again = run_campaign(path, tmp_path / "out", ray_engine, report=False)
    assert (again.skipped, again.ran, again.retried) == (2, 1, 1)
    assert [r["status"] for r in read_rows(tmp_path / "out")] == ["ok"] * 3


def test_the_polar_figure_and_the_limit_table_show_the_tables_numbers(tmp_path, ray_engine):
    document = dict(
        FOUR_CASES,
        grid={
            "wave_heading": {"values": [90, 135, 180], "unit": "deg"},
            "significant_wave_height": [0.5, 2.0, 4.0],
            "seed": [1, 2],
        },
    )
    path = write_campaign(tmp_path, document)
    run = run_campaign(path, tmp_path / "out", ray_engine, report=False)
    rows = read_rows(tmp_path / "out")
    errors = sorted(r["tip_deck_rms_m"] for r in rows)
    tolerance_m = errors[len(errors) // 2]  # some within, some outside
    grid = polar_grid(rows, "pd", "tip_deck_rms_m", tolerance_m)
    mesh = polar_figure(grid, tolerance_m, "tip_deck_rms_m").axes[0].collections[0]
    shown = np.asarray(mesh.get_array()).reshape(3, 3) * METRES_PER_INCH  # radii x headings
    limits, _ = limiting_table(rows, "tip_deck_rms_m", tolerance_m)
    for i, height in enumerate([0.5, 2.0, 4.0]):
        for j, heading in enumerate([90.0, 135.0, 180.0]):
            cell = [
                r["tip_deck_rms_m"]
                for r in rows
                if r["significant_wave_height"] == height and round(r["wave_heading_deg"], 9) == heading
            ]
            assert len(cell) == 2 and shown[i, j] == pytest.approx(max(cell), rel=1e-12)
    for heading in grid.headings:
        by_height = {
            h: all(
                r["tip_deck_rms_m"] <= tolerance_m
                for r in rows
                if r["significant_wave_height"] == h and abs(r["wave_heading_deg"] - heading) < 1e-9
            )
            for h in (0.5, 2.0, 4.0)
        }
        expected = None
        for h in (0.5, 2.0, 4.0):
            if not by_height[h]:
                break
            expected = h
        assert limits[(float(heading),)]["pd"] == expected
    # The report's table says the same, and its figures are written.
    report = run_campaign(path, tmp_path / "out", ray_engine, tolerance_in=tolerance_m / METRES_PER_INCH)
    assert report.ran == 0 and (tmp_path / "out" / "polar_pd.png").stat().st_size > 10_000
    text = report.report.read_text()
    for (heading,), by_controller in limits.items():
        shown_limit = "none" if by_controller["pd"] is None else f"{by_controller['pd']:g}"
        assert f"| {heading:g} | {shown_limit} |" in text
    assert run.total == 18


def test_a_case_row_matches_the_analysis_of_its_recording(tmp_path, ray_engine):
    document = dict(FOUR_CASES, grid={"controller": ["ship_ff"]})
    path = write_campaign(tmp_path, document)
    run = run_campaign(path, tmp_path / "out", ray_engine, record=True, report=False)
    (row,) = read_rows(tmp_path / "out")
    (mcap,) = (tmp_path / "out" / "runs").glob("*.mcap")
    metrics = run_metrics(load_run_series(mcap))
    for frame in ("deck", "world"):
        for direction in ("horizontal", "vertical"):
            for stat in ("rms", "max"):
                recorded = metrics["tip_error"][frame][direction][f"{stat}_m"]
                assert row[f"tip_{frame}_{direction}_{stat}_m"] == pytest.approx(
                    recorded, rel=1e-9, abs=1e-12
                )
    # The ship motion: from the deck pose at the states here; from /ship/odom (twice as
    # dense, and on through the look-ahead past the run's end) in the recording, cut to
    # the run's span; over 3 s, the states' 100 Hz and the samples' 200 Hz give standard
    # deviations within 1 % (measured: 0.12 % for roll).
    series = load_run_series(mcap)
    for name in ("deck_position", "deck_orientation"):
        kept = getattr(series, name).t <= row["duration"] + 1e-9
        setattr(series, name, Series(getattr(series, name).t[kept], getattr(series, name).values[kept]))
    motion = ship_motion_metrics(series)
    for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw"):
        assert row[f"ship_{dof}_std"] == pytest.approx(motion[dof]["std"], rel=1e-2)
    # A rerun keeps the case: its recording exists.
    assert run_campaign(path, tmp_path / "out", ray_engine, record=True, report=False).skipped == 1
    assert run.ran == 1


def test_bad_campaign_files_are_refused_before_anything_runs(tmp_path):
    with pytest.raises(ConfigurationError, match="neither 'grid' nor 'cases'"):
        load_campaign(write_campaign(tmp_path, {"scenario": "calm", "duration": 1}))
    with pytest.raises(ConfigurationError, match="unknown key 'grids'"):
        load_campaign(write_campaign(tmp_path, {"scenario": "calm", "grids": {}}))
    with pytest.raises(ConfigurationError, match="'cases' is empty"):
        load_campaign(write_campaign(tmp_path, {"scenario": "calm", "cases": []}))


def test_a_row_after_a_torn_journal_line_is_kept(tmp_path):
    from bringup_scripts.campaign.results import ResultStore

    folder = tmp_path / "results"
    store = ResultStore(folder)
    store.add({"key": "a", "status": "ok"})
    with (folder / JOURNAL).open("a") as f:
        f.write('{"key": "b", "sta')  # a kill inside the write
    ResultStore(folder).add({"key": "c", "status": "ok"})
    assert set(ResultStore(folder).done) == {"a", "c"}


def test_a_cell_no_case_ran_in_is_not_operable():
    rows = [
        {"controller": "pd", "wave_heading_deg": h, "sea_state": s, "status": "ok", "tip_deck_rms_m": 0.001}
        for h, s in ((0.0, 4), (0.0, 5), (90.0, 5))  # nothing ran at 90 deg in sea state 4
    ]
    grid = polar_grid(rows, "pd", "tip_deck_rms_m", 0.0254)
    assert grid.operable.tolist() == [[True, False], [True, True]]
    limits, _ = limiting_table(rows, "tip_deck_rms_m", 0.0254)
    assert [limit["pd"] for limit in limits.values()] == [5, None]

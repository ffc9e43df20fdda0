"""`demo` end to end through separate node processes: recordings, metrics and report."""

import json
import subprocess
import sys

import numpy as np
import pytest

from bringup_scripts.demo_command import _experiment_scenario
from bringup_scripts.experiments import EXPERIMENTS
from bringup_scripts.scenario import load_scenario
from recording_pkg.run_file.columns import load_topics
from conftest import ROOT, python_module, wait_for

# These tests wait on DDS discovery between processes, which a loaded 2-core machine
# can delay past any fixed wait; a rerun (same assertions) separates that from a bug.
pytestmark = pytest.mark.flaky(reruns=2)


@pytest.mark.slow
def test_demo_runs_a_swap_through_the_graph_and_writes_its_outputs(tmp_path):
    out = tmp_path / "demo"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "bringup_scripts.demo_command",
            "--output",
            str(out),
            "--only",
            "irregular_swap_pd_to_ship_ff",
            "--duration",
            "2.0",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert (out / "irregular_swap_pd_to_ship_ff.mcap").stat().st_size > 0
    metrics = json.loads((out / "metrics.json").read_text())
    run = metrics["runs"][0]
    assert run["label"] == "irregular_swap_pd_to_ship_ff"
    # The whole run was recorded from t = 0 (the simulator waits paused for the recorder).
    assert run["tip_error"]["deck"]["horizontal"]["rms_m"] > 0
    assert "figures/irregular_swap_pd_to_ship_ff_horizontal.png" in (out / "report.md").read_text()
    assert (out / "report.html").stat().st_size > 0
    # The swap at half time (60 of 120 s, scaled to 1 of 2 s) happened through the topic.
    switches = [(s["controller"], s["time_s"]) for s in run["controller_switches"]]
    assert [name for name, _ in switches] == ["pd", "ship_ff"], switches
    # Requested when the demo sees /clock pass 1 s, made at the first state ship_ff has
    # answered after it arrives: wall-clock driven (docs/design.md, 8), so a window.
    assert 1.0 <= switches[1][1] <= 1.6, switches
    assert "wrote" in result.stdout and str(out) in result.stdout
    # Nothing lost at the end: the simulator stops at the duration, the recorder after it
    # has written every state (stopped with the rest, it dropped those still queued).
    states = load_topics(out / "irregular_swap_pd_to_ship_ff.mcap", {"/joint_states": []})["/joint_states"]
    stamps = np.unique(states["publish_time"])  # the paused initial state is re-sent until resume
    assert (
        stamps[0] == 0
        and np.array_equal(np.diff(stamps), np.full(200, 10_000_000))
        and stamps[-1] == 2_000_000_000
    )


@pytest.mark.parametrize(
    "args, words",
    [
        (["--only", "nope"], "unknown experiment(s) nope; known: regular_pd, "),
        (["--only"], "--only needs at least one experiment name, of: regular_pd, "),
        (["--only", "--duration", "2"], "--only needs at least one experiment name"),
        (["--duration", "0"], "argument --duration: must be a finite number of seconds > 0, got '0'"),
        (["--duration", "nan"], "argument --duration: must be a finite number of seconds > 0, got 'nan'"),
        (["--duration", "inf"], "argument --duration: must be a finite number of seconds > 0, got 'inf'"),
        (["--wall-timeout", "nan"], "argument --wall-timeout: must be a finite number"),
    ],
    ids=[
        "unknown",
        "only_empty",
        "only_then_option",
        "duration_0",
        "duration_nan",
        "duration_inf",
        "wall_nan",
    ],
)
def test_demo_refuses_bad_arguments_with_one_line_and_leaves_earlier_outputs(tmp_path, args, words):
    earlier = {name: f"an earlier demo's {name}" for name in ("metrics.json", "report.md")}
    for name, text in earlier.items():
        (tmp_path / name).write_text(text)
    # A refusal is immediate; a run it let through would take minutes and overrun the timeout.
    result = subprocess.run(
        [sys.executable, "-m", "bringup_scripts.demo_command", "--output", str(tmp_path), *args],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert result.returncode == 2 and words in result.stderr, result.stderr
    assert result.stderr.splitlines()[-1].startswith("demo: error: ")
    assert {name: (tmp_path / name).read_text() for name in earlier} == earlier


def test_each_experiment_starts_the_simulator_paused_on_its_first_controller(tmp_path, spawn):
    # Through the scenario file, not -p: a node's own section beats -p in ROS, so a
    # `-p active_controller:=rlc` left the scenario's pd active and raced the t = 0 switch.
    experiment = next(e for e in EXPERIMENTS if e.name == "regular_rlc")
    path = _experiment_scenario(experiment, tmp_path)
    proc = spawn(
        python_module(
            "arm_dynamics_pkg.simulator_node",
            "--ros-args",
            "-r",
            "__node:=simulator",
            "--params-file",
            str(path),
        ),
        name="simulator",
    )
    assert wait_for(lambda: "active controller" in proc.output(), 30.0), proc.output()
    assert "lockstep, active controller 'rlc'" in proc.output()
    simulator = load_scenario(path)["simulator"]
    assert simulator["start_paused"] is True and simulator["duration"] == experiment.duration

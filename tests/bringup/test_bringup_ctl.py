"""`shipsim-ctl` against a running graph (started by bringup): switch, setpoint, wrench,
pause, step, resume, reset, status; and its refusals."""

import re

import pytest

from bringup_helpers import bringup_argv, ctl, wait_for_sim_time
from conftest import wait_for


def sim_time(status_output):
    return float(re.search(r"sim time: ([0-9.]+) s", status_output).group(1))


@pytest.mark.flaky(reruns=2)  # DDS discovery under load
def test_ctl_drives_a_running_graph(spawn, tmp_path):
    logs = tmp_path / "logs"
    graph = spawn(
        bringup_argv("calm", "--controllers", "pd", "ship_ff", "--status-period", 1, "--log-dir", logs),
        name="bringup",
        cwd=tmp_path,
    )
    assert wait_for_sim_time(graph, 0.5, 120), graph.output()[-3000:]

    status = ctl("status")
    assert status.returncode == 0, status.stderr
    assert (
        "active controller: pd" in status.stdout and "/simulator" in status.stdout and "/pd" in status.stdout
    )

    switched = ctl("switch", "ship_ff")
    assert switched.returncode == 0 and "active controller: ship_ff" in switched.stdout, switched.stderr
    assert "active controller: ship_ff" in ctl("status").stdout

    refused = ctl("--timeout", "3", "switch", "rlc")  # not running: the simulator refuses it
    assert refused.returncode == 1 and "not confirmed" in refused.stderr
    assert refused.stderr.count("\n") == 1

    assert ctl("pause").returncode == 0
    paused = ctl("status").stdout
    assert "paused" in paused
    before = sim_time(paused)
    stepped = ctl("step", "5")
    assert stepped.returncode == 0, stepped.stderr
    assert abs(sim_time(ctl("status").stdout) - (before + 0.05)) < 1e-6
    resumed = ctl("resume")
    assert resumed.returncode == 0 and "resumed at" in resumed.stdout
    assert ctl("step", "1").returncode == 1  # not paused

    point = ctl("setpoint", "--deck", "0.8", "0.0", "2.7")
    assert point.returncode == 0, point.stderr
    assert wait_for(lambda: "holding deck setpoint [0.8, 0.0, 2.7]" in (logs / "ship_ff.log").read_text(), 20)
    joints = ctl("setpoint", "--joints", "0.0", "0.3", "0.2")
    assert joints.returncode == 0, joints.stderr
    assert wait_for(
        lambda: "holding joint setpoint" in (logs / "ship_ff.log").read_text().split("deck setpoint")[-1], 20
    )

    pushed = ctl("wrench", "0", "0", "-200", "--duration", "0.3")
    assert pushed.returncode == 0 and "tip wrench removed at" in pushed.stdout, pushed.stdout + pushed.stderr
    assert "tip wrenches: 0" in ctl("status").stdout  # none refused (stamped with the sim clock)

    assert ctl("reset").returncode == 0
    assert graph.popen.poll() is None, graph.output()[-2000:]


@pytest.mark.parametrize(
    "args, message",
    [
        (["step", "0"], "must be a whole number >= 1"),
        (["setpoint", "--deck", "1", "2"], "expected 3 arguments"),
        (["setpoint", "--joints", "0", "0.3", "--names", "slew"], "--names has 1 names for 2 positions"),
        (["wrench", "0", "0", "nan"], "must be a finite number"),
        (["wrench", "0", "0", "up"], "must be a finite number, got 'up'"),
        (["--timeout", "0", "pause"], "argument --timeout: must be a finite number of seconds > 0, got '0'"),
        (["fly"], "invalid choice: 'fly'"),
    ],
)
def test_ctl_bad_input_exit_2(args, message):
    result = ctl(*args)
    assert result.returncode == 2 and message in result.stderr, result.stderr


def test_ctl_without_a_graph_says_so():
    result = (
        ctl("--timeout", "1", "pause", "--", timeout=60)
        if False
        else ctl("--timeout", "1", "--simulator", "no_simulator_here", "pause")
    )
    assert result.returncode == 1 and "service /no_simulator_here/pause not available" in result.stderr


def test_resume_after_waits_for_the_named_subscribers():
    result = ctl("--timeout", "1", "resume", "--after", "nobody_here")
    assert (
        result.returncode == 1
        and "after 1 s, not subscribed: /joint_states lacks nobody_here; not resumed" in result.stderr
    ), result.stderr


def test_resume_with_a_recorder_waits_for_it_on_each_controllers_torques():
    result = ctl("--timeout", "1", "resume", "--recorder", "no_recorder", "--after", "pd")
    assert result.returncode == 1, result.stderr
    assert "after 1 s, no status from /no_recorder/status yet; not resumed" in result.stderr, result.stderr

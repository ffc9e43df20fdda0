"""`bringup`: bad input refused before anything starts; a run in the foreground with a
recording, stopped by its duration, by Ctrl-C and by SIGTERM, in the right order."""

import os
import signal
import subprocess
import sys

import pytest
import yaml

from bringup_helpers import (
    bringup_argv,
    distinct_steps,
    last_stamp,
    node_logs,
    recording_summary,
    status_times,
    wait_for_sim_time,
)
from conftest import ROOT


def run(*args, env=None, cwd=None):
    return subprocess.run(
        bringup_argv(*args),
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, **(env or {})},
        cwd=cwd,
    )


def test_help_names_every_option():
    result = run("--help")
    assert result.returncode == 0
    for option in (
        "--controllers",
        "--active",
        "--record",
        "--real-time",
        "--duration",
        "--set",
        "--tmux",
        "--tmux-stop",
        "--paused",
        "--log-dir",
    ):
        assert option in result.stdout, option


def _fake_ros2(tmp_path):
    folder = tmp_path / "fakebin"
    folder.mkdir()
    (folder / "ros2").write_text(
        "#!/bin/sh\necho 0.18.9\n"
    )  # what Humble's `ros2 pkg xml ros2cli --tag version` says
    (folder / "ros2").chmod(0o755)
    return folder


@pytest.mark.parametrize(
    "args, env, message",
    [
        (["no_such_scenario"], {}, "scenario 'no_such_scenario' is neither a YAML file nor one of: calm"),
        (["calm", "--controllers", "pd", "pid"], {}, "unknown controller 'pid'; known: pd, rlc"),
        (
            ["calm", "--controllers", "pd", "--active", "ship_ff"],
            {},
            "--active ship_ff is not among --controllers pd",
        ),
        (["calm", "--record", "EXISTING"], {}, "exists: choose another name or remove it"),
        (
            ["calm", "--set", "sea_state.significant_wave_heigth=3"],
            {},
            "did you mean significant_wave_height?",
        ),
        (["calm", "--set", "sea_state.significant_wave_height=-3"], {}, "outside the allowed range"),
        (["calm", "--set", "arm.payload_mass=3"], {}, "no node 'arm' in this graph"),
        (["calm", "--set", "payload_mass"], {}, "expected NODE.PARAM=VALUE"),
        ([], {}, "a scenario is needed"),
        (["calm", "--tmux"], {"PATH": "EMPTY"}, "--tmux needs tmux, which is not on PATH"),
        (
            ["calm"],
            {"PATH": "FAKE_ROS2", "ROS_DISTRO": "humble"},
            "is ROS 2 humble (ROS_DISTRO); this project needs Jazzy",
        ),
        (["calm"], {"PATH": "FAKE_ROS2", "ROS_DISTRO": ""}, "has ros2cli 0.18.9, not Jazzy's 0.32.x"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_started(tmp_path, args, env, message):
    existing = tmp_path / "existing.mcap"
    existing.write_bytes(b"keep me")
    args = [str(existing) if a == "EXISTING" else a for a in args]
    paths = {"EMPTY": str(tmp_path), "FAKE_ROS2": f"{_fake_ros2(tmp_path)}{os.pathsep}{os.environ['PATH']}"}
    env = {k: paths.get(v, v) for k, v in env.items()}
    logs = tmp_path / "logs"
    result = run(*args, "--log-dir", logs, env=env, cwd=tmp_path)
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.count("\n") == 1 and message in result.stderr, result.stderr
    assert result.stdout == "" and not logs.exists()
    assert existing.read_bytes() == b"keep me"


def test_merged_params_file_carries_the_options_in_the_nodes_own_sections(tmp_path):
    from bringup_scripts.bringup_command import build_parser, make_plan, write_params

    args = build_parser().parse_args(
        [
            "sea_state_5_irregular",
            "--controllers",
            "pd",
            "ship_ff",
            "--active",
            "ship_ff",
            "--real-time",
            "--duration",
            "4",
            "--set",
            "sea_state.significant_wave_height=3",
            "--set",
            "simulator.initial_positions=slew=0.1, shoulder=0.3, elbow=0.2",
            "--set",
            "pd.crossover_frequency=2.5",
        ]
    )
    plan = make_plan(args)
    assert [n.name for n in plan.nodes] == ["sea_state", "pd", "ship_ff", "simulator"]
    document = yaml.safe_load(write_params(plan, tmp_path / "p.yaml").read_text())
    simulator = document["simulator"]["ros__parameters"]
    assert simulator["mode"] == "real_time" and simulator["duration"] == 4.0
    assert simulator["active_controller"] == "ship_ff" and simulator["start_paused"] is True
    assert simulator["initial_positions"] == "slew=0.1, shoulder=0.3, elbow=0.2"
    assert document["sea_state"]["ros__parameters"]["significant_wave_height"] == 3
    assert document["sea_state"]["ros__parameters"]["vessel"] == "coastal_patrol"  # the scenario's stays
    assert document["pd"]["ros__parameters"]["crossover_frequency"] == 2.5


def test_a_scenario_file_is_accepted_by_path(tmp_path):
    from bringup_scripts.bringup_command import build_parser, make_plan

    scenario = tmp_path / "mine.yaml"
    scenario.write_text(
        (ROOT / "bringup_scripts" / "bringup_scripts" / "scenarios" / "calm.yaml").read_text()
    )
    plan = make_plan(build_parser().parse_args([str(scenario)]))
    assert plan.scenario == scenario and plan.controllers == ["pd"] and plan.active == "pd"


def _stop_lines(output):
    return [line for line in output.splitlines() if line.startswith("[bringup] stopping")]


def test_runs_to_its_duration_with_prefixed_output_logs_status_and_recording(spawn, tmp_path):
    recording, logs = tmp_path / "run.mcap", tmp_path / "logs"
    proc = spawn(
        bringup_argv(
            "calm",
            "--controllers",
            "pd",
            "ship_ff",
            "--record",
            recording,
            "--duration",
            3,
            "--status-period",
            1,
            "--log-dir",
            logs,
        ),
        name="bringup",
        cwd=tmp_path,
    )
    assert proc.wait(timeout=180) == 0, proc.output()[-3000:]
    output = proc.output()
    for name in ("recorder", "sea_state", "pd", "ship_ff", "simulator"):
        assert (logs / f"{name}.log").is_file(), name
    texts = node_logs(logs)
    assert "reached duration" in texts["simulator"] and "[simulator] " in output and "[pd] " in output
    assert "[pd] " not in texts["pd"]  # the logs hold the node's own lines
    assert status_times(output) and "active pd" in output and "watchdog events 0" in output
    assert _stop_lines(output) == ["[bringup] stopping sea_state, pd, ship_ff", "[bringup] stopping recorder"]
    counts = recording_summary(recording)
    # t = 0 .. 3 s, every state and both controllers' answers to it (distinct stamps: the
    # paused state at t = 0 is re-sent until the resume)
    for topic in (
        "/clock",
        "/joint_states",
        "/controllers/pd/joint_torque",
        "/controllers/ship_ff/joint_torque",
    ):
        assert distinct_steps(recording, topic) == list(range(301)), (topic, counts)
    assert abs(last_stamp(recording) - 3.0) < 1e-9


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_simulator_first_recorder_last_and_finalises(spawn, tmp_path, sig):
    recording, logs = tmp_path / "run.mcap", tmp_path / "logs"
    proc = spawn(
        bringup_argv("calm", "--record", recording, "--status-period", 1, "--log-dir", logs),
        name="bringup",
        cwd=tmp_path,
    )
    assert wait_for_sim_time(proc, 1.0, 120), proc.output()[-3000:]
    os.kill(proc.popen.pid, sig)  # the bringup alone, as Ctrl-C in its terminal or a kill would
    assert proc.wait(timeout=120) == 0, proc.output()[-3000:]
    output = proc.output()
    assert _stop_lines(output) == [
        "[bringup] stopping simulator",
        "[bringup] stopping sea_state, pd",
        "[bringup] stopping recorder",
    ], output[-2000:]
    assert f"stopped (signal {sig.name})" in output
    counts = recording_summary(recording)
    # the state in flight when the simulator is interrupted may miss one of its two topics
    assert counts["/joint_states"] >= 100 and abs(counts["/clock"] - counts["/joint_states"]) <= 1, counts


def test_installed_bringup_is_an_executable_of_bringup_scripts():
    path = __import__("pathlib").Path(sys.prefix) / "lib" / "bringup_scripts" / "bringup"
    assert path.is_file() and os.access(path, os.X_OK)
    assert (__import__("pathlib").Path(sys.prefix) / "bin" / "shipsim-ctl").is_file()


def test_nodes_do_not_outlive_a_killed_bringup(spawn, tmp_path):
    import time

    from conftest import wait_for

    proc = spawn(
        bringup_argv("calm", "--status-period", 1, "--log-dir", tmp_path / "logs"),
        name="bringup",
        cwd=tmp_path,
    )
    assert wait_for_sim_time(proc, 0.5, 120), proc.output()[-3000:]
    children = [
        int(p)
        for p in subprocess.run(
            ["pgrep", "-P", str(proc.popen.pid)], capture_output=True, text=True
        ).stdout.split()
    ]
    assert len(children) == 3  # sea_state, pd, simulator
    os.kill(proc.popen.pid, signal.SIGKILL)
    proc.wait(timeout=10)

    def gone():
        return not [
            pid
            for pid in children
            if os.path.exists(f"/proc/{pid}") and "zombie" not in open(f"/proc/{pid}/status").read()
        ]

    assert wait_for(gone, 30), "nodes outlived their bringup"
    time.sleep(0.1)


def test_output_to_a_closed_pipe_does_not_stop_the_stopping():
    """`bringup | tee` and Ctrl-C: tee dies first; writing the status must not raise."""
    import io

    from bringup_scripts.bringup_command import Printer

    class Gone(io.StringIO):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

    printer = Printer(Gone())
    printer.line("[bringup] stopping simulator")
    printer.line("[bringup] stopping recorder")
    assert printer.closed

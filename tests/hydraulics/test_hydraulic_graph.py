"""Hydraulic joints through the node graph (lockstep) and in process: the same joint
trajectory and the same /arm/actuators, bit for bit, and the run file carries them.

pd, simulator (`actuator:=hydraulic`) and sea_state run as their own processes with the
packaged scenario; the in-process runner runs the same scenario with the same override.
"""

import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario, scenario_path
from conftest import python_module
from recording_pkg import load_topics, open_run
from shipsim_common import qos
from shipsim_common.stamps import time_to_ns

pytestmark = pytest.mark.flaky(reruns=2)  # DDS discovery between processes on a loaded machine

SCENARIO = "sea_state_5_irregular"
DURATION = 1.0  # s: 100 steps


def _graph(spawn):
    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node("hydraulic_probe", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    states, actuators = {}, {}
    node.create_subscription(
        JointState,
        "/joint_states",
        lambda m: states.setdefault(time_to_ns(m.header.stamp), (list(m.position), list(m.velocity))),
        qos.STATE,
    )
    node.create_subscription(
        JointState,
        "/arm/actuators",
        lambda m: actuators.setdefault(
            time_to_ns(m.header.stamp), (list(m.name), list(m.position), list(m.effort))
        ),
        qos.STATE,
    )
    node.create_publisher(String, "/arm/active_controller", qos.LATCHED).publish(String(data="pd"))
    params = str(scenario_path(SCENARIO))

    def spin_until(done, timeout, why):
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert done(), why

    # The start order of tests/bringup/test_graph_equivalence.py, for the same reasons.
    pd = spawn(
        python_module("controllers_pkg.pd_node", "--ros-args", "--params-file", params),
        name="pd",
        env={"RCUTILS_LOGGING_BUFFERED_STREAM": "0"},
    )
    try:
        spin_until(lambda: "pd: active" in pd.output(), 30.0, pd.output())
        simulator = spawn(
            python_module(
                "arm_dynamics_pkg.simulator_node",
                "--ros-args",
                "--params-file",
                params,
                "-p",
                f"duration:={DURATION}",
                "-p",
                "command_timeout:=60.0",
                "-p",
                "actuator:=hydraulic",
            ),
            name="simulator",
        )
        spin_until(
            lambda: node.count_publishers("/joint_states") > 0 or simulator.popen.poll() is not None,
            30.0,
            "the simulator's /joint_states never reached the probe",
        )
        spawn(
            python_module("ship_motion_pkg.sea_state_node", "--ros-args", "--params-file", params),
            name="sea_state",
        )
        spin_until(lambda: simulator.popen.poll() is not None, 60.0, simulator.output()[-3000:])
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert simulator.popen.poll() == 0, simulator.output()[-3000:]
    assert "sub-steps" in simulator.output()  # the start-up line says how it steps
    return states, actuators


@pytest.mark.slow
def test_hydraulic_graph_and_in_process_agree_bit_for_bit(spawn, tmp_path):
    states, actuators = _graph(spawn)
    scenario = load_scenario(SCENARIO)
    scenario["simulator"]["actuator"] = "hydraulic"
    record = tmp_path / "hydraulic.mcap"
    result = run_scenario(scenario, DURATION, controllers=["pd"], record=record)
    stamps = sorted(states)
    assert stamps == [round(t * 1e9) for t in result.t]
    assert np.array_equal(np.array([states[s][0] for s in stamps]), result.q)
    assert np.array_equal(np.array([states[s][1] for s in stamps]), result.v)
    run = open_run(record)
    recorded = load_topics(run, {"/arm/actuators": ["name", "position", "effort"]})["/arm/actuators"]
    run.close()
    assert sorted(actuators) == stamps == list(recorded["publish_time"])
    for k, stamp in enumerate(stamps):
        names, position, effort = actuators[stamp]
        assert list(recorded["name"][k]) == names and names[:4] == [
            "slew/cylinder",
            "slew/spool",
            "slew/pressure_a",
            "slew/pressure_b",
        ]
        assert np.array_equal(recorded["position"][k], position) and np.array_equal(
            recorded["effort"][k], effort
        )
    pressures = np.array([actuators[s][1][2::4] + actuators[s][1][3::4] for s in stamps])
    assert np.all(pressures > 0) and np.ptp(pressures) > 1e4  # the chambers worked


@pytest.mark.slow
def test_the_comparison_command_writes_both_actuations_side_by_side(tmp_path, capsys):
    from bringup_scripts.hydraulic_comparison import main

    assert main(["-o", str(tmp_path), "--duration", "0.3", "--experiments", "irregular_pd"]) == 0
    report = (tmp_path / "report.md").read_text()
    assert (
        "| irregular_pd |" in report
        and (tmp_path / "figures" / "irregular_pd_hydraulic.png").stat().st_size > 0
    )
    import json

    (row,) = json.loads((tmp_path / "metrics.json").read_text())
    assert row["ideal_torque"]["vertical_rms_in"] != row["hydraulic"]["vertical_rms_in"]  # two different runs
    assert 0.0 < row["hydraulic"]["least_pressure_bar"] < row["hydraulic"]["peak_pressure_bar"] <= 210.0
    assert main(["-o", str(tmp_path), "--experiments", "nonesuch"]) == 2
    assert "hydraulic_comparison: unknown experiment 'nonesuch'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:
        main(["-o", str(tmp_path), "--duration", "-1"])
    assert stop.value.code == 2
    assert "argument --duration: must be a finite number of seconds > 0, got '-1'" in capsys.readouterr().err


@pytest.mark.slow
def test_analyze_reads_the_recorded_actuators(tmp_path):
    from recording_pkg.analysis.metrics import run_metrics
    from recording_pkg.analysis.run_series import load_run_series

    scenario = load_scenario(SCENARIO)
    scenario["simulator"]["actuator"] = "shoulder=hydraulic, elbow=hydraulic"
    record = tmp_path / "run.mcap"
    result = run_scenario(scenario, 0.3, controllers=["pd"], record=record)
    metrics = run_metrics(load_run_series(record))["actuators"]
    assert sorted(metrics) == ["elbow", "shoulder"]
    for i, joint in enumerate(result.actuator_joints):
        states = result.actuators[:, i]
        assert metrics[joint]["pressure_a_bar"]["max"] == float(states[:, 6].max()) / 1e5
        assert metrics[joint]["current_mA"]["peak"] == float(np.abs(states[:, 5]).max())
        assert metrics[joint]["force_peak_kN"] == float(np.abs(states[:, 2]).max()) / 1e3


@pytest.mark.parametrize(
    ("params", "message"),
    [
        (["actuator:=hydraulic", "hydraulic_rod:=shoulder=0.2"], "parameter 'hydraulic_rod'"),
        (["actuator:=hydraulic", "hydraulic_substeps:=1"], "parameter 'hydraulic_substeps'"),
    ],
)
def test_the_simulator_refuses_bad_hydraulics_with_one_line(spawn, params, message):
    args = ["--ros-args"] + [a for p in params for a in ("-p", p)]
    proc = spawn(python_module("arm_dynamics_pkg.simulator_node", *args), name="simulator")
    assert proc.wait(timeout=60) == 2
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], lines

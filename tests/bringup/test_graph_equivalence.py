"""The same scenario through the node graph (lockstep, separate
processes) and in process gives the same joint trajectory to 1e-9 rad.

pd, simulator and sea_state are started as their own processes with the packaged
scenario as --params-file (the simulator's `duration` ends the run); /joint_states is
taken in the test process. Both sides share every core and convert the same messages
with the same functions, so the difference is expected to be exactly zero; 1e-9 rad is
the bound the contract sets.
"""

import pytest
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario, scenario_path
from conftest import python_module
from shipsim_common import qos
from shipsim_common.stamps import time_to_ns

# These tests wait on DDS discovery between processes, which a loaded 2-core machine
# can delay past any fixed wait; a rerun (same assertions) separates that from a bug.
pytestmark = pytest.mark.flaky(reruns=2)

SCENARIO = "sea_state_5_irregular"
DURATION = 3.0  # s of sim time: 300 steps at the scenario's dt = 0.01 s
TOLERANCE = 1e-9  # rad, the bound the contract sets


def graph_joint_states(spawn, duration):
    """{stamp ns: (position, velocity, effort)} of one lockstep run of SCENARIO through the graph."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node("equivalence_probe", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    states = {}

    def keep(message):  # a re-sent state repeats its stamp and its numbers
        states.setdefault(
            time_to_ns(message.header.stamp),
            (list(message.position), list(message.velocity), list(message.effort)),
        )

    subscription = node.create_subscription(JointState, "/joint_states", keep, qos.STATE)
    selection = node.create_publisher(String, "/arm/active_controller", qos.LATCHED)
    selection.publish(String(data="pd"))
    params = str(scenario_path(SCENARIO))

    def spin_until(done, timeout, why):
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert done(), why

    # The order makes the run's start deterministic. pd learns it is selected before any
    # state comes (in process it knows from the start; a state answered while it thinks
    # itself inactive restarts its law there). The state at t = 0 is published only once
    # this probe hears the simulator, since the simulator waits for ship motion and
    # sea_state starts last; pd, if later, is given that state again (every
    # resend_period, and the watchdog is far off), so no state goes unheard.
    pd = spawn(
        python_module("controllers_pkg.pd_node", "--ros-args", "--params-file", params),
        name="pd",
        env={"RCUTILS_LOGGING_BUFFERED_STREAM": "0"},
    )
    simulator = sea_state = None
    try:
        spin_until(lambda: "pd: active" in pd.output(), 30.0, pd.output())
        simulator = spawn(
            python_module(
                "arm_dynamics_pkg.simulator_node",
                "--ros-args",
                "--params-file",
                params,
                "-p",
                f"duration:={duration}",
                "-p",
                "command_timeout:=60.0",
            ),
            name="simulator",
        )
        spin_until(
            lambda: subscription.get_publisher_count() > 0 or simulator.popen.poll() is not None,
            30.0,
            "the simulator's /joint_states never reached the probe",
        )
        sea_state = spawn(
            python_module("ship_motion_pkg.sea_state_node", "--ros-args", "--params-file", params),
            name="sea_state",
        )
        spin_until(lambda: simulator.popen.poll() is not None, 40.0, simulator.output()[-3000:])
        deadline = time.monotonic() + 0.3  # what is still on the way
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    status = simulator.popen.poll()
    assert status == 0, f"simulator status {status}:\n{simulator.output()[-3000:]}"
    for process in (sea_state, pd):
        assert process.popen.poll() is None, process.output()[-3000:]
    return states


@pytest.mark.slow
def test_lockstep_graph_and_in_process_give_the_same_joint_trajectory(spawn):
    graph = graph_joint_states(spawn, DURATION)
    result = run_scenario(load_scenario(SCENARIO), DURATION, controllers=["pd"])
    stamps = sorted(graph)
    assert stamps == [round(t * 1e9) for t in result.t], "the graph's states are not the in-process grid"
    position = np.array([graph[s][0] for s in stamps])
    velocity = np.array([graph[s][1] for s in stamps])
    effort = np.array([graph[s][2] for s in stamps])
    position_error = float(np.max(np.abs(position - result.q)))
    velocity_error = float(np.max(np.abs(velocity - result.v)))
    print(
        f"\nmax |q_graph - q_inprocess| = {position_error:.3g} rad, max |v| difference {velocity_error:.3g} rad/s "
        f"over {len(stamps)} states; the arm moved {np.max(np.abs(result.q - result.q[0])):.3g} rad"
    )
    assert position_error <= TOLERANCE
    assert velocity_error <= TOLERANCE  # same bound per second of the step: the state is (q, v)
    # /joint_states effort at t_k is what was applied over the step that ended there.
    assert np.array_equal(effort[1:], result.effort) and not effort[0].any()
    assert set(result.source) == {"pd"}
    assert np.max(np.abs(result.q - result.q[0])) > 1e-3  # the deck moved the arm: a real trajectory

"""shipsim_common.ros_parameters and node_main on a real rclpy node (in this process)."""

import re
import sys

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from conftest import python_module
from shipsim_common.node_main import ConfigurationError, EventsLoop, NodeExit, run_node
from shipsim_common.parameter_spec import ParameterError, ParameterSpec
from shipsim_common.ros_parameters import declare_parameters

SPECS = [
    ParameterSpec("gain", 1.0, "a gain", minimum=0.0, maximum=10.0),
    ParameterSpec("mode", "a", "a mode", choices=("a", "b")),
]


def _with_node(overrides, on_change=None):
    rclpy.init(args=["--ros-args"] + [a for k, v in overrides.items() for a in ("-p", f"{k}:={v}")])
    node = Node("plumbing_test")
    try:
        return node, declare_parameters(node, SPECS, on_change)
    except Exception:
        node.destroy_node()
        rclpy.try_shutdown()
        raise


def _close(node):
    node.destroy_node()
    rclpy.try_shutdown()


def test_integer_accepted_for_double_from_command_line():
    node, values = _with_node({"gain": 3})
    try:
        assert values["gain"] == 3.0
        descriptor = node.describe_parameter("gain")
        assert "a gain" in descriptor.description and "[0, 10]" in descriptor.additional_constraints
    finally:
        _close(node)


def test_out_of_range_at_start_raises_parameter_error():
    try:
        _with_node({"gain": 11.0})
    except ParameterError as error:
        assert "parameter 'gain'" in str(error) and "[0, 10]" in str(error)
    else:
        raise AssertionError("a gain of 11 was accepted")


def test_run_time_change_out_of_range_refused_in_range_applied():
    changes = []
    node, _ = _with_node({}, on_change=lambda name, value: changes.append((name, value)))
    try:
        refused = node.set_parameters([Parameter("gain", value=-1.0)])[0]
        assert not refused.successful and "parameter 'gain'" in refused.reason
        assert node.get_parameter("gain").value == 1.0
        accepted = node.set_parameters([Parameter("gain", value=2)])[0]
        assert accepted.successful and changes == [("gain", 2)]
    finally:
        _close(node)


def test_fixed_parameters_refuse_run_time_change():
    node, _ = _with_node({})
    try:
        result = node.set_parameters([Parameter("mode", value="b")])[0]
        assert not result.successful and "fixed" in result.reason
    finally:
        _close(node)


class _BadStart(Node):
    def __init__(self):
        raise ConfigurationError("rao_file '/nope.csv' cannot be read")


class _Stops(Node):
    def __init__(self):
        super().__init__("stops")
        self.create_timer(0.01, self._stop)

    def _stop(self):
        raise NodeExit(3, "NaN state")


def test_run_node_turns_configuration_error_into_one_line_and_status_2(capsys):
    assert run_node(_BadStart, args=[]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["_BadStart: rao_file '/nope.csv' cannot be read"]


def test_run_node_node_exit_status_and_clean_shutdown(capsys):
    assert run_node(_Stops, args=[]) == 3
    assert "NaN state" in capsys.readouterr().err
    assert not rclpy.ok()


class _StopsLater(Node):
    """Ends itself through pending_exit after a few timer ticks (EventsLoop's way)."""

    def __init__(self):
        super().__init__("stops_later")
        self.pending_exit = None
        self.ticks = 0
        self.create_timer(0.01, self._tick)

    def _tick(self):
        self.ticks += 1
        if self.ticks == 5:
            self.pending_exit = NodeExit(4, "done after 5 ticks")


def test_events_loop_runs_callbacks_and_ends_with_the_pending_exit(capfd):
    # capfd, not capsys: EventsExecutor enables faulthandler, which needs a real stderr fd.
    assert run_node(_StopsLater, args=[], executor=EventsLoop()) == 4
    assert "done after 5 ticks" in capfd.readouterr().err
    assert not rclpy.ok()


class _NeverBuilt(Node):
    def __init__(self):
        raise AssertionError("rclpy.init should have failed first")


def test_unreadable_params_file_is_one_line_and_status_2(capfd, tmp_path):
    assert run_node(_NeverBuilt, args=["--ros-args", "--params-file", str(tmp_path / "missing.yaml")]) == 2
    ours = [line for line in capfd.readouterr().err.splitlines() if line.startswith("_NeverBuilt:")]
    assert len(ours) == 1 and "missing.yaml" in ours[0]
    assert not rclpy.ok()


def test_help_is_asked_for_only_before_ros_args():
    from shipsim_common.node_help import help_requested

    assert help_requested(["exe", "--help"]) and help_requested(["exe", "-h", "--ros-args", "-p", "x:=1"])
    assert not help_requested(["exe"]) and not help_requested(["exe", "--ros-args", "-r", "--help:=x"])


def test_every_parameter_node_prints_its_parameters_for_help_without_starting(capsys):
    import importlib

    from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
    from controllers_pkg.controller_core import controller_parameters
    from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

    nodes = [
        ("ship_motion_pkg.sea_state_node", SEA_STATE_PARAMETERS),
        ("arm_dynamics_pkg.simulator_node", SIMULATOR_PARAMETERS),
    ]
    nodes += [
        (f"controllers_pkg.{law}_node", controller_parameters(law))
        for law in ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold")
    ]
    for module, specs in nodes:
        assert importlib.import_module(module).main([module, "--help"]) == 0
        text = capsys.readouterr().out
        assert text.startswith("usage:"), module
        missing = [spec.name for spec in specs if f"\n  {spec.name} (" not in text]
        assert not missing, f"{module} --help lacks {missing}"
        assert not rclpy.ok()  # the node was not started


def test_a_near_miss_of_a_parameter_name_is_found_and_shared_keys_are_not():
    from shipsim_common.ros_parameters import _overrides, likely_misspelt

    node, values = _with_node({"gainn": 2.0, "dt": 0.01, "payload_mass": 5.0})
    try:
        given = _overrides(node)
        assert {"gainn", "dt", "payload_mass"} <= set(given)  # what rclpy handed this node
        assert values["gain"] == 1.0  # the typo did not set the gain
        assert likely_misspelt(given, [spec.name for spec in SPECS]) == [("gainn", "gain")]
    finally:
        _close(node)


def test_declaring_logs_the_near_miss_with_the_name_meant(capfd):
    node, _ = _with_node({"gainn": 2.0})
    _close(node)
    assert "'gainn' is not one of this node's and is ignored; did you mean 'gain'?" in capfd.readouterr().err


def test_params_file_paths_are_those_inside_ros_args_sections():
    from shipsim_common.params_files import params_file_paths

    argv = [
        "exe",
        "--params-file",
        "user.yaml",
        "--ros-args",
        "-p",
        "a:=1",
        "--params-file",
        "one.yaml",
        "--",
        "--params-file",
        "after_end.yaml",
        "--ros-args",
        "--params-file",
        "two.yaml",
        "--params-file",
    ]
    assert params_file_paths(argv) == ["one.yaml", "two.yaml"]


SCENARIO = {
    "/**": {"ros__parameters": {"dt": 0.01, "gainn": 1.0}},
    "plumbing_test": {"ros__parameters": {"gain": 2.0, "wrench": {"x": 1.0}}},
    "/plumbing_test": {"ros__parameters": {"mode": "b"}},
    "/**/plumbing_test": {"ros__parameters": {"shared": 1}},
    "/ns": {"renamed": {"ros__parameters": {"depth": 3}}},
    "renamed": {"ros__parameters": {"period": 1.0}},
}


def test_own_section_by_plain_and_fully_qualified_name_wildcards_ignored():
    from shipsim_common.params_files import own_section_parameters

    assert sorted(own_section_parameters(SCENARIO, "/plumbing_test")) == [
        ("/plumbing_test", "mode"),
        ("plumbing_test", "gain"),
        ("plumbing_test", "wrench.x"),
    ]


def test_own_section_follows_the_remapped_name_and_namespace():
    from shipsim_common.params_files import own_section_parameters

    assert own_section_parameters(SCENARIO, "/renamed") == [("renamed", "period")]
    assert own_section_parameters(SCENARIO, "/ns/renamed") == [("/ns/renamed", "depth")]
    assert own_section_parameters(SCENARIO, "/other") == []


class _Declares(Node):
    """Declares SPECS under the name plumbing_test (remappable) and stops with status 5."""

    def __init__(self):
        super().__init__("plumbing_test")
        declare_parameters(self, SPECS)
        raise NodeExit(5, "declared")


def _params_file(tmp_path, document):
    import yaml

    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


def test_unknown_key_of_own_section_after_remapping_refuses_start(capfd, tmp_path):
    path = _params_file(
        tmp_path,
        {
            "renamed": {"ros__parameters": {"gainn": 2.0, "use_sim_time": False}},
            "plumbing_test": {"ros__parameters": {"not_this_node": 1}},
        },
    )
    args = ["prog", "--ros-args", "-r", "__node:=renamed", "--params-file", str(path)]
    assert run_node(_Declares, args=args) == 2
    ours = [line for line in capfd.readouterr().err.splitlines() if line.startswith("prog:")]
    assert ours == [
        f"prog: parameter 'gainn' in section 'renamed' of {path}: not one of this node's; "
        "did you mean 'gain'?"
    ]
    assert not rclpy.ok()


def test_shared_keys_use_sim_time_and_another_nodes_section_are_accepted(capfd, tmp_path):
    path = _params_file(
        tmp_path,
        {
            "/**": {"ros__parameters": {"dt": 0.01}},
            "plumbing_test": {"ros__parameters": {"gain": 2.0, "use_sim_time": False}},
            "simulator": {"ros__parameters": {"marker_period": 0.1}},
        },
    )
    assert run_node(_Declares, args=["prog", "--ros-args", "--params-file", str(path)]) == 5
    assert "prog: declared" in capfd.readouterr().err


def test_a_node_refuses_an_unknown_key_in_its_own_section_with_one_line(spawn, tmp_path):
    path = _params_file(
        tmp_path,
        {
            "/**": {"ros__parameters": {"marker_period": 0.1}},
            "gravity_hold": {"ros__parameters": {"hold_dampingg": 2.0}},
        },
    )
    node = spawn(
        python_module("controllers_pkg.gravity_hold_node", "--ros-args", "--params-file", path),
        name="gravity_hold",
    )
    assert node.wait(timeout=60) == 2
    assert node.output().strip().splitlines() == [
        f"gravity_hold_node.py: parameter 'hold_dampingg' in section 'gravity_hold' of {path}: "
        "not one of this node's; did you mean 'hold_damping'?"
    ]


def test_simulator_help_gives_its_services_and_exit_statuses(capsys):
    from arm_dynamics_pkg import simulator_node

    assert simulator_node.main(["simulator", "--help"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: simulator [-h]")
    assert all(f"~/{service}" in text for service in ("pause", "resume", "step", "reset")), text
    assert "/joint_states" in text and "Lockstep" in text
    assert (
        "exit status: 0 normal stop" in text and "1 the run stopped" in text and "2 refused at start" in text
    )
    assert not rclpy.ok()


def test_controller_help_gives_the_shared_topics_after_its_law():
    from controllers_pkg.pd_node import PdNode
    from shipsim_common.node_help import node_description

    text = node_description(PdNode)
    assert text.startswith("Node `pd`:") and "/controllers/<name>/joint_torque" in text


# A node that is always publishing: a Ctrl-C lands in the middle of a callback's publish.
_BUSY_NODE = """
import sys
from rclpy.node import Node
from std_msgs.msg import UInt32
from shipsim_common.node_main import EventsLoop, run_node

class Busy(Node):
    def __init__(self):
        super().__init__("busy_publisher")
        self.publisher = self.create_publisher(UInt32, "/busy", 10)
        self.create_timer(0.001, self.burst)
        self.create_subscription(UInt32, "/busy", lambda m: self.publisher.publish(m), 10)

    def burst(self):
        for n in range(200):
            self.publisher.publish(UInt32(data=n))
        print("bursting", flush=True)

sys.exit(run_node(Busy, executor=EventsLoop() if sys.argv[1] == "events" else None))
"""


@pytest.mark.parametrize("loop, stops", [("events", 5), ("default", 2)])
def test_ctrl_c_under_a_publishing_callback_exits_0_without_a_traceback(spawn, loop, stops):
    """rclpy's own SIGINT handler shut the context down under a running callback: about
    every other Ctrl-C printed [FATAL] ... publisher's context is invalid and a traceback
    (EventsExecutor), so several stops are tried."""
    import signal

    from conftest import wait_for

    proc = spawn([sys.executable, "-c", _BUSY_NODE, loop], name="busy")
    assert wait_for(lambda: proc.output().count("bursting") > 3 or proc.popen.poll() is not None, 60)
    statuses = []
    for _ in range(stops):
        statuses.append(proc.stop(signal.SIGINT, timeout=20))
        output = proc.output()
        assert statuses[-1] == 0 and not re.search(r"Traceback|FATAL|context is invalid", output), output[
            -3000:
        ]
        proc = spawn([sys.executable, "-c", _BUSY_NODE, loop], name="busy")
        assert wait_for(lambda: proc.output().count("bursting") > 3 or proc.popen.poll() is not None, 60)
    proc.stop(signal.SIGKILL)

"""ControllerCore: the numbers entry points (the in-process runner's) answer exactly as
the message entry points (the controller node's) do for messages carrying those numbers."""

import re

import numpy as np
import pytest
from controllers_pkg.arm_terms import deck_at_rest, gravity_torque
from controllers_pkg.controller_core import ControllerCore, controller_parameters
from controllers_pkg.laws import CONTROLLER_NAMES
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from ship_motion_pkg.deck_messages import imu_message, messages_to_sample, sample_to_messages
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import ns_to_time

from arm_deck_samples import deck_sample

PERIOD_NS = 10_000_000


def _core(law, **values):
    core = ControllerCore(law, resolve(controller_parameters(law), values))
    core.on_confirmed(law)
    return core


def _states(count):
    rng = np.random.default_rng(3)
    return [(k * PERIOD_NS, rng.uniform(-0.5, 0.5, 3), rng.normal(0.0, 0.2, 3)) for k in range(count)]


def _joint_state(stamp_ns, q, v, names):
    message = JointState(name=list(names), position=q.tolist(), velocity=v.tolist())
    message.header.stamp = ns_to_time(stamp_ns)
    return message


def test_answer_state_is_answer_without_the_messages():
    by_message, by_numbers = _core("ship_ff"), _core("ship_ff")
    for k, (stamp, q, v) in enumerate(_states(20)):
        ship = deck_sample(
            position=[0.1 * k, 0.0, 0.2],
            orientation_rpy=[0.05, -0.02 * k, 0.3],
            angular_velocity=[0.01, 0.02, -0.03],
            linear_acceleration=[0.0, 0.3, -0.1 * k],
        )
        odom, accel = sample_to_messages(stamp, ship)
        by_message.add_odom(serialize_message(odom))  # what the node's raw subscription gets
        by_message.add_accel(serialize_message(accel))
        by_numbers.add_deck_sample(*messages_to_sample(odom, accel))
        command = by_message.answer(_joint_state(stamp, q, v, by_message.joint_names))
        effort = by_numbers.answer_state(stamp, q.copy(), v.copy())
        assert list(command.effort) == effort and command.name == by_numbers.joint_names
        assert (command.header.stamp.sec, command.header.stamp.nanosec) == divmod(stamp, 1_000_000_000)
    assert by_numbers.states == by_message.states == 20


def test_imu_readings_by_number_are_the_imu_messages():
    by_message, by_numbers = _core("ship_ff", ship_source="imu"), _core("ship_ff", ship_source="imu")
    for k, (stamp, q, v) in enumerate(_states(15)):
        reading = ([0.01 * k, -0.02, 0.003 * k, 1.0], [0.1, -0.05 * k, 0.02], [0.3, 0.1, 9.81 + 0.01 * k])
        by_message.add_imu(imu_message(stamp, *reading))
        by_numbers.add_imu_reading(stamp, *reading)
        command = by_message.answer(_joint_state(stamp, q, v, by_message.joint_names))
        assert list(command.effort) == by_numbers.answer_state(stamp, q.copy(), v.copy())


def test_deck_motion_is_taken_only_while_the_controller_can_use_it():
    joint = {"setpoint_frame": "joint", "setpoint": [0.0, 0.3, 0.2]}
    listening = {name: _core(name, **joint).listens_to_deck_motion for name in CONTROLLER_NAMES}
    assert listening == {
        "pd": False,
        "rlc": False,
        "adaptive_rlc": True,
        "ship_ff": True,
        "gravity_hold": True,
    }
    assert not _core("ship_ff", feedforward=False, **joint).listens_to_deck_motion  # level-deck gravity only
    assert _core("pd", setpoint_frame="world", setpoint=[2.0, 0.0, 2.5]).listens_to_deck_motion

    pd = _core("pd", **joint)
    tilted = deck_sample(orientation_rpy=[0.2, -0.1, 0.0])
    q, v = np.array([0.0, 0.3, 0.2]), np.zeros(3)
    pd.add_deck_sample(0, tilted)  # dropped: pd holding a joint setpoint does not use it
    pd.answer_state(0, q, v)
    safe = pd.answer_state(PERIOD_NS, np.array([np.nan, 0.3, 0.2]), v)
    # Documented: without deck motion the safe command holds gravity on the level deck.
    assert np.allclose(safe, gravity_torque(pd.arm, q), rtol=1e-12)
    assert not np.allclose(safe, gravity_torque(pd.arm, q, deck_at_rest(tilted.orientation_rpy)), rtol=1e-3)

    world = PointStamped()
    world.header.frame_id = "world"
    world.point.x, world.point.y, world.point.z = pd.arm.tip_position(q + 0.05, tilted)
    pd.offer_point_setpoint(world)  # pending until a deck pose comes
    assert pd.listens_to_deck_motion
    pd.add_deck_sample(2 * PERIOD_NS, tilted)
    pd.answer_state(2 * PERIOD_NS, q, v)
    assert pd.resolver.setpoint.frame == "world" and np.allclose(pd.law.target, q + 0.05, atol=1e-5)
    pd.offer_joint_setpoint(JointState(name=pd.joint_names, position=q.tolist()))
    assert not pd.listens_to_deck_motion and pd.ships.at_or_before(3 * PERIOD_NS) is None  # forgotten


def test_a_world_start_setpoint_of_the_wrong_form_is_refused_at_start():
    for numbers, shown in (([1.0], "got [1.0]"), ([1.0, 2.0, 3.0, 4.0], "got [1.0, 2.0, 3.0, 4.0]")):
        with pytest.raises(
            ConfigurationError,
            match=re.escape(f"parameter 'setpoint': a world setpoint needs 3 finite numbers, {shown}"),
        ):
            _core("pd", setpoint_frame="world", setpoint=numbers)


def test_a_world_start_setpoint_out_of_reach_is_refused_at_the_first_deck_pose():
    # No reach bound at start (the mount's place is the sea state's): refused, reported,
    # and nothing is held but the measured position.
    reports = []
    core = ControllerCore(
        "pd",
        resolve(controller_parameters("pd"), {"setpoint_frame": "world", "setpoint": [500.0, 0.0, 0.0]}),
        report=lambda level, text, stamp: reports.append((level, text)),
    )
    core.on_confirmed("pd")
    core.add_deck_sample(0, deck_sample())
    core.answer_state(0, np.array([0.0, 0.3, 0.2]), np.zeros(3))
    assert core.resolver.setpoint is None
    assert any(
        level == DiagnosticStatus.WARN
        and "world [500.0, 0.0, 0.0] refused" in text
        and "out of reach" in text
        for level, text in reports
    )

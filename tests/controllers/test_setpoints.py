"""Setpoints: joint targets, tip targets in `deck` and `world` by inverse
kinematics, refusals that keep the previous target, the setpoint messages."""

import numpy as np
import pytest
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import JointState

from arm_dynamics_pkg import load_arm
from controllers_pkg.arm_terms import LEVEL_DECK
from controllers_pkg.controller_messages import joint_setpoint, point_setpoint
from controllers_pkg.setpoints import TOLERANCE, Setpoint, SetpointRefused, SetpointResolver
from ship_motion_pkg import deck_motion

Q = np.array([0.1, 0.3, 0.2])


@pytest.fixture(scope="module")
def arm():
    return load_arm({})


@pytest.fixture(scope="module")
def deck():
    motion = deck_motion({"sea_state": 5, "seed": 4}, np.arange(0.0, 10.0, 0.01))
    return [motion.sample(i) for i in range(len(motion.t))]


def test_a_deck_tip_target_is_solved_inside_the_limits_nearest_the_present_joints(arm):
    resolver = SetpointResolver(arm)
    for q_true in (Q, np.array([-1.0, -0.5, 0.9]), np.array([2.0, 0.6, -1.0])):
        point = arm.tip_position(q_true, LEVEL_DECK)  # level deck at the origin: world = deck
        target = resolver.request(Setpoint("deck", point), q_true + 0.05)
        assert np.linalg.norm(arm.tip_position(target, LEVEL_DECK) - point) <= TOLERANCE
        assert np.all(target >= arm.lower_limits) and np.all(target <= arm.upper_limits)
        assert np.allclose(target, q_true, atol=1e-4)  # the branch of the present joints, not another one
        assert np.array_equal(resolver.joint_target()[0], target)  # a deck target does not move


def test_unreachable_or_out_of_limit_targets_are_refused_and_the_previous_one_kept(arm):
    resolver = SetpointResolver(arm)
    kept = resolver.request(Setpoint("deck", arm.tip_position(Q, LEVEL_DECK)), Q)
    refusals = [
        (Setpoint("deck", [4.0, 0.0, 1.0]), "out of reach within the joint limits: the closest tip is"),
        (
            Setpoint("joint", [0.0, 1.2, 0.0]),
            "joint 'shoulder' target 1.2 rad outside its limits [-1.4, 0.8]",
        ),
        (Setpoint("joint", [0.0, 0.1]), "a joint setpoint needs 3 finite numbers"),
        (Setpoint("deck", [np.nan, 0.0, 1.0]), "a deck setpoint needs 3 finite numbers"),
        (Setpoint("base", [0.0, 0.0, 1.0]), "frame 'base' is not one of joint, deck, world"),
        (Setpoint("world", [0.5, 0.0, 2.0]), "needs the deck pose"),
    ]
    for setpoint, message in refusals:
        with pytest.raises(SetpointRefused, match=message.replace("[", r"\[").replace("]", r"\]")):
            resolver.request(setpoint, Q, None)
        assert resolver.setpoint.frame == "deck" and np.array_equal(resolver.joint_target()[0], kept)


def test_a_target_the_law_cannot_take_is_refused_too(arm):
    resolver = SetpointResolver(arm)

    def refuse(target, rate):
        raise ValueError("gain margin 8 dB < the required 10 dB")

    with pytest.raises(SetpointRefused, match="gain margin"):
        resolver.request(Setpoint("joint", Q), Q, accept=refuse)
    assert resolver.setpoint is None and resolver.joint_target() is None


def test_a_world_target_is_resolved_every_step_from_the_deck_pose_with_its_rate(arm, deck):
    resolver = SetpointResolver(arm)
    point = arm.tip_position(Q, deck[0])
    resolver.request(Setpoint("world", point), Q, deck[0])
    targets, rates = zip(*(resolver.joint_target(sample) for sample in deck[1:400]))
    for sample, target in zip(deck[1:400:37], targets[::37]):
        assert np.linalg.norm(arm.tip_position(target, sample) - point) <= TOLERANCE
    # The rate is J^-1 of the tip point's motion relative to the deck: compare with central
    # differences of the solutions (0.01 s apart; error ~ (w dt)^2 / 6 relative, 1e-4 here).
    targets, rates = np.array(targets), np.array(rates)
    differences = (targets[2:] - targets[:-2]) / 0.02
    scale = np.max(np.abs(rates))
    assert scale > 1e-3  # the deck does move the target
    assert np.max(np.abs(differences - rates[1:-1])) < 1e-3 * scale + 2 * TOLERANCE / 0.02


def test_setpoint_messages(arm):
    point = PointStamped()
    point.header.frame_id = "world"
    point.point.x, point.point.y, point.point.z = 1.0, 2.0, 3.0
    assert point_setpoint(point).frame == "world" and list(point_setpoint(point).value) == [1.0, 2.0, 3.0]
    joints = JointState(name=["elbow", "slew", "shoulder"], position=[0.3, 0.1, 0.2])
    assert joint_setpoint(joints, arm.joint_names).value == [0.1, 0.2, 0.3]
    assert joint_setpoint(JointState(position=[0.1, 0.2, 0.3]), arm.joint_names).value == [0.1, 0.2, 0.3]
    with pytest.raises(SetpointRefused, match="one position for each of slew, shoulder, elbow"):
        joint_setpoint(JointState(name=["slew", "wrist", "elbow"], position=[0.0, 0.0, 0.0]), arm.joint_names)

"""The controller node's pure plumbing: the stamp-keyed deck buffer, odom/accel pairing,
/joint_states in the arm's joint order, the command message."""

import pytest
from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState

from controllers_pkg.controller_messages import joint_state_values, torque_message
from controllers_pkg.deck_history import DeckSampleHistory
from ship_motion_pkg.deck_pairs import OdomAccelPairs

JOINTS = ["slew", "shoulder", "elbow"]


def test_the_buffer_answers_with_the_sample_at_or_before_a_stamp_never_a_later_one():
    buffer = DeckSampleHistory()
    for stamp in (30, 10, 20, 40):  # out of order: a late message
        buffer.add(stamp, f"sample {stamp}")
    assert buffer.at_or_before(5) is None
    assert buffer.at_or_before(20) == (20, "sample 20")
    assert buffer.at_or_before(29) == (20, "sample 20")
    assert buffer.at_or_before(35) == (30, "sample 30")
    assert buffer.at_or_before(25) is None  # older ones were dropped: states come in stamp order
    assert buffer.at_or_before(100) == (40, "sample 40")


def test_odom_and_accel_are_paired_by_stamp_in_either_order():
    pairs = OdomAccelPairs(keep=2)
    assert pairs.add("odom", 1, "o1") is None
    assert pairs.add("accel", 2, "a2") is None
    assert pairs.add("accel", 1, "a1") == ("o1", "a1")
    assert pairs.add("odom", 2, "o2") == ("o2", "a2")
    for stamp in (3, 4, 5):  # accel for 3 never comes: bounded
        pairs.add("odom", stamp, f"o{stamp}")
    assert pairs.add("accel", 3, "a3") is None and pairs.add("accel", 5, "a5") == ("o5", "a5")


def test_joint_states_are_taken_in_the_arm_order_and_refused_when_they_do_not_fit():
    message = JointState(
        name=["elbow", "slew", "shoulder"], position=[3.0, 1.0, 2.0], velocity=[0.3, 0.1, 0.2]
    )
    assert joint_state_values(message, JOINTS) == ([1.0, 2.0, 3.0], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="not the arm's joints"):
        joint_state_values(
            JointState(name=["slew", "wrist", "elbow"], position=[0.0] * 3, velocity=[0.0] * 3), JOINTS
        )
    with pytest.raises(ValueError, match="2 velocities for 3 joints"):
        joint_state_values(JointState(name=JOINTS, position=[0.0] * 3, velocity=[0.0] * 2), JOINTS)


def test_the_command_carries_the_answered_stamp_names_and_efforts():
    stamp = Time(sec=12, nanosec=340000000)
    message = torque_message(stamp, JOINTS, [1.5, -2.0, 3.25])
    assert (
        message.header.stamp == stamp
        and list(message.name) == JOINTS
        and list(message.effort) == [1.5, -2.0, 3.25]
    )

"""The simulator's outgoing messages: tip poses as the rotation they carry, and built
once per published state without the process growing."""

import os

import numpy as np
import pinocchio
from shipsim_common.parameter_spec import resolve

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulation import ArmSimulation
from arm_dynamics_pkg.simulator_messages import tip_pose_messages
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS


def _simulation():
    params = resolve(SIMULATOR_PARAMETERS, {})
    simulation = ArmSimulation(load_arm(params), params)
    simulation.deck.add(0, deck_sample(orientation_rpy=(0.1, -0.05, 0.3)))
    simulation.q = np.array([0.4, 0.3, -0.2])
    return simulation


def _rotation(orientation):
    quaternion = pinocchio.Quaternion(orientation.w, orientation.x, orientation.y, orientation.z)
    return quaternion.toRotationMatrix()


def _resident_bytes():
    with open(f"/proc/{os.getpid()}/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_the_tip_poses_carry_the_tips_rotation_in_deck_and_world():
    simulation = _simulation()
    (_, relative_rotation), (_, rotation) = simulation.tip_poses()
    tip, tip_world = tip_pose_messages(simulation)
    # A quaternion from a matrix is exact to rounding: 1e-12 on entries of order one.
    np.testing.assert_allclose(_rotation(tip.pose.orientation), relative_rotation, atol=1e-12)
    np.testing.assert_allclose(_rotation(tip_world.pose.orientation), rotation, atol=1e-12)
    assert not np.allclose(rotation, relative_rotation)  # the deck's tilt is in the world one


def test_building_the_tip_poses_of_many_states_does_not_grow_the_process():
    """Two quaternions per published state: a leak of ~80 B each (eigenpy's copy of a
    row-major matrix) grew the simulator 0.5 MB a minute at 50 Hz, 6 MB over this loop;
    the allowance of 1 MB is the allocator's slack, far below it."""
    simulation = _simulation()
    tip_pose_messages(simulation)
    before = _resident_bytes()
    for _ in range(40_000):
        tip_pose_messages(simulation)
    grown = _resident_bytes() - before
    assert grown < 1_000_000, f"the process grew {grown / 1e6:.1f} MB over 40 000 states"

"""Exact Pinocchio dynamics of a URDF arm on a moving deck; the simulator node."""

from arm_dynamics_pkg.arm import Arm, load_arm

__all__ = ["Arm", "load_arm"]

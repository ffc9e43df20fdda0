"""Hydraulic actuation of the joints: servo valve, asymmetric cylinder, linkage, force
loop, and the coupled arm + hydraulics step (docs/hydraulics.md)."""

from arm_dynamics_pkg.hydraulics.actuator import (
    ACTUATOR_KINDS,
    HYDRAULIC_PARAMETERS,
    HydraulicActuator,
    actuator_kinds,
    build_actuator,
    check_linkage,
)
from arm_dynamics_pkg.hydraulics.coupled import HydraulicArm, largest_stable_step, rk4_amplification
from arm_dynamics_pkg.hydraulics.cylinder import Cylinder
from arm_dynamics_pkg.hydraulics.force_loop import ForceLoop, bandwidth_gain
from arm_dynamics_pkg.hydraulics.linkage import PinnedLinkage, RackLinkage
from arm_dynamics_pkg.hydraulics.servo_valve import ServoValve, signed_root

__all__ = [
    "ACTUATOR_KINDS",
    "HYDRAULIC_PARAMETERS",
    "Cylinder",
    "ForceLoop",
    "HydraulicActuator",
    "HydraulicArm",
    "PinnedLinkage",
    "RackLinkage",
    "ServoValve",
    "actuator_kinds",
    "bandwidth_gain",
    "build_actuator",
    "check_linkage",
    "largest_stable_step",
    "rk4_amplification",
    "signed_root",
]

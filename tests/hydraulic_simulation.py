"""An ArmSimulation with every joint hydraulic, shoulder and elbow off zero (tests)."""

from shipsim_common.parameter_spec import resolve

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulation import ArmSimulation
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS


def hydraulic_simulation(**overrides):
    """The packaged arm, every joint hydraulic, PD the controller; `overrides`: more simulator parameters."""
    params = resolve(
        SIMULATOR_PARAMETERS,
        {
            "actuator": "hydraulic",
            "initial_positions": "shoulder=0.3, elbow=0.2",
            "controllers": "pd",
            **overrides,
        },
    )
    return ArmSimulation(load_arm(params), params)

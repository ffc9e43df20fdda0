"""`load_arm(params) -> Arm`: the public Python API of the arm on the moving deck.

`deck` arguments are one sample of the DeckMotion fields (world frame, shape (3,) each:
position, orientation_rpy with R = Rz(yaw) Ry(pitch) Rx(roll), linear_velocity,
angular_velocity = omega in world, linear_acceleration, angular_acceleration = d omega/dt).
A tip wrench is (force, moment) in world axes at the tip point (paper Eq. 15).
"""

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from ship_motion_pkg.deck_motion import DeckSample

from arm_dynamics_pkg.joint_friction import JointFriction
from arm_dynamics_pkg.moving_base_dynamics import BaseMotion, MovingBaseDynamics, base_motion
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS, joint_values
from arm_dynamics_pkg.urdf_models import arm_urdf
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve

# (force, moment) [N, N·m] in world axes at the tip point.
TipWrench = tuple[ArrayLike, ArrayLike]
Vector = NDArray[np.float64]


class Arm:
    """A serial arm bolted to the deck: exact Eq. (20)-(21) dynamics, kinematics and limits.

    Attributes: joint_names, dof, urdf (text as loaded, payload included), gravity (g),
    tip_link, lower/upper position limits, velocity_limits, effort_limits (the URDF's, each
    required: urdf_models.serial_chain), friction (JointFriction), dynamics
    (MovingBaseDynamics: M_rr, bias, Jacobian).
    """

    def __init__(
        self,
        urdf: str,
        tip_link: str,
        gravity: float,
        viscous_friction: Mapping[str, float] | None = None,
        coulomb_friction: Mapping[str, float] | None = None,
        coulomb_velocity: float = 1e-3,
    ) -> None:
        self.urdf = urdf
        self.tip_link = tip_link
        self.gravity = float(gravity)
        try:
            self.dynamics = MovingBaseDynamics(urdf, tip_link, self.gravity)
        except (RuntimeError, ValueError) as error:
            raise ConfigurationError(
                f"URDF rejected by Pinocchio: {str(error).strip().splitlines()[0]}"
            ) from None
        self.joint_names = self.dynamics.joint_names
        self.dof = self.dynamics.dof
        model = self.dynamics.fixed
        self.lower_limits = np.array(model.lowerPositionLimit, dtype=float)
        self.upper_limits = np.array(model.upperPositionLimit, dtype=float)
        self.velocity_limits = np.array(model.velocityLimit, dtype=float)
        self.effort_limits = np.array(model.effortLimit, dtype=float)
        viscous, coulomb = viscous_friction or {}, coulomb_friction or {}
        self.friction = JointFriction(
            [viscous.get(j, 0.0) for j in self.joint_names],
            [coulomb.get(j, 0.0) for j in self.joint_names],
            coulomb_velocity,
        )
        self._check_mass()

    def _check_mass(self):
        try:
            np.linalg.cholesky(
                self.mass_matrix(np.clip(np.zeros(self.dof), self.lower_limits, self.upper_limits))
            )
        except np.linalg.LinAlgError:
            raise ConfigurationError(
                "the arm's mass matrix is singular: some joint moves no mass or inertia "
                "(check the URDF inertials, payload_mass and payload_inertia)"
            ) from None

    def joint_accelerations(
        self, q: Vector, v: Vector, tau: ArrayLike, base: BaseMotion, tip_wrench: TipWrench | None = None
    ) -> Vector:
        """Eq. (21) for a precomputed `BaseMotion` (the hot path of the integrators)."""
        force = tau if isinstance(tau, np.ndarray) else np.asarray(tau, dtype=float)
        if self.friction.active:
            force = force + self.friction.torque(np.asarray(v, dtype=float))
        if tip_wrench is not None:
            force = force + self.dynamics.tip_generalized_force(q, base, *tip_wrench)
        return self.dynamics.joint_accelerations(q, v, force, base)

    def forward_dynamics(
        self,
        q: ArrayLike,
        v: ArrayLike,
        tau: ArrayLike,
        deck: DeckSample,
        tip_wrench: TipWrench | None = None,
    ) -> Vector:
        """q'' (Eq. 21) for joint torques `tau` at state (q, v) on the deck sample `deck`."""
        return self.joint_accelerations(
            np.asarray(q, dtype=float), np.asarray(v, dtype=float), tau, base_motion(deck), tip_wrench
        )

    def mass_matrix(self, q: ArrayLike) -> Vector:
        """M_rr(q) of Eq. (20), n x n; the deck's pose does not enter."""
        return self.dynamics.mass_matrix(np.asarray(q, dtype=float))

    def bias(self, q: ArrayLike, v: ArrayLike, deck: DeckSample) -> Vector:
        """M_rs q''_s + NLT_r of Eq. (20) (without friction) on the deck sample `deck`."""
        return self.dynamics.bias(np.asarray(q, dtype=float), np.asarray(v, dtype=float), base_motion(deck))

    def tip_jacobian(self, q: ArrayLike, deck: DeckSample) -> Vector:
        """6 x n: [tip point linear velocity; angular velocity] per joint rate, world axes."""
        return self.dynamics.tip_jacobian(np.asarray(q, dtype=float), base_motion(deck))

    def tip_position(self, q: ArrayLike, deck: DeckSample) -> Vector:
        """Position of the tip point in world."""
        return self.dynamics.tip_placement(np.asarray(q, dtype=float), base_motion(deck))[0]


def _friction(params, name, joints):
    table = joint_values(name, params[name], joints)
    negative = [j for j, value in table.items() if value < 0]
    if negative:
        raise ParameterError(name, f"joint {negative[0]!r} has a negative coefficient; allowed: >= 0")
    return table


def load_arm(params: Mapping[str, Any] | None = None) -> Arm:
    """The `Arm` described by simulator parameters `params` (names as the node's; defaults apply).

    Raises ParameterError for a value outside its range and ConfigurationError for a
    missing or invalid URDF, a non-serial arm or an unknown joint name.
    """
    resolved = resolve(SIMULATOR_PARAMETERS, params)
    urdf, joints, tip = arm_urdf(resolved)
    arm = Arm(
        urdf,
        tip,
        resolved["gravity"],
        _friction(resolved, "viscous_friction", joints),
        _friction(resolved, "coulomb_friction", joints),
        resolved["coulomb_velocity"],
    )
    if arm.joint_names != joints:
        raise ConfigurationError(f"URDF joint order {arm.joint_names} differs from its chain {joints}")
    return arm

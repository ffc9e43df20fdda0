"""/arm/setpoint resolved into the joint target a control law holds.

More in docs/controllers.md (controllers_pkg.setpoints).
"""

import math
from dataclasses import dataclass

import numpy as np

from arm_dynamics_pkg.moving_base_dynamics import base_motion

from controllers_pkg.arm_terms import deck_tip_jacobian, deck_tip_position
from controllers_pkg.finite import all_finite

FRAMES = ("joint", "deck", "world")
TOLERANCE = 1e-6  # [m]: far below any tip error of interest (≥ 0.1 mm), reached in a few steps
_DAMPING = 1e-4  # [m] Levenberg–Marquardt damping: only matters near a singular Jacobian
_ITERATIONS = 100


class SetpointRefused(ValueError):
    """The setpoint cannot be held; the message says why."""


@dataclass(frozen=True)
class Setpoint:
    frame: str  # one of FRAMES
    value: np.ndarray  # joint positions [rad] or a tip point [m]


class SetpointResolver:
    """The setpoint in force and its joint target for an Arm."""

    def __init__(self, arm):
        self.arm = arm
        self.lower = np.asarray(arm.lower_limits, dtype=float)
        self.upper = np.asarray(arm.upper_limits, dtype=float)
        self.setpoint = None
        self.problem = None
        self._target = None
        self._velocity = np.zeros(len(arm.joint_names))

    def request(self, setpoint, q_now, ship=None, accept=None):
        """Take `setpoint`, or refuse it with SetpointRefused; return the joint target.

        `accept(target, rate)`, when given, is called before the setpoint is taken; a
        ValueError from it (a law that cannot be designed there) refuses the setpoint too.
        """
        value = self.check_form(setpoint)
        q_now = np.clip(np.asarray(q_now, dtype=float), self.lower, self.upper)
        if setpoint.frame == "joint":
            self._check_limits(value)
            target, velocity = value.copy(), np.zeros(len(value))
        else:
            if setpoint.frame == "world" and ship is None:
                raise SetpointRefused(
                    "a world-frame setpoint needs the deck pose, and no deck sample has come "
                    "(with ship_source imu there is none: use odom_accel)"
                )
            target, velocity = self._solve_globally(setpoint.frame, value, q_now, ship)
        if accept is not None:
            try:
                accept(target, velocity)
            except ValueError as error:
                raise SetpointRefused(str(error)) from None
        self.setpoint, self.problem = Setpoint(setpoint.frame, value), None
        self._target, self._velocity = target, velocity
        return target

    def check_form(self, setpoint):
        """The setpoint's numbers as an array; SetpointRefused unless its frame is one of
        FRAMES and it has as many finite numbers as that frame needs (joints or x, y, z)."""
        value = np.asarray(setpoint.value, dtype=float)
        if setpoint.frame not in FRAMES:
            raise SetpointRefused(f"frame '{setpoint.frame}' is not one of {', '.join(FRAMES)}")
        size = len(self.lower) if setpoint.frame == "joint" else 3
        if value.shape != (size,) or not all_finite(value):
            raise SetpointRefused(
                f"a {setpoint.frame} setpoint needs {size} finite numbers, got {value.tolist()}"
            )
        return value

    def joint_target(self, ship=None):
        """(joint target, joint target rate) for this control step; None before any setpoint."""
        if self.setpoint is None:
            return None
        if self.setpoint.frame == "world" and ship is not None and all_finite(ship.position):
            point, rate = self._deck_point_and_rate(self.setpoint.value, ship)
            solution, miss, jacobian = self._newton(point, self._target)
            if miss <= TOLERANCE:
                self._target, self.problem = solution, None
                self._velocity = self._joint_rate(jacobian, rate)
            else:
                self.problem = (
                    f"world setpoint {self.setpoint.value.tolist()} m out of reach from the present deck "
                    f"pose ({miss:.3g} m short): holding the last reachable joint target"
                )
        return self._target.copy(), self._velocity.copy()

    def _check_limits(self, q):
        for name, value, low, high in zip(self.arm.joint_names, q, self.lower, self.upper):
            if not low <= value <= high:
                raise SetpointRefused(
                    f"joint '{name}' target {value:.4g} rad outside its limits [{low:.4g}, {high:.4g}]"
                )

    @staticmethod
    def _deck_point_and_rate(point, ship):
        """The world point in deck coordinates and its rate as the deck moves."""
        rotation = base_motion(ship).rotation
        lever = point - np.asarray(ship.position, dtype=float)
        (wx, wy, wz), (lx, ly, lz) = ship.angular_velocity, lever
        swept = np.array([wy * lz - wz * ly, wz * lx - wx * lz, wx * ly - wy * lx])  # ω × lever
        return rotation.T @ lever, -rotation.T @ (swept + np.asarray(ship.linear_velocity, dtype=float))

    @staticmethod
    def _joint_rate(jacobian, tip_rate):
        """J⁺ ṗ (minimum-norm joint rate for a redundant arm, least squares for a deficient one)."""
        return (
            np.linalg.pinv(jacobian) @ tip_rate
            if jacobian.shape[0] != jacobian.shape[1]
            else np.linalg.solve(jacobian, tip_rate)
        )

    def _solve_globally(self, frame, value, q_now, ship):
        point, rate = (value, None) if frame == "deck" else self._deck_point_and_rate(value, ship)
        seeds = [q_now, 0.5 * (self.lower + self.upper)]
        # Fixed seeds at ¼ and ¾ of every joint's range: one per branch of a 3-DOF arm's solutions.
        for corner in range(2 ** len(self.lower)):
            fractions = np.array([0.25 if corner >> j & 1 else 0.75 for j in range(len(self.lower))])
            seeds.append(self.lower + fractions * (self.upper - self.lower))
        solutions = [self._newton(point, seed) for seed in seeds]
        reached = [(q, jacobian) for q, miss, jacobian in solutions if miss <= TOLERANCE]
        if not reached:
            closest = min(miss for _, miss, _ in solutions)
            raise SetpointRefused(
                f"tip target {value.tolist()} m in {frame} is out of reach within the joint limits: "
                f"the closest tip is {closest:.3g} m away"
            )
        best, jacobian = min(reached, key=lambda solution: float(np.linalg.norm(solution[0] - q_now)))
        return best, np.zeros(len(best)) if rate is None else self._joint_rate(jacobian, rate)

    def _newton(self, point, q):
        """Damped least squares from q toward tip = point (deck frame), inside the limits:
        (q, miss [m], the 3 × n tip Jacobian at q)."""
        q = np.clip(np.array(q, dtype=float), self.lower, self.upper)
        jacobian = deck_tip_jacobian(self.arm, q)
        for _ in range(_ITERATIONS):
            residual = point - deck_tip_position(self.arm, q)
            miss = math.sqrt(float(residual @ residual))
            if miss <= TOLERANCE:
                break
            step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + _DAMPING**2 * np.eye(3), residual)
            q = np.clip(q + step, self.lower, self.upper)
            jacobian = deck_tip_jacobian(self.arm, q)
        return q, miss, jacobian

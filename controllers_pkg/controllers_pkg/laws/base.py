"""What every control law promises: `ControlLaw`, whose docstring is the contract the
nodes and the in-process runner rely on, and the checks of a law's inputs."""

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from arm_dynamics_pkg.arm import Arm
from numpy.typing import ArrayLike, NDArray
from ship_motion_pkg.deck_motion import DeckSample
from shipsim_common.float_lists import all_finite_floats, floats

from controllers_pkg.finite import all_finite
from controllers_pkg.safe_hold import SafeHold

DECK_FIELDS = (
    "position",
    "orientation_rpy",
    "linear_velocity",
    "angular_velocity",
    "linear_acceleration",
    "angular_acceleration",
)


def non_finite_input(t, q, v, ship):
    """Why the inputs cannot be used (a short phrase), or None when they are all finite."""
    if not math.isfinite(t):
        return "non-finite time"
    for label, value in (("joint position", q), ("joint velocity", v)):
        if not all_finite(value):
            return f"non-finite {label}"
    if ship is not None:
        for field in DECK_FIELDS:
            if not all_finite(getattr(ship, field)):
                return f"non-finite deck {field.replace('_', ' ')}"
    return None


def _deck_finite(ship):
    return all_finite_floats(*(floats(getattr(ship, field)) for field in DECK_FIELDS))


class ControlLaw:
    """Base of the laws; a subclass implements `_reset(t, q, v)` and `_command(t, q, v, ship)`.

    - `set_target(joint_target, joint_velocity=None)`: the joint target [rad] (and its rate,
      for a target that moves with the deck); ValueError, target unchanged, when refused.
    - `start(t, q, v)`: the law becomes active at the measured state. Its dynamic state is
      reset so its first command is a function of the measured state only (bumpless: no
      integral wind-up, no derivative kick, no learned memory from a loop it did not close);
      without a setpoint (no `set_target` yet) it holds the position measured at start.
    - `update(t, q, v, ship)` -> τ [N·m] (float array): the command for the state at sim
      time t; `ship` a DeckSample-like object (world frame) or None. The same t again (a
      lockstep re-send) returns the same command without advancing the law; t earlier than
      the last (a simulator reset) restarts it. A non-finite input, or a non-finite result,
      gives the safe command (gravity hold) instead, with `last_fault` saying why;
      `last_fault` is None after a normal update. The law's state does not advance on a
      faulted input. `torques(t, q, v, ship)` is the same update with τ as a list of
      floats (the controller core's hot path: no array is built for a 3-vector).
    - `needs_ship`: the law's normal command uses the deck sample (the controller listens to
      the deck motion for it, see controller_core).

    Subclasses compute on lists of floats (shipsim_common.float_lists): `_command` gets q and v as lists
    and may return a list or an array.
    """

    name: str | None = None
    needs_ship = False  # True when the law's normal command uses the deck sample (class doc)

    def __init__(self, arm: Arm, params: Mapping[str, Any]) -> None:
        self.arm = arm
        self.params = params
        self.joint_count = len(arm.joint_names)
        self.target: NDArray[np.float64] | None = None
        self._holding_start_position = True
        self.target_velocity = np.zeros(self.joint_count)
        self._target_floats: list[float] | None = None
        self._target_velocity_floats: list[float] | None = None  # the same, as lists (hot path)
        self.last_fault: str | None = None
        self._safe = SafeHold(arm, params["hold_damping"])
        self._started = False
        self._last_time: float | None = None
        self._last_command: list[float] = []  # read only once _last_time is set
        self._start_problem: str | None = None

    def set_target(self, joint_target: ArrayLike, joint_velocity: ArrayLike | None = None) -> None:
        target = np.array(joint_target, dtype=float)
        velocity = (
            np.zeros(self.joint_count) if joint_velocity is None else np.array(joint_velocity, dtype=float)
        )
        for label, value in (("joint target", target), ("joint target velocity", velocity)):
            if value.shape != (self.joint_count,) or not np.all(np.isfinite(value)):
                raise ValueError(f"{label} must be {self.joint_count} finite numbers, got {value.tolist()}")
        self._target_changed(target)
        self.target, self.target_velocity = target, velocity
        self._target_floats, self._target_velocity_floats = target.tolist(), velocity.tolist()
        self._holding_start_position = False

    def start(self, t: float, q: ArrayLike, v: ArrayLike) -> None:
        q, v = floats(q), floats(v)
        if not all_finite_floats(q, v):
            self._started = False  # the next finite update starts it
            return
        if self._holding_start_position:
            try:
                self.set_target(q)
            except ValueError as error:  # no design at this position: keep the previous target, if any
                self._start_problem = str(error)
            self._holding_start_position = True
        if self.target is None:
            return
        self._reset(t, q, v)
        self._started = True
        self._last_time = None

    def update(
        self, t: float, q: ArrayLike, v: ArrayLike, ship: DeckSample | None = None
    ) -> NDArray[np.float64]:
        return np.array(self.torques(t, q, v, ship))

    def torques(self, t: float, q: ArrayLike, v: ArrayLike, ship: DeckSample | None = None) -> list[float]:
        """`update` with the command as a new list of floats."""
        q, v = floats(q), floats(v)
        # One sum tells all-finite in the normal case; the detailed test names the culprit.
        if not (math.isfinite(t + sum(q) + sum(v)) and (ship is None or _deck_finite(ship))):
            fault = non_finite_input(t, q, v, ship)
            if fault is not None:
                return self._fault(fault, q, v, ship)
        if self._started and self._last_time is not None:
            if t == self._last_time:
                return list(self._last_command)
            if t < self._last_time:
                self._started = False
        if not self._started:
            self.start(t, q, v)
            if not self._started:
                return self._fault(f"no target ({self._start_problem})", q, v, ship)
        torque = self._command(t, q, v, ship)
        if type(torque) is not list:
            torque = floats(torque)
        if not all_finite_floats(torque):
            return self._fault("non-finite command", q, v, ship)
        self.last_fault = None
        self._safe.last_position = q
        self._last_time = t
        self._last_command = torque
        return list(torque)

    def safe_command(self, q: ArrayLike, v: ArrayLike, ship: DeckSample | None = None) -> NDArray[np.float64]:
        """The gravity hold for this state (what a fault falls back to)."""
        return self._safe.command(q, v, ship)

    def _fault(self, reason, q, v, ship):
        self.last_fault = f"{reason}: safe command (gravity hold)"
        return self._safe.command(q, v, ship).tolist()

    def _target_changed(self, target):
        """Hook: a new target is about to be taken (raise ValueError to refuse it)."""

    def _reset(self, t, q, v):
        raise NotImplementedError

    def _command(self, t, q, v, ship):
        raise NotImplementedError

"""6-DOF motion of the deck (the robot mount) in `world`, evaluated analytically.

The ship's reference point moves by surge, sway, heave along world x, y, z and turns
by roll, pitch, yaw (R = Rz·Ry·Rx); the mount sits at the lever arm r (ship axes) from
it, so p = p0 + R r, v = v0 + ω × R r, a = a0 + α × R r + ω × (ω × R r). Rates and
accelerations are the exact derivatives of the harmonic sum, and ω, α follow exactly
from roll, pitch, yaw and their derivatives (they are not the rpy rates).
"""

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Optional

import numpy as np
from numpy.typing import ArrayLike
from shipsim_common.parameter_spec import resolve

from shipsim_common.rotations import Attitude
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from ship_motion_pkg.ship_motion import ELEVATION, ship_motion


@dataclass(frozen=True)
class DeckSample:
    """The deck at one instant, each field (3,) in `world`: position [m], orientation_rpy
    [rad], linear_velocity [m/s], angular_velocity (ω of the deck) [rad/s],
    linear_acceleration [m/s²], angular_acceleration (dω/dt) [rad/s²]."""

    position: np.ndarray
    orientation_rpy: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray
    angular_acceleration: np.ndarray


SAMPLE_FIELDS = tuple(f.name for f in fields(DeckSample))


@dataclass(frozen=True)
class DeckMotion:
    """The deck at the times `t` (n,): the DeckSample fields, each (n, 3) in `world` (from
    DeckMotionModel, transposed views of (3, n) arrays), and the wave elevation at the
    ship reference point (n,) [m] when there is a wave. `attitude` is the Attitude of
    orientation_rpy, so whoever converts the motion shares its trigonometry: the one
    given when it is that of orientation_rpy, else computed."""

    t: np.ndarray
    position: np.ndarray
    orientation_rpy: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray
    angular_acceleration: np.ndarray
    wave_elevation: Optional[np.ndarray] = None
    attitude: Optional[Attitude] = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        # A stale attitude cannot come in (dataclasses.replace, say, would carry the old one over).
        rpy = np.asarray(self.orientation_rpy, dtype=float).T
        if self.attitude is None or not np.array_equal(self.attitude.rpy, rpy):
            object.__setattr__(self, "attitude", Attitude(rpy))

    def sample(self, i: int) -> DeckSample:
        """The DeckSample at index `i`."""
        return DeckSample(*(getattr(self, name)[i].copy() for name in SAMPLE_FIELDS))


def _cross(a, b):
    """a × b of component-major vectors (3, ...), written out (np.cross costs ~20 µs per call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class DeckMotionModel:
    """A ship motion (HarmonicSum of 6 DOF + wave elevation) seen at a mount offset."""

    def __init__(self, harmonics, mount_offset=(0.0, 0.0, 0.0)):
        self.harmonics = harmonics
        self.mount_offset = np.asarray(mount_offset, dtype=float)

    @classmethod
    def from_parameters(cls, params, response=None):
        """The model of the sea_state parameters `params` (validated against the table)."""
        values = resolve(SEA_STATE_PARAMETERS, params)
        return cls(ship_motion(values, response), values["mount_offset"])

    def _kinematics(self, x, xd, xdd):
        """The Attitude and the six DeckSample fields, component-major (3, *S), of the
        ship's DOFs x, their rates and accelerations, channel-major (channels, *S)."""
        attitude = Attitude(x[3:6])
        omega = attitude.angular_velocity(xd[3:6])
        alpha = attitude.angular_acceleration(xd[3:6], xdd[3:6])
        if self.mount_offset.any():
            arm = attitude.to_world(self.mount_offset)
            omega_arm = _cross(omega, arm)
            position = x[0:3] + arm
            velocity = xd[0:3] + omega_arm
            acceleration = xdd[0:3] + _cross(alpha, arm) + _cross(omega, omega_arm)
        else:  # the mount at the reference point (the paper's assumption): no lever arm terms
            position, velocity, acceleration = x[0:3], xd[0:3], xdd[0:3]
        return attitude, (position, attitude.rpy, velocity, omega, acceleration, alpha)

    def _motion(self, t, x, xd, xdd):
        attitude, sample = self._kinematics(x.T, xd.T, xdd.T)
        return DeckMotion(t, *(a.T for a in sample), wave_elevation=x[:, ELEVATION], attitude=attitude)

    def evaluate(self, t):
        """DeckMotion at the times `t` [s] (any finite 1-D array)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1 or not np.all(np.isfinite(t)):
            raise ValueError("t must be a finite 1-D array of times [s]")
        return self._motion(t.copy(), *self.harmonics.evaluate(t))

    def evaluate_grid(self, start, step, count):
        """DeckMotion at the `count` times start + k·step [s] (HarmonicSum.evaluate_grid:
        cheaper than `evaluate`, the same motion to a few ulp)."""
        t = float(start) + float(step) * np.arange(count)
        return self._motion(t, *self.harmonics.evaluate_grid(start, step, count))

    def sample_at(self, t):
        """(DeckSample, wave elevation) at the single time `t` [s]."""
        x, xd, xdd = self.harmonics.evaluate_one(t)
        return DeckSample(*self._kinematics(x, xd, xdd)[1]), float(x[ELEVATION])


def deck_motion(params: Mapping[str, Any], t: ArrayLike, response: Any = None) -> DeckMotion:
    """DeckMotion of the sea_state parameters `params` (node parameter names; missing ones
    take their defaults) at the times `t` [s]. A bad parameter raises ParameterError
    naming it and its allowed range. `response` replaces the ship response the
    parameters name (any object with `transfer(omega, heading, speed)`)."""
    return DeckMotionModel.from_parameters(params, response).evaluate(t)

"""A DeckSample estimated from what a motion reference unit on the deck reads (/ship/imu).

The IMU gives the deck's orientation q (deck in world), its angular rate ω_d and the
specific force f_d = Rᵀ(a − g_vec), both in deck axes (ship_motion_pkg.imu_model), so

    ω = R ω_d,   a = R f_d + g_vec  (g_vec = (0, 0, −g)),

and the angular acceleration is the derivative of ω through a critically damped
second-order filter of cutoff `rate_cutoff_hz` (its group delay 2/ω_c is the price of
not differentiating the gyro noise). Position and linear velocity are not measured and
are returned as zero: the arm's dynamics on the deck do not depend on them (only on the
deck's attitude, angular rate and accelerations), but a world-frame setpoint does, so
it is refused with this source. Noise and bias pass through into the estimate; latency
delays it; the ship_ff residual PD rejects what is left like any torque disturbance.
"""

import numpy as np
from shipsim_common.rotations import rotation_matrix, rpy_from_quaternion
from ship_motion_pkg.deck_motion import DeckSample

_ZERO = np.zeros(3)


def critically_damped_step(rate, derivative, start, end, cutoff, h):
    """The filter  r̈ = ω_c² (u − r) − 2 ω_c ṙ  advanced exactly over a step h [s] whose
    input u goes linearly from `start` to `end`: the new (r, ṙ) (arrays, per axis).

    Exact for a piecewise-linear input, so stable and accurate at any ω_c h (an explicit
    scheme is not: semi-implicit Euler diverges for ω_c h > 2(√2 − 1) on this filter).
    A ramp u = u0 + s τ is followed by r_p = u − 2 s / ω_c, ṙ_p = s; what is left,
    e = r − r_p, decays as the double root −ω_c gives: e(τ) = (e0 + (ė0 + ω_c e0) τ) e^{−ω_c τ}.
    """
    slope = (end - start) / h
    offset = rate - start + 2.0 * slope / cutoff  # e0
    offset_rate = derivative - slope  # ė0
    decay = np.exp(-cutoff * h)
    growth = offset_rate + cutoff * offset
    new_offset = (offset + growth * h) * decay
    new_offset_rate = (offset_rate - cutoff * growth * h) * decay
    return end - 2.0 * slope / cutoff + new_offset, slope + new_offset_rate


class ImuDeckEstimator:
    """Feed IMU readings in stamp order; each gives the DeckSample at its stamp."""

    def __init__(self, gravity, rate_cutoff_hz):
        self.gravity_vector = np.array([0.0, 0.0, -float(gravity)])
        self.cutoff = 2.0 * np.pi * rate_cutoff_hz
        self._time = None
        self._omega = None  # the previous reading's ω (world axes)
        self._rate = None  # filtered ω
        self._acceleration = np.zeros(3)  # filtered dω/dt

    def update(self, t, orientation, angular_velocity, specific_force):
        """DeckSample at time t [s] from a quaternion (x, y, z, w), ω_d [rad/s] and f_d [m/s²] in deck axes.

        A reading not after the previous one restarts the filter at it (ω held, dω/dt 0).
        Between readings ω is taken as linear (the least it can be without a model of the
        ship), which the filter follows exactly."""
        rpy = rpy_from_quaternion(np.asarray(orientation, dtype=float))
        rotation = rotation_matrix(rpy)
        omega = rotation @ np.asarray(angular_velocity, dtype=float)
        if self._time is None or t <= self._time:
            self._rate, self._acceleration = omega.copy(), np.zeros(3)
        else:
            self._rate, self._acceleration = critically_damped_step(
                self._rate, self._acceleration, self._omega, omega, self.cutoff, t - self._time
            )
        self._time, self._omega = t, omega
        acceleration = rotation @ np.asarray(specific_force, dtype=float) + self.gravity_vector
        return DeckSample(_ZERO, rpy, _ZERO, omega, acceleration, self._acceleration.copy())

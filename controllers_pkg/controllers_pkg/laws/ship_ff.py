"""ship_ff (beyond the paper): computed torque with the measured deck motion fed forward.

τ = h(q, v, deck) + M(q)·(a e + d ė + (a/T_i)∫e), h = M_rs q̈_s + NLT_r the bias torque of
Eq. (21) on the measured deck sample (Arm.bias): deck acceleration, gravity direction
from the deck attitude, Coriolis/centrifugal/Euler terms of the deck's rotation. Exact
feedforward leaves the residual loop ë = −a e − d ė per joint, a double integrator, so
a, d come from pd_design's closed form for it (same crossover and margins as pd). Where
the deck sample is only measured (an IMU: noise, bias, latency) the feedforward is off
by the measurement error, which the residual PD rejects like any torque disturbance.
Without a deck sample (or with feedforward off) h is gravity on the level deck. On
start the integral is cleared.
"""

import numpy as np

from controllers_pkg.arm_terms import LEVEL_DECK
from controllers_pkg.laws.base import ControlLaw
from controllers_pkg.pd_design import design_for_margins


class ShipFeedforwardLaw(ControlLaw):
    name = "ship_ff"

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.needs_ship = params["feedforward"]
        unit = np.eye(1)
        gains, self.margins = design_for_margins(
            unit,
            0.0 * unit,
            params["dt"],
            params["crossover_frequency"],
            params["phase_margin"],
            params["gain_margin"],
            params["integral_time"],
            delay_steps=params["command_delay_steps"],
        )
        self.rate_stiffness, self.rate_damping = gains.rate_stiffness, gains.rate_damping
        self.rate_integral = gains.integral[0, 0]
        self._integral = np.zeros(self.joint_count)

    def _reset(self, t, q, v):
        self._integral[:] = 0.0

    def _command(self, t, q, v, ship):
        deck = ship if ship is not None and self.params["feedforward"] else LEVEL_DECK
        mass = self.arm.mass_matrix(q)
        error = self.target - q
        if self._last_time is not None:
            self._integral += error * (t - self._last_time)
        residual = (
            self.rate_stiffness * error
            + self.rate_damping * (self.target_velocity - v)
            + self.rate_integral * self._integral
        )
        return self.arm.bias(q, v, deck) + mass @ residual

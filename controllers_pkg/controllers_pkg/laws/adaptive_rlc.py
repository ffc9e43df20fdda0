"""adaptive_rlc (beyond the paper): the RLC of `rlc` with a delay that follows the sea.

It estimates on line, from the measured deck motion, the period T and the periodicity ρ of the disturbance the deck puts on the joints
(disturbance_period): the signal is M(q*)⁻¹ [h(q*, 0, deck) − G(q*)], the joint
accelerations the deck motion alone would cause at the target. The delay is T, read
between samples (fractional delay), so learning follows a drifting period. Of what the
memory stores each period it keeps the fraction ρ (clipped to [0, 1]):

    w(t) = ρ · q * [ w(t − T) + b * e(t − T) ].

With ρ = 1 (regular waves) this is the RLC. With k_r = 1 (the default) and ρ < 1 it is
w(t) = −ρ·d(t − T), the best predictor of the disturbance from one period back: it
leaves 1 − ρ² of the PD's error variance, where the fixed RLC, which accumulates over
many periods, also feeds back what does not repeat (a sea state 5 disturbance through a
ship's response has ρ ≈ 0.6–0.8 at its period). The estimate keeps running while the
law is inactive: it depends on the sea only. Without a deck sample it keeps its last
period and periodicity.
"""

import numpy as np

from controllers_pkg.disturbance_period import DisturbancePeriodEstimator
from controllers_pkg.laws.rlc import RepetitiveLearningLaw


class AdaptiveRepetitiveLearningLaw(RepetitiveLearningLaw):
    """RLC whose delay and retention follow the on-line period and periodicity."""

    name = "adaptive_rlc"
    needs_ship = True

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.estimator = DisturbancePeriodEstimator(
            self.joint_count,
            params["dt"],
            params["delay_period"],
            params["period_min"],
            params["period_max"],
            params["period_averaging"],
        )
        self._inverse_mass = None

    def _longest_delay(self):
        return self.params["period_max"]

    def _target_changed(self, target):
        super()._target_changed(target)
        self._inverse_mass = np.linalg.inv(self.linearisation.mass)

    def _learning(self, t, ship):
        if ship is not None:
            design = self.linearisation
            disturbance = self.arm.bias(self.target, np.zeros(self.joint_count), ship) - design.gravity
            self.delay, periodicity = self.estimator.update(self._inverse_mass @ disturbance)
            self.retention = min(1.0, max(0.0, periodicity))
        return min(max(self.delay, self.memory.min_delay), self.memory.max_delay), self.retention

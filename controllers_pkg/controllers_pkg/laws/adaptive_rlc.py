"""adaptive_rlc (beyond the paper): the RLC of `rlc` with a delay that follows the sea.

More in docs/controllers.md (controllers_pkg.laws.adaptive_rlc).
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

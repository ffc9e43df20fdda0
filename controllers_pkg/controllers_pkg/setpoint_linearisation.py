"""The arm linearised at the joint target, and the PD designed on it (pd_design).

Redesigning costs about 0.1 s (every margin of the exact discrete loop is checked,
pd_design.design_for_margins), so the gains are kept while the target stays within
REDESIGN_DISTANCE of where they were designed (a target that swings with the deck, or
the position an inactive controller holds, keeps its gains); the gravity torque G(q*)
fed forward is recomputed for every target. So that the requested phase margin holds
anywhere within that distance, the design aims DRIFT_ALLOWANCE above it.
"""

import numpy as np

from controllers_pkg.arm_terms import gravity_stiffness, gravity_torque
from controllers_pkg.pd_design import design_for_margins

# 0.05 rad changes the 3-DOF arm's gravity stiffness by 5–15 %, which costs the worst
# joint up to 0.75° of phase margin (measured at three configurations,
# tests/controllers/test_pd_design.py); the allowance covers it.
REDESIGN_DISTANCE = 0.05  # [rad]
DRIFT_ALLOWANCE = 1.0  # [deg]


class SetpointLinearisation:
    """M(q*), K_g(q*), G(q*) and the PdGains with their DiscreteMargins (per joint, MIMO)."""

    def __init__(self, arm, params):
        self.arm = arm
        self.params = params
        self.design_point = None
        self.gains = self.margins = self.mimo_margins = self.mass = self.stiffness = None
        self.gravity = None
        self._refused = (None, None)  # (target, DesignError) of the last design that failed

    def design_for(self, target):
        """Take `target`; return True when the gains were redesigned. DesignError (a
        ValueError) leaves everything as it was; asked again for the same target it is
        raised again at once (finding what would work costs seconds, and a controller
        asks at every state until its target changes)."""
        redesign = self.design_point is None or np.max(np.abs(target - self.design_point)) > REDESIGN_DISTANCE
        if redesign:
            refused_target, refusal = self._refused
            if refused_target is not None and np.array_equal(refused_target, target):
                raise refusal
            mass = self.arm.mass_matrix(target)
            stiffness = gravity_stiffness(self.arm, target)
            try:
                gains, margins, mimo = self._design(mass, stiffness)
            except ValueError as error:
                self._refused = (np.array(target, dtype=float), error)
                raise
            self.design_point, self.mass, self.stiffness = target.copy(), mass, stiffness
            self.gains, self.margins, self.mimo_margins = gains, margins, mimo
        self.gravity = gravity_torque(self.arm, target)
        return redesign

    def _design(self, mass, stiffness):
        p = self.params
        return design_for_margins(
            mass,
            stiffness,
            p["dt"],
            p["crossover_frequency"],
            p["phase_margin"] + DRIFT_ALLOWANCE,
            p["gain_margin"],
            p["integral_time"],
            phase_margin_bound=p["phase_margin"],
            delay_steps=p["command_delay_steps"],
            with_mimo=True,
        )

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

    def design_for(self, target):
        """Take `target`; return True when the gains were redesigned. DesignError (a
        ValueError) leaves everything as it was."""
        redesign = self.design_point is None or np.max(np.abs(target - self.design_point)) > REDESIGN_DISTANCE
        if redesign:
            p = self.params
            mass = self.arm.mass_matrix(target)
            stiffness = gravity_stiffness(self.arm, target)
            gains, margins, mimo = design_for_margins(
                mass,
                stiffness,
                p["dt"],
                p["crossover_frequency"],
                p["phase_margin"] + DRIFT_ALLOWANCE,
                p["gain_margin"],
                p["integral_time"],
                phase_margin_bound=p["phase_margin"],
                with_mimo=True,
            )
            self.design_point, self.mass, self.stiffness = target.copy(), mass, stiffness
            self.gains, self.margins, self.mimo_margins = gains, margins, mimo
        self.gravity = gravity_torque(self.arm, target)
        return redesign

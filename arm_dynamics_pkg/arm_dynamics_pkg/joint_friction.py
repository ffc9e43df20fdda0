"""Optional joint friction: viscous b v plus Coulomb f_c tanh(v / v_c).

The Coulomb term is smoothed over the speed v_c so the right-hand side RK4 integrates
stays continuous; at |v| >> v_c it is the classical f_c sign(v).
"""

import numpy as np


class JointFriction:
    """Friction torques opposing the joint velocities; zero when every coefficient is zero."""

    def __init__(self, viscous, coulomb, coulomb_velocity):
        self.viscous = np.asarray(viscous, dtype=float)
        self.coulomb = np.asarray(coulomb, dtype=float)
        self.coulomb_velocity = float(coulomb_velocity)
        self.active = bool(np.any(self.viscous) or np.any(self.coulomb))

    def torque(self, v):
        """The friction torque acting on the joints (negative of the motion's sense)."""
        return -(self.viscous * v + self.coulomb * np.tanh(v / self.coulomb_velocity))

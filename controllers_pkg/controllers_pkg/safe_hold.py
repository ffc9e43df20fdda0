"""Gravity compensation plus damping: the gravity_hold law and every law's safe command.

τ = G(q) − M(q)·c·v with c = `hold_damping` [1/s], the simulator's hold policy; G is
taken on the deck at rest at the measured attitude when a finite deck sample is given
(the direction of gravity in the deck frame), else on the level deck. Only finite
inputs are used: without a finite q the last finite command is repeated (zero before
any), without a finite v the damping is left out.
"""
import numpy as np

from controllers_pkg.arm_terms import LEVEL_DECK, deck_at_rest, gravity_torque
from controllers_pkg.finite import all_finite


class SafeHold:
    def __init__(self, arm, damping_rate):
        self.arm = arm
        self.damping_rate = damping_rate
        self._last = np.zeros(len(arm.joint_names))

    def command(self, q, v, ship=None):
        """The hold torque [N·m] for the measured q, v and deck sample (any may be non-finite)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if q.shape != self._last.shape or not all_finite(q):
            return self._last.copy()
        rpy = None if ship is None else np.asarray(ship.orientation_rpy, dtype=float)
        deck = deck_at_rest(rpy) if rpy is not None and all_finite(rpy) else LEVEL_DECK
        torque = gravity_torque(self.arm, q, deck)
        if v.shape == q.shape and all_finite(v):
            mass = self.arm.mass_matrix(q)
            torque = torque - self.damping_rate * (mass @ v)
        self._last = torque
        return torque.copy()

"""Gravity compensation plus damping: the gravity_hold law and every law's safe command.

τ = G(q) − M(q)·c·v with c = `hold_damping` [1/s], the simulator's hold policy; G is
taken on the deck at rest at the measured attitude when the deck sample's attitude is
finite (the direction of gravity in the deck frame), else on the level deck. Only finite
inputs are used: without a finite q the arm is held where it was last measured
(`last_position`, a float sequence the law keeps up to date on every normal update;
zero torque before any), without a finite v (or with one whose damping overflows) the
damping is left out.
"""

import numpy as np

from controllers_pkg.arm_terms import LEVEL_DECK, deck_at_rest, gravity_torque
from controllers_pkg.finite import all_finite


class SafeHold:
    def __init__(self, arm, damping_rate):
        self.arm = arm
        self.damping_rate = damping_rate
        self.last_position = None

    def command(self, q, v, ship=None):
        """The hold torque [N·m] for the measured q, v and deck sample (any may be non-finite)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if q.shape == (len(self.arm.joint_names),) and all_finite(q):
            self.last_position = q.copy()
        elif self.last_position is None:
            return np.zeros(len(self.arm.joint_names))
        else:
            q = np.asarray(self.last_position, dtype=float)
        rpy = None if ship is None else np.asarray(ship.orientation_rpy, dtype=float)
        deck = deck_at_rest(rpy) if rpy is not None and all_finite(rpy) else LEVEL_DECK
        torque = gravity_torque(self.arm, q, deck)
        if v.shape == q.shape and all_finite(v):
            damped = torque - self.damping_rate * (self.arm.mass_matrix(q) @ v)
            if all_finite(damped):  # a finite v too large to damp (1e308) overflows: left out too
                torque = damped
        return torque if all_finite(torque) else np.zeros(len(self.arm.joint_names))

"""The arm's terms a control law needs, from the Arm's public API (arm_dynamics_pkg).

The bias torque h = M_rs q̈_s + NLT_r of Eq. (20)–(21) is `Arm.bias`: the gravity-
direction, Coriolis/centrifugal and deck-acceleration terms at the given state and deck
sample. The gravity torque G(q) is h for the deck at rest (level, or tilted to a given
attitude) and zero joint velocity; K_g = ∂G/∂q by central differences.
"""

import numpy as np
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from ship_motion_pkg.deck_motion import DeckSample

_ZERO = np.zeros(3)
# Central-difference step for K_g: G is smooth (trigonometric in q); 1e-6 rad balances
# truncation (~h²·|G'''| ≈ 1e-12·|G|) against round-off (~1e-16·|G|/h ≈ 1e-10·|G|).
_STIFFNESS_STEP = 1e-6


def deck_at_rest(orientation_rpy=_ZERO):
    """The deck frame at the world origin, not moving, at the attitude `orientation_rpy`."""
    return DeckSample(_ZERO, np.asarray(orientation_rpy, dtype=float), _ZERO, _ZERO, _ZERO, _ZERO)


LEVEL_DECK = deck_at_rest()
# The level deck's Pinocchio base state, computed once: Arm.tip_position(q, LEVEL_DECK)
# would convert the same sample on every call of the IK's inner loop.
_LEVEL_BASE = base_motion(LEVEL_DECK)


def deck_tip_position(arm, q):
    """The tip point in deck coordinates [m] (= Arm.tip_position on the level deck at the origin)."""
    return arm.dynamics.tip_placement(q, _LEVEL_BASE)[0]


def deck_tip_jacobian(arm, q):
    """3 × n: tip point velocity in deck axes per joint rate (Arm.tip_jacobian's linear rows)."""
    return arm.dynamics.tip_jacobian(q, _LEVEL_BASE)[:3]


def gravity_torque(arm, q, deck=LEVEL_DECK):
    """G(q) [N·m]: the torque that holds the arm still on `deck` at rest (default level)."""
    return arm.bias(q, np.zeros(len(q)), deck)


def gravity_stiffness(arm, q):
    """K_g = ∂G/∂q at q on the level deck [N·m/rad], symmetrised (it is a Hessian of the
    potential energy, so any asymmetry is difference error)."""
    q = np.asarray(q, dtype=float)
    columns = []
    for j in range(len(q)):
        step = np.zeros(len(q))
        step[j] = _STIFFNESS_STEP
        columns.append(
            (gravity_torque(arm, q + step) - gravity_torque(arm, q - step)) / (2 * _STIFFNESS_STEP)
        )
    stiffness = np.array(columns).T
    return 0.5 * (stiffness + stiffness.T)

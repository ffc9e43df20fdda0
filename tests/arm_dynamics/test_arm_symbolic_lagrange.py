"""The fast path (Pinocchio free-flyer RNEA + ABA solve, URDF) against an independent
derivation: the paper's Lagrange method in sympy on the DH chain of Appendix A
(arm_dynamics_pkg.symbolic_lagrange), the 3-DOF arm on the full 6-DOF deck motion.

The two share nothing but the numbers of the geometry: different kinematics source (DH
table vs URDF), different angular-velocity handling (Euler-angle rates vs body twist),
different algorithm (symbolic Eq. 18 vs recursive Newton-Euler). Tolerance 1e-9
relative to the largest component: both are exact up to rounding (observed ~1e-15).
The derivation takes ~10 s; it is done once for the module.
"""

import numpy as np
import pytest

from arm_deck_samples import deck_sample, random_deck
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.symbolic_lagrange import SymbolicLagrangeArm

pytestmark = pytest.mark.slow  # the symbolic derivation takes most of a minute

PAYLOAD_INERTIA = (2.1, 92.5, 40.0)


@pytest.fixture(scope="module")
def models():
    return (
        load_arm({"payload_mass": 226.8, "payload_inertia": list(PAYLOAD_INERTIA)}),
        SymbolicLagrangeArm(payload_mass=226.8, payload_inertia=PAYLOAD_INERTIA),
    )


def test_joint_accelerations_agree_over_random_states(models):
    arm, symbolic = models
    rng = np.random.default_rng(2024)
    for _ in range(100):
        deck = random_deck(rng)
        q, v, tau = rng.uniform(-1.5, 1.5, 3), rng.normal(size=3), rng.normal(size=3) * 4000
        wrench = (rng.normal(size=3) * 1000, rng.normal(size=3) * 300)
        expected = symbolic.forward_dynamics(q, v, tau, deck, wrench)
        actual = arm.forward_dynamics(q, v, tau, deck, wrench)
        assert np.max(np.abs(actual - expected)) <= 1e-9 * np.max(np.abs(expected)), (actual, expected)


def test_partitioned_terms_agree(models):
    """M_rr and M_rs q''_s + NLT_r (Eq. 20) separately, not only their combination."""
    arm, symbolic = models
    rng = np.random.default_rng(7)
    for _ in range(20):
        deck = random_deck(rng)
        q, v = rng.uniform(-1.5, 1.5, 3), rng.normal(size=3)
        mass, bias = symbolic.terms(q, v, deck)
        assert np.max(np.abs(arm.mass_matrix(q) - mass)) <= 1e-9 * np.max(np.abs(mass))
        assert np.max(np.abs(arm.dynamics.bias(q, v, base_motion(deck)) - bias)) <= 1e-9 * np.max(
            np.abs(bias)
        )


def test_deck_rotation_terms_are_exercised(models):
    """The random decks make the rotation terms matter (else agreement would prove little)."""
    arm, _ = models
    rng = np.random.default_rng(3)
    deck = random_deck(rng)
    q, v = rng.uniform(-1.5, 1.5, 3), rng.normal(size=3)
    still = deck_sample(
        position=deck.position,
        orientation_rpy=deck.orientation_rpy,
        linear_velocity=deck.linear_velocity,
        linear_acceleration=deck.linear_acceleration,
    )
    difference = arm.forward_dynamics(q, v, np.zeros(3), deck) - arm.forward_dynamics(
        q, v, np.zeros(3), still
    )
    assert np.max(np.abs(difference)) > 0.1

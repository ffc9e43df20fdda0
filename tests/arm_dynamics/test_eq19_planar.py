"""Paper Eq. (19): the 1-DOF planar system of Fig. 3 on a deck in surge, heave and pitch.

    (M L1^2 + I1z)(th1'' + thp'') + M L1 cos(thp + th1) ys'' - M L1 sin(thp + th1) xs''
        + M g L1 cos(thp + th1) = tau1

Mapping of the paper's plane to the contract's 3-D frames (see models/planar_1dof.urdf):
the plane is world x-z; x_s (surge) is world x, y_s (heave) is world z (up); the
joint turns about -y so th1 = q1; the paper's pitch thp turns x toward up, which is a
negative rotation about world y: thp = -pitch (and likewise its rates). Eq. (19) has no
velocity terms (the Coriolis terms of the pitching deck cancel for a link pivoting at
the deck origin), so random joint and deck velocities must leave it unchanged.
Tolerance 1e-9 relative (to |th1''| + g/L1): both sides are exact closed forms.
"""

import numpy as np

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm

L1 = 1.0  # models/planar_1dof.urdf


def eq19_joint_acceleration(
    theta1, tau, mass, inertia, g, surge_acc, heave_acc, pitch_paper, pitch_paper_acc
):
    phi = pitch_paper + theta1
    return (
        tau
        - mass * L1 * np.cos(phi) * heave_acc
        + mass * L1 * np.sin(phi) * surge_acc
        - mass * g * L1 * np.cos(phi)
    ) / (mass * L1**2 + inertia) - pitch_paper_acc


def test_eq19_over_random_states_and_all_three_base_motions():
    rng = np.random.default_rng(19)
    checked = 0
    for _ in range(10):
        mass, inertia = rng.uniform(1.0, 500.0), rng.uniform(0.0, 50.0)
        arm = load_arm({"model": "planar_1dof", "payload_mass": mass, "payload_inertia": [0.0, inertia, 0.0]})
        for _ in range(20):
            theta1, rate, tau = rng.uniform(-np.pi, np.pi), rng.normal() * 2, rng.normal() * 2000
            surge, heave, pitch = rng.normal(size=3) * [5, 3, 0.3]
            surge_v, heave_v, pitch_v = rng.normal(size=3) * [2, 2, 0.5]
            surge_a, heave_a, pitch_a = rng.normal(size=3) * [2, 4, 0.5]
            deck = deck_sample(
                position=[surge, 0, heave],
                orientation_rpy=[0, -pitch, 0],
                linear_velocity=[surge_v, 0, heave_v],
                angular_velocity=[0, -pitch_v, 0],
                linear_acceleration=[surge_a, 0, heave_a],
                angular_acceleration=[0, -pitch_a, 0],
            )
            actual = arm.forward_dynamics([theta1], [rate], [tau], deck)[0]
            expected = eq19_joint_acceleration(
                theta1, tau, mass, inertia, arm.gravity, surge_a, heave_a, pitch, pitch_a
            )
            assert abs(actual - expected) <= 1e-9 * (abs(expected) + arm.gravity / L1), (actual, expected)
            checked += 1
    assert checked == 200


def test_eq19_each_base_motion_alone_matters():
    """Guards the mapping: each of surge, heave and pitch acceleration changes th1'' as Eq. (19) says."""
    arm = load_arm({"model": "planar_1dof", "payload_mass": 10.0, "payload_inertia": [0.0, 1.0, 0.0]})
    theta1 = 0.4
    rest = arm.forward_dynamics([theta1], [0.0], [0.0], deck_sample())[0]
    for field, value, paper in (
        ("linear_acceleration", [1.0, 0, 0], dict(surge_acc=1.0)),
        ("linear_acceleration", [0, 0, 1.0], dict(heave_acc=1.0)),
        ("angular_acceleration", [0, -1.0, 0], dict(pitch_paper_acc=1.0)),
    ):
        moved = arm.forward_dynamics([theta1], [0.0], [0.0], deck_sample(**{field: value}))[0]
        still = dict(surge_acc=0.0, heave_acc=0.0, pitch_paper=0.0, pitch_paper_acc=0.0)
        change = eq19_joint_acceleration(
            theta1, 0.0, 10.0, 1.0, arm.gravity, **{**still, **paper}
        ) - eq19_joint_acceleration(theta1, 0.0, 10.0, 1.0, arm.gravity, **still)
        assert abs(change) > 0.1 and abs((moved - rest) - change) < 1e-12

"""Arm API and the moving-base dynamics against references that do not share its path.

References: Pinocchio's own fixed-base ABA (a different algorithm from the RNEA + ABA
solve of the moving-base path), the classical apparent-gravity result for a deck in
pure translation, finite differences of the tip kinematics for Eq. (15).
Tolerances: 1e-9 relative where both sides are exact (double rounding through a few
dozen operations stays near 1e-13); finite differences are good to about 1e-6.
"""

import numpy as np
import pinocchio
import pytest

from arm_deck_samples import deck_sample, random_deck
from shipsim_common.rotations import quaternion_from_rpy, rotation_matrix
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.urdf_models import packaged_model_urdf
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import ParameterError

EXACT = 1e-9


@pytest.fixture(scope="module")
def arm():
    return load_arm({"payload_inertia": [2.1, 92.5, 92.5]})


def _fixed_base_aba(arm, q, v, tau, gravity_in_deck):
    model = pinocchio.buildModelFromXML(arm.urdf)
    model.gravity = pinocchio.Motion(np.asarray(gravity_in_deck, dtype=float), np.zeros(3))
    return pinocchio.aba(model, model.createData(), q, v, tau)


def _close(actual, expected, scale):
    assert np.max(np.abs(actual - expected)) <= EXACT * max(np.max(np.abs(expected)), scale), (
        actual,
        expected,
    )


def test_stationary_deck_equals_fixed_base_forward_dynamics(arm):
    rng = np.random.default_rng(11)
    for _ in range(20):
        q, v, tau = rng.uniform(-1.2, 1.2, 3), rng.normal(size=3), rng.normal(size=3) * 3000
        level = deck_sample(position=rng.normal(size=3))
        _close(
            arm.forward_dynamics(q, v, tau, level), _fixed_base_aba(arm, q, v, tau, [0, 0, -arm.gravity]), 1.0
        )
        # A deck held still at a tilt sees gravity R^T g in its own axes.
        rpy = rng.uniform(-0.4, 0.4, 3)
        tilted = deck_sample(orientation_rpy=rpy)
        gravity_in_deck = rotation_matrix(rpy).T @ [0, 0, -arm.gravity]
        _close(arm.forward_dynamics(q, v, tau, tilted), _fixed_base_aba(arm, q, v, tau, gravity_in_deck), 1.0)


def test_deck_in_pure_translation_equals_gravity_minus_deck_acceleration(arm):
    rng = np.random.default_rng(12)
    for _ in range(20):
        q, v, tau = rng.uniform(-1.2, 1.2, 3), rng.normal(size=3), rng.normal(size=3) * 3000
        rpy, acceleration = rng.uniform(-0.4, 0.4, 3), rng.normal(size=3) * 4.0
        deck = deck_sample(
            position=rng.normal(size=3),
            orientation_rpy=rpy,
            linear_velocity=rng.normal(size=3) * 3,
            linear_acceleration=acceleration,
        )
        apparent = rotation_matrix(rpy).T @ (np.array([0, 0, -arm.gravity]) - acceleration)
        _close(arm.forward_dynamics(q, v, tau, deck), _fixed_base_aba(arm, q, v, tau, apparent), 1.0)


def test_rotating_deck_is_not_apparent_gravity(arm):
    """The exactness the model promises: deck rotation adds terms apparent gravity misses."""
    q, v, tau = np.array([0.3, -0.8, 0.5]), np.zeros(3), np.zeros(3)
    deck = deck_sample(
        orientation_rpy=[0.1, 0.05, 0], angular_velocity=[0.4, 0.2, 0.1], angular_acceleration=[0.3, 0.2, 0]
    )
    apparent = rotation_matrix([0.1, 0.05, 0]).T @ [0, 0, -arm.gravity]
    difference = arm.forward_dynamics(q, v, tau, deck) - _fixed_base_aba(arm, q, v, tau, apparent)
    assert np.max(np.abs(difference)) > 0.05


def test_base_motion_follows_the_contract_attitude():
    """The scalar fast conversion against shipsim_common.rotations (vectorised, independent)."""
    rng = np.random.default_rng(10)
    for _ in range(20):
        deck = random_deck(rng)
        base = base_motion(deck)
        rotation = rotation_matrix(deck.orientation_rpy)
        assert np.allclose(base.rotation, rotation, atol=1e-15)
        assert np.allclose(base.configuration[3:], quaternion_from_rpy(deck.orientation_rpy), atol=1e-15)
        assert np.allclose(
            base.twist,
            np.concatenate([rotation.T @ deck.linear_velocity, rotation.T @ deck.angular_velocity]),
            atol=1e-14,
        )


def test_mass_matrix_symmetric_positive_and_base_independent(arm):
    rng = np.random.default_rng(13)
    q = rng.uniform(-1, 1, 3)
    mass = arm.mass_matrix(q)
    assert np.array_equal(mass, mass.T)
    assert np.all(np.linalg.eigvalsh(mass) > 0)
    # M_rr from the moving-base path: the response to a unit torque with no bias (deck in free fall).
    free_fall = deck_sample(
        orientation_rpy=rng.uniform(-0.4, 0.4, 3), linear_acceleration=[0, 0, -arm.gravity]
    )
    columns = [arm.forward_dynamics(q, np.zeros(3), e, free_fall) for e in np.eye(3)]
    _close(np.linalg.inv(np.column_stack(columns)), mass, 1.0)


def test_tip_position_of_the_paper_geometry(arm):
    # URDF comment: boom vertical, forearm level: 1.5 - 0.25 m forward, 0.9 + 1.5 - 0.35 m up.
    offset = np.array([3.0, -1.0, 0.5])
    assert np.allclose(
        arm.tip_position(np.zeros(3), deck_sample(position=offset)), offset + [1.25, 0, 2.05], atol=1e-12
    )
    # yawing the deck by 90 deg turns the tip to port
    assert np.allclose(
        arm.tip_position(np.zeros(3), deck_sample(orientation_rpy=[0, 0, np.pi / 2])),
        [0, 1.25, 2.05],
        atol=1e-12,
    )


def test_tip_wrench_is_jacobian_transpose_of_finite_differences(arm):
    rng = np.random.default_rng(14)
    deck = random_deck(rng)
    q, v, tau = rng.uniform(-1, 1, 3), rng.normal(size=3), rng.normal(size=3) * 1000
    step = 1e-6
    jacobian = np.column_stack(
        [
            (arm.tip_position(q + step * e, deck) - arm.tip_position(q - step * e, deck)) / (2 * step)
            for e in np.eye(3)
        ]
    )
    force = rng.normal(size=3) * 2000
    with_force = arm.forward_dynamics(q, v, tau, deck, (force, np.zeros(3)))
    as_torque = arm.forward_dynamics(q, v, tau + jacobian.T @ force, deck)
    assert np.max(np.abs(with_force - as_torque)) < 1e-6 * np.max(np.abs(with_force))
    # A moment at the tip: the revolute joints' world axes are the angular Jacobian (slew about deck z).
    moment = np.array([0.0, 0.0, 500.0])
    deck_level = deck_sample()
    expected = arm.forward_dynamics(q, v, tau + np.array([500.0, 0.0, 0.0]), deck_level)
    assert np.allclose(
        arm.forward_dynamics(q, v, tau, deck_level, (np.zeros(3), moment)), expected, rtol=EXACT, atol=EXACT
    )
    assert np.allclose(arm.tip_jacobian(q, deck)[:3], jacobian, atol=1e-6)


def test_friction_opposes_motion():
    arm = load_arm({"viscous_friction": "shoulder=400", "coulomb_friction": "elbow=50"})
    plain = load_arm({})
    deck, q, v = deck_sample(), np.array([0.0, -0.5, 0.3]), np.array([0.0, 0.2, -0.5])
    expected_torque = np.array([0.0, -400 * 0.2, -50 * np.tanh(-0.5 / 1e-3)])
    _close(
        arm.forward_dynamics(q, v, np.zeros(3), deck),
        plain.forward_dynamics(q, v, expected_torque, deck),
        1.0,
    )


def test_arm_api_attributes():
    arm = load_arm({"payload_mass": 100.0, "gravity": 9.81})
    assert arm.joint_names == ["slew", "shoulder", "elbow"]
    assert arm.gravity == 9.81
    assert '<mass value="100.0"/>' in arm.urdf and "strength_amplifier_3dof" in arm.urdf
    assert np.array_equal(arm.effort_limits, [6000.0, 25000.0, 12000.0])
    planar = load_arm({"model": "planar_1dof"})
    assert planar.joint_names == ["joint1"] and np.isclose(planar.mass_matrix([0.4])[0, 0], 226.8 * 1.0**2)


def test_user_urdf_with_its_limits(tmp_path):
    text = packaged_model_urdf("planar_1dof").replace(
        'effort="100000" velocity="20.0"', 'effort="42" velocity="3"'
    )
    path = tmp_path / "mine.urdf"
    path.write_text(text)
    arm = load_arm({"model": "urdf", "urdf_path": str(path), "payload_mass": 5.0})
    assert arm.effort_limits[0] == 42.0 and arm.velocity_limits[0] == 3.0 and arm.tip_link == "tip"


@pytest.mark.parametrize(
    "params, message",
    [
        ({"model": "urdf"}, "parameter 'urdf_path': empty"),
        ({"model": "urdf", "urdf_path": "/nonexistent/arm.urdf"}, "parameter 'urdf_path': cannot read"),
        ({"tip_link": "hand"}, "parameter 'tip_link': 'hand' is not a link"),
        ({"payload_mass": -1.0}, "parameter 'payload_mass'"),
        ({"model": "scara"}, "parameter 'model'"),
        ({"viscous_friction": "wrist=3"}, "parameter 'viscous_friction': unknown joint 'wrist'"),
        ({"viscous_friction": "elbow=-3"}, "parameter 'viscous_friction': joint 'elbow' has a negative"),
        ({"coulomb_friction": "elbow"}, "parameter 'coulomb_friction': entry 'elbow' is not 'joint=number'"),
        ({"model": "planar_1dof", "payload_mass": 0.0}, "mass matrix is singular"),
    ],
)
def test_bad_arm_parameters_refused_with_one_clear_line(params, message):
    with pytest.raises((ParameterError, ConfigurationError)) as error:
        load_arm(params)
    assert message in str(error.value) and "\n" not in str(error.value)


@pytest.mark.parametrize(
    "text, message",
    [
        ("<robot name='x'><link name='a'/>", "not valid XML"),
        (
            "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='continuous'><parent link='a'/>"
            "<child link='b'/></joint></robot>",
            "is 'continuous'",
        ),
        (
            "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
            "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
            "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
            "<joint name='k' type='revolute'><parent link='a'/><child link='c'/><axis xyz='0 0 1'/>"
            "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
            "not a serial arm",
        ),
        ("<robot name='x'><link name='a'/></robot>", "no revolute or prismatic joint"),
    ],
)
def test_invalid_user_urdf_refused(tmp_path, text, message):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(ConfigurationError) as error:
        load_arm({"model": "urdf", "urdf_path": str(path)})
    assert message in str(error.value) and "\n" not in str(error.value)

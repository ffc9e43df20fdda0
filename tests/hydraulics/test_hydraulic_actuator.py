"""The hydraulic actuator core against closed forms and an independent stiff integrator.

Independent references: scipy's Radau (implicit, tight tolerances) for the actuator's
own ODE, the closed-form equilibrium of the linear leakage network, the closed-form
steady speed of an unloaded asymmetric cylinder from the orifice equation, and central
differences of the linkage length.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve

from arm_dynamics_pkg.hydraulics import (
    HYDRAULIC_PARAMETERS,
    PinnedLinkage,
    build_actuator,
    check_linkage,
    largest_stable_step,
    rk4_amplification,
)
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS

JOINTS = ["slew", "shoulder", "elbow"]
MODEL = "strength_amplifier_3dof"


def _params(**overrides):
    return resolve(HYDRAULIC_PARAMETERS, overrides)


def _actuator(joint="shoulder", **overrides):
    return build_actuator(_params(**overrides), joint, JOINTS, MODEL)


def _settle(actuator, q, state, current, seconds):
    """The actuator's (spool, spool rate, p_A, p_B) after `seconds` with the joint held at q."""

    def f(_, s):
        return actuator.rates(q, 0.0, list(s), 0.0, current)[1:5]

    return solve_ivp(f, (0.0, seconds), state, method="LSODA", rtol=1e-10, atol=[1e-12, 1e-9, 1e-3, 1e-3]).y[
        :, -1
    ]


def test_centred_valve_without_load_settles_to_the_documented_equilibrium():
    # Leakage asymmetric on purpose: the internal leakage then carries flow between chambers.
    actuator = _actuator(hydraulic_external_leakage=3e-13, hydraulic_internal_leakage=5e-13)
    p_a, p_b = actuator.equilibrium_pressures()
    # Independent: the linear network g (p_s - p) = g (p - p_t) + c_e (p - p_t) +- c_i (p_A - p_B).
    g, c_i, c_e = actuator.valve.centre_leakage, 5e-13, 3e-13
    p_s, p_t = actuator.supply, actuator.tank
    matrix = np.array([[2 * g + c_e + c_i, -c_i], [-c_i, 2 * g + c_e + c_i]])
    expected = np.linalg.solve(matrix, [g * p_s + (g + c_e) * p_t] * 2)
    assert np.allclose([p_a, p_b], expected, rtol=1e-12)
    final = _settle(actuator, 0.3, [0.0, 0.0, 150e5, 20e5], 0.0, 60.0)
    assert final[2:] == pytest.approx(expected, rel=1e-6)


def test_the_force_loop_holds_a_torque_on_a_blocked_piston():
    actuator = _actuator()
    q = 0.3
    load = 4000.0  # N m the joint must hold
    # Force loop asked for that torque; the piston is held: the loop drives F to F_cmd.
    _, p_b = actuator.equilibrium_pressures()
    state = [0.0, 0.0, p_b, p_b]

    def f(_, s):
        return actuator.rates(q, 0.0, list(s), load, None)[1:5]

    final = solve_ivp(f, (0.0, 5.0), state, method="LSODA", rtol=1e-10, atol=[1e-12, 1e-9, 1e-3, 1e-3]).y[
        :, -1
    ]
    torque = actuator.rates(q, 0.0, list(final), load, None)[0]
    force = final[2] * actuator.area_a - final[3] * actuator.area_b
    assert torque == pytest.approx(force * actuator.linkage.moment_arm(q), rel=1e-12)
    # A proportional loop: the steady error is the current that feeds the leakage flows.
    assert torque == pytest.approx(load, rel=2e-2)


def test_a_current_step_moves_an_unloaded_cylinder_at_the_orifice_speed():
    # A rack of radius 1 makes the joint the piston (L = q): a 20 kg piston, no leakage, a
    # viscous damper b (without it the light piston rings on its oil springs for seconds).
    b = 2e4
    actuator = _actuator(
        "slew",
        hydraulic_rod="slew=0.05",
        hydraulic_pitch_radius="slew=1",
        hydraulic_stroke="slew=4",
        hydraulic_viscous_friction=b,
        hydraulic_coulomb_friction=0.0,
        hydraulic_internal_leakage=0.0,
        hydraulic_external_leakage=0.0,
        hydraulic_valve_leakage_flow=0.0,
    )
    mass, fraction = 20.0, 0.5
    current = fraction * actuator.valve.rated_current

    def f(_, s):
        torque, dx, ddx, dpa, dpb, _ = actuator.rates(s[0], s[1], list(s[2:]), 0.0, current)
        return [s[1], torque / mass, dx, ddx, dpa, dpb]

    p0 = 0.5 * (actuator.supply + actuator.tank)
    # 3 s: the chambers' common pressure level settles with a time constant of ~0.7 s.
    run = solve_ivp(f, (0.0, 3.0), [-1.5, 0.0, 0.0, 0.0, p0, p0], method="LSODA", rtol=1e-8, atol=1e-9)
    speed = run.y[1, -1]
    # Steady: A_A y' = K x sqrt(p_s - p_A), A_B y' = K x sqrt(p_B - p_t) (orifice equation on
    # the two open edges), p_A A_A - p_B A_B = b y'; with u = y' / (K x) that is
    # c y'^2 + b y' - d = 0, c = (A_A^3 + A_B^3) / (K x)^2, d = A_A p_s - A_B p_t.
    a_a, a_b, k = actuator.area_a, actuator.area_b, actuator.valve.gain * fraction
    c, d = (a_a**3 + a_b**3) / k**2, a_a * actuator.supply - a_b * actuator.tank
    expected = (-b + math.sqrt(b * b + 4 * c * d)) / (2 * c)
    # The specified bound is 2 %; the model is within 1e-4 of it once settled.
    assert speed == pytest.approx(expected, rel=2e-3)
    assert run.y[4, -1] == pytest.approx(actuator.supply - (a_a * expected / k) ** 2, rel=2e-3)


@pytest.mark.parametrize("q", [-1.3, -0.4, 0.0, 0.3, 0.75])
def test_the_linkage_torque_is_the_virtual_work_torque(q):
    actuator = _actuator()
    state = [0.0, 0.0, 120e5, 40e5]
    torque = actuator.rates(q, 0.0, state, 0.0, 0.0)[0]
    force = state[2] * actuator.area_a - state[3] * actuator.area_b
    y = actuator.piston(q, 0.0)[0]
    assert 0.0 < y < actuator.cylinder.stroke  # no end-stop force here
    h = 1e-4
    length = actuator.linkage.length
    # Richardson-extrapolated central difference: truncation ~h^4, far below 1e-8.
    d1 = (length(q + h) - length(q - h)) / (2 * h)
    d2 = (length(q + h / 2) - length(q - h / 2)) / h
    virtual = force * (4 * d2 - d1) / 3
    assert torque == pytest.approx(virtual, rel=1e-8)


def test_the_stable_step_is_the_rk4_region_boundary():
    # Real axis: 2.785; imaginary axis: 2 sqrt(2).
    assert largest_stable_step([-1.0]) == pytest.approx(2.7853, abs=1e-4)
    assert largest_stable_step([1j * 10.0]) == pytest.approx(2 * math.sqrt(2) / 10.0, rel=1e-6)
    assert rk4_amplification(-2.7) < 1.0 < rk4_amplification(-2.9)


@pytest.mark.parametrize(
    ("overrides", "named"),
    [
        ({"hydraulic_supply_pressure": 0.0}, "hydraulic_supply_pressure"),
        ({"hydraulic_bulk_modulus": -1.0}, "hydraulic_bulk_modulus"),
        ({"hydraulic_dead_volume": 0.0}, "hydraulic_dead_volume"),
        ({"hydraulic_stroke": "shoulder=0"}, "hydraulic_stroke"),
        ({"hydraulic_bore": "shoulder=-0.1"}, "hydraulic_bore"),
        ({"hydraulic_rod": "shoulder=0.2"}, "hydraulic_rod"),
        ({"hydraulic_tank_pressure": 300e5}, "hydraulic_tank_pressure"),
        ({"hydraulic_bore": "wrist=0.1"}, "hydraulic_bore"),
    ],
)
def test_bad_sizes_are_refused_naming_the_parameter(overrides, named):
    with pytest.raises(ParameterError, match=f"parameter '{named}'"):
        _actuator(**overrides)


def test_mount_points_with_a_zero_moment_arm_in_range_are_refused():
    # theta = q + 0.5 passes 0 at q = -0.5, inside the shoulder's range.
    actuator = _actuator(hydraulic_angle_offset="shoulder=0.5", hydraulic_retracted_length="shoulder=0.7")
    with pytest.raises(ConfigurationError, match="parameter 'hydraulic_angle_offset'.*zero moment arm"):
        check_linkage(actuator, -1.4, 0.8)
    assert check_linkage(_actuator(), -1.4, 0.8) == pytest.approx((-1.4, 0.8), abs=2e-3)


def test_the_defaults_size_the_shoulder_for_its_effort_limit():
    actuator = _actuator()
    link = actuator.linkage
    assert isinstance(link, PinnedLinkage)
    smallest = min(link.moment_arm(q) for q in np.linspace(-1.4, 0.8, 201))
    # Full supply on the cap side against tank on the rod side, times the smallest arm.
    stall = (actuator.supply * actuator.area_a - actuator.tank * actuator.area_b) * smallest
    assert stall > 25000.0  # the URDF's shoulder effort limit


def test_every_hydraulic_parameter_is_a_simulator_parameter():
    names = {spec.name for spec in SIMULATOR_PARAMETERS}
    assert {spec.name for spec in HYDRAULIC_PARAMETERS} <= names


def test_a_chamber_pulled_empty_stays_above_cavitation_and_softens():
    # Rod side closed by the valve (spool centred, no leakage), piston pulled out at 0.2 m/s:
    # the B chamber is compressed, A is expanded: p_A must fall to p_cav and stop there.
    actuator = _actuator(
        hydraulic_valve_leakage_flow=0.0, hydraulic_internal_leakage=0.0, hydraulic_external_leakage=0.0
    )
    floor = actuator.cylinder.cavitation_pressure
    q0 = 0.0
    rate = 0.2 / actuator.linkage.moment_arm(q0)  # rad/s of the joint for 0.2 m/s of the rod

    def f(t, s):
        return actuator.rates(q0 + rate * t, rate, [0.0, 0.0, s[0], 20e5], 0.0, 0.0)[3:4]

    run = solve_ivp(f, (0.0, 0.2), [50e5], method="LSODA", rtol=1e-9, atol=1.0, dense_output=True)
    pressures = run.sol(np.linspace(0.0, 0.2, 2001))[0]
    assert pressures.min() >= floor - 1.0  # never below cavitation (to the solver's 1 Pa tolerance)
    assert pressures[-1] < floor + 0.2e5  # and it got there: the chamber is near empty of pressure
    # Softening: at cavitation the bulk modulus is gone, far above it beta is intact.
    cylinder = actuator.cylinder
    assert cylinder.effective_bulk_modulus(floor) == 0.0
    assert cylinder.effective_bulk_modulus(30e5) == pytest.approx(cylinder.bulk_modulus, rel=1e-12)


def test_the_actuator_parameter_names_joints_or_all_of_them():
    from arm_dynamics_pkg.hydraulics import actuator_kinds

    assert actuator_kinds({"actuator": ""}, JOINTS) == ["ideal_torque"] * 3
    assert actuator_kinds({"actuator": "hydraulic"}, JOINTS) == ["hydraulic"] * 3
    assert actuator_kinds({"actuator": "elbow=hydraulic"}, JOINTS) == [
        "ideal_torque",
        "ideal_torque",
        "hydraulic",
    ]
    for bad in ("elbow=pneumatic", "wrist=hydraulic", "elbow=hydraulic, elbow=ideal_torque", "elbow"):
        with pytest.raises(ParameterError, match="parameter 'actuator'"):
            actuator_kinds({"actuator": bad}, JOINTS)


def test_without_any_leakage_the_centred_valve_holds_mid_pressure_and_it_stays_put():
    actuator = _actuator(hydraulic_valve_leakage_flow=0.0, hydraulic_external_leakage=0.0)
    p_a, p_b = actuator.equilibrium_pressures()
    assert p_a == p_b == pytest.approx(0.5 * (actuator.supply + actuator.tank))
    settled = _settle(actuator, 0.3, [0.0, 0.0, p_a, p_b], 0.0, 0.5)
    assert settled[2:] == pytest.approx([p_a, p_b], rel=1e-9)

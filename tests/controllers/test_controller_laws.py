"""The control-law contract every controller keeps (and its bad input):
make_law and its parameters, NaN -> safe command, idempotent re-sends, bumpless start."""

import numpy as np
import pytest

from arm_dynamics_pkg import load_arm
from controllers_pkg.arm_terms import LEVEL_DECK, deck_at_rest
from controllers_pkg.laws import CONTROLLER_NAMES, make_law
from controllers_pkg.safe_hold import SafeHold
from shipsim_common.parameter_spec import ParameterError
from ship_motion_pkg import deck_motion

Q = np.array([0.0, 0.3, 0.2])
V = np.array([0.05, -0.1, 0.02])


@pytest.fixture(scope="module")
def arm():
    return load_arm({"payload_mass": 226.8})


@pytest.fixture(scope="module")
def deck():
    motion = deck_motion({"sea_state": 5}, np.arange(0.0, 30.0, 0.01))
    return [motion.sample(i) for i in range(len(motion.t))]


def test_the_names_are_the_contract_and_unknown_names_are_refused(arm):
    assert CONTROLLER_NAMES == ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold")
    for name in CONTROLLER_NAMES:
        assert make_law(name, {}, arm).name == name
    with pytest.raises(ValueError, match="known: pd, rlc, adaptive_rlc, ship_ff, gravity_hold"):
        make_law("lqr", {}, arm)


@pytest.mark.parametrize(
    "name, params, parameter, words",
    [
        ("rlc", {"learning_gain": 1.5}, "learning_gain", "(0, 1]"),
        ("pd", {"crossover_frequency": 50.0}, "crossover_frequency", "34.9 rad/s"),
        ("rlc", {"q_filter_cutoff": 80.0}, "q_filter_cutoff", "Nyquist"),
        ("rlc", {"delay_period": 0.05}, "delay_period", "q filter's support"),
        ("adaptive_rlc", {"period_min": 9.0, "period_max": 8.0}, "period_max", "below period_min"),
        ("adaptive_rlc", {"delay_period": 25.0}, "delay_period", "outside [2, 20]"),
        ("pd", {"dt": 0.0}, "dt", "[0.0001, 0.1]"),
        ("gravity_hold", {"crossover_frequency": 5.0}, "crossover_frequency", "unknown"),
        ("gravity_hold", {"hold_damping": 100.0}, "hold_damping", "hold_damping < 1/dt = 100 1/s"),
        ("gravity_hold", {"hold_damping": 250.0, "dt": 0.01}, "hold_damping", "1/dt = 100 1/s"),
        ("pd", {"hold_damping": 1000.0}, "hold_damping", "1/dt = 100 1/s"),
        ("ship_ff", {"hold_damping": 20.0, "dt": 0.05}, "hold_damping", "1/dt = 20 1/s"),
    ],
)
def test_bad_parameters_are_refused_naming_the_parameter_and_its_range(arm, name, params, parameter, words):
    with pytest.raises(ParameterError) as refused:
        make_law(name, params, arm)
    assert refused.value.name == parameter and words in str(refused.value)


def gravity_hold_torque(arm, q, v, rpy=(0.0, 0.0, 0.0), damping=5.0):
    return arm.bias(q, np.zeros(3), deck_at_rest(np.array(rpy))) - damping * arm.mass_matrix(q) @ v


def _held_damping_speeds(arm, rate, dt, steps=6, substeps=20):
    """Slew speed at each step of the hold command (gravity_hold's) held over dt on a level
    deck (RK4); built directly, past make_law's check, since the bound is what is tested."""
    hold = SafeHold(arm, rate)
    q, v, speeds = Q.copy(), np.array([0.2, 0.0, 0.0]), []
    for _ in range(steps):
        tau = hold.command(q, v)
        h = dt / substeps
        for _ in range(substeps):

            def f(x):
                return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], tau, LEVEL_DECK)])

            x = np.concatenate([q, v])
            k1 = f(x)
            k2 = f(x + h / 2 * k1)
            k3 = f(x + h / 2 * k2)
            k4 = f(x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            q, v = x[:3], x[3:]
        speeds.append(v[0])
    return np.array(speeds)


def test_the_hold_damping_bound_is_where_the_held_damping_starts_to_overshoot(arm):
    # -M c v held over a step scales the speed by 1 - c dt (gravity is compensated, and the
    # slew axis is vertical so gravity adds no stiffness to it): monotone decay below
    # c dt = 1, a reversal every step above it, growth beyond 2. The speed's own terms
    # (Coriolis, O(v^2) at 0.2 rad/s and less) move the factor by < 1e-4; 1e-3 allowed.
    dt = 0.01
    for factor in (0.9, 1.5, 2.5):
        speeds = _held_damping_speeds(arm, factor / dt, dt)
        assert np.allclose(speeds[1:] / speeds[:-1], 1.0 - factor, rtol=1e-3), factor


def test_gravity_hold_holds_the_arm_still_on_a_level_deck(arm):
    law = make_law("gravity_hold", {}, arm)
    tau = law.update(0.0, Q, np.zeros(3), None)
    # Independent path: Pinocchio's ABA in forward_dynamics, against the RNEA bias the law uses.
    assert np.max(np.abs(arm.forward_dynamics(Q, np.zeros(3), tau, LEVEL_DECK))) < 1e-9
    assert np.allclose(law.update(0.01, Q, V, None), gravity_hold_torque(arm, Q, V), rtol=1e-12)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
@pytest.mark.parametrize("where", ["q", "v", "ship", "attitude", "t"])
def test_a_nan_input_gives_the_safe_command_and_says_so(arm, deck, name, where):
    law = make_law(name, {}, arm)
    law.set_target(Q)
    for k in range(5):
        law.update(0.01 * k, Q, V, deck[k])
    q, v, ship, t = Q.copy(), V.copy(), deck[5], 0.05
    if where == "q":
        q[1] = np.nan
    elif where == "v":
        v[2] = np.inf
    elif where == "ship":
        ship = type(ship)(**{**ship.__dict__, "linear_acceleration": np.array([0.0, np.nan, 0.0])})
    elif where == "attitude":
        ship = type(ship)(**{**ship.__dict__, "orientation_rpy": np.array([np.nan, 0.0, 0.0])})
    else:
        t = np.nan
    tau = law.update(t, q, v, ship)
    assert np.all(np.isfinite(tau)) and law.last_fault is not None and "safe command" in law.last_fault
    if where == "q":  # no finite q: held where it was last measured
        assert np.allclose(tau, gravity_hold_torque(arm, Q, V, deck[5].orientation_rpy))
    elif where == "v":  # gravity without the damping it cannot compute
        assert np.allclose(tau, gravity_hold_torque(arm, Q, np.zeros(3), deck[5].orientation_rpy))
    elif where in ("t", "ship"):  # gravity in the measured attitude, which is finite
        assert np.allclose(tau, gravity_hold_torque(arm, Q, V, deck[5].orientation_rpy))
    else:  # gravity on the level deck: the attitude cannot be trusted
        assert np.allclose(tau, gravity_hold_torque(arm, Q, V))
    law.update(0.05, Q, V, deck[5])
    assert law.last_fault is None


def run(law, deck, steps, start=0, repeat_each=1):
    out = []
    for k in range(start, start + steps):
        q = Q + 0.01 * np.sin([0.1 * k, 0.2 * k, 0.3 * k])
        for _ in range(repeat_each):
            tau = law.update(0.01 * k, q, V, deck[k])
        out.append(tau)
    return np.array(out)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_a_resent_state_gets_the_same_command_without_advancing_the_law(arm, deck, name):
    once, twice = (
        make_law(name, {"delay_period": 2.0} if "rlc" in name else {}, arm),
        make_law(name, {"delay_period": 2.0} if "rlc" in name else {}, arm),
    )
    for law in (once, twice):
        law.set_target(Q)
    assert np.array_equal(run(once, deck, 400), run(twice, deck, 400, repeat_each=3))


@pytest.mark.parametrize("name", ["pd", "rlc", "adaptive_rlc", "ship_ff"])
def test_start_is_bumpless_and_forgets_integral_and_memory(arm, deck, name):
    params = {"integral_time": 1.0, **({"delay_period": 2.0} if "rlc" in name else {})}
    law, fresh = make_law(name, params, arm), make_law(name, params, arm)
    law.set_target(Q)
    fresh.set_target(Q)
    run(law, deck, 600)  # integral and (rlc) memory filled
    q = Q + np.array([0.01, -0.02, 0.015])
    law.start(6.0, q, V)
    fresh.start(6.0, q, V)
    if name == "adaptive_rlc":  # the period estimate is the sea's, kept across a switch
        fresh.estimator, fresh.delay, fresh.retention = law.estimator, law.delay, law.retention
    assert np.allclose(
        law.update(6.0, q, V, deck[600]), fresh.update(6.0, q, V, deck[600]), rtol=1e-12, atol=1e-9
    )


def test_without_a_setpoint_the_law_holds_the_position_measured_at_start(arm):
    law = make_law("pd", {}, arm)
    q = Q + 0.1
    law.start(0.0, q, np.zeros(3))
    assert np.allclose(law.target, q)
    # At its own target and at rest the PD gives exactly the gravity torque there.
    assert np.allclose(
        law.update(0.0, q, np.zeros(3), None), arm.bias(q, np.zeros(3), LEVEL_DECK), rtol=1e-12
    )
    law.start(1.0, Q, np.zeros(3))
    assert np.allclose(law.target, Q)  # each start re-takes it while no setpoint was given
    law.set_target(q)
    law.start(2.0, Q, np.zeros(3))
    assert np.allclose(law.target, q)  # a setpoint stays


def test_a_bad_target_is_refused_and_the_previous_one_kept(arm):
    law = make_law("rlc", {}, arm)
    law.set_target(Q)
    for bad in ([0.0, 0.1], [0.0, np.nan, 0.0]):
        with pytest.raises(ValueError, match="3 finite numbers"):
            law.set_target(bad)
        assert np.array_equal(law.target, Q)


def test_time_going_back_restarts_the_law(arm, deck):
    law, fresh = make_law("rlc", {"delay_period": 2.0}, arm), make_law("rlc", {"delay_period": 2.0}, arm)
    law.set_target(Q)
    fresh.set_target(Q)
    run(law, deck, 400)
    assert np.allclose(run(law, deck, 300), run(fresh, deck, 300), rtol=1e-12, atol=1e-9)


def test_a_law_that_cannot_be_designed_at_the_arm_position_falls_back_to_the_safe_command(arm):
    law = make_law("pd", {"gain_margin": 16.0}, arm)  # the shoulder's lower gain margin at Q is 14.4 dB
    tau = law.update(0.0, Q, V, None)
    assert "gain margin" in law.last_fault and "safe command" in law.last_fault
    assert np.allclose(tau, gravity_hold_torque(arm, Q, V))
    with pytest.raises(ValueError, match="gain margin"):
        law.set_target(Q)

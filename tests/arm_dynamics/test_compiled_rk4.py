"""The compiled RK4 step (arm_dynamics_pkg.compiled_rk4) against the Python path it
replaces: integrators.rk4_step driving MovingBaseDynamics.joint_accelerations.

Both make the same Pinocchio calls (the compiled one through libpinocchio_default's
own instantiations) with the same arithmetic in the same order, and the extension is
compiled without contracting a multiply and an add into one rounding
(-ffp-contract=off), so they give the same bits: compared exactly.

Under `make test` where a C++ compiler and Python's headers are found
(SHIPSIM_EXPECT_COMPILED_RK4=1) the extension must have been built; elsewhere these
tests skip when it is not.
"""

import os

import numpy as np
import pytest
from shipsim_common.parameter_spec import resolve

from arm_deck_samples import random_deck
from arm_dynamics_pkg import compiled_rk4 as compiled_module
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.compiled_rk4 import PYTHON_ONLY_VARIABLE, MovingBaseRk4
from arm_dynamics_pkg.integrators import rk4_step
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation

built = pytest.mark.skipif(
    MovingBaseRk4 is None,
    reason="the compiled RK4 step is not built here "
    "(arm_dynamics_pkg/setup.py found no Pinocchio 4 headers, or the build failed)",
)


@pytest.fixture(autouse=True)
def _either_path_on_request(monkeypatch):
    monkeypatch.delenv(PYTHON_ONLY_VARIABLE, raising=False)  # a user's shell may have set it


def test_the_compiled_step_is_built_where_it_is_expected():
    if os.environ.get("SHIPSIM_EXPECT_COMPILED_RK4") and MovingBaseRk4 is None:
        pytest.fail(
            f"the compiled RK4 step was not built ({compiled_module.NOT_BUILT}): see the output of "
            "'cd arm_dynamics_pkg && python setup.py build_ext --inplace'"
        )


def _python_step(dynamics, q, v, tau, dt, bases):
    return rk4_step(lambda q, v, base: dynamics.joint_accelerations(q, v, tau, base), q, v, dt, bases)


ARMS = [
    ({}, 3),
    ({"payload_mass": 50.0, "gravity": 9.7}, 3),
    ({"model": "planar_1dof", "payload_mass": 10.0, "payload_inertia": [0.0, 1.0, 0.0]}, 1),
]


@built
@pytest.mark.parametrize("params, dof", ARMS)
def test_a_step_is_the_python_paths_over_random_states_and_deck_motions(params, dof):
    dynamics = load_arm(params).dynamics
    compiled = dynamics.compiled_rk4()
    assert compiled is not None and compiled.dof == dof
    rng = np.random.default_rng(3)
    for dt in (0.01, 0.001, 0.05):
        for _ in range(30):
            q, v = rng.uniform(-1.0, 1.0, dof), rng.normal(size=dof)
            tau = rng.normal(size=dof) * 2000.0
            bases = [base_motion(random_deck(rng)) for _ in range(3)]
            expected = _python_step(dynamics, q, v, tau, dt, bases)
            got = compiled.step(q, v, tau, dt, *(base.motion for base in bases))
            for x, y in zip(got, expected):
                np.testing.assert_array_equal(x, y)
            np.testing.assert_array_equal(
                compiled.joint_accelerations(q, v, tau, bases[0].motion),
                dynamics.joint_accelerations(q, v, tau, bases[0]),
            )


@built
def test_wrong_sizes_are_refused_with_what_was_expected():
    compiled = load_arm({}).dynamics.compiled_rk4()
    motion = base_motion(random_deck(np.random.default_rng(0))).motion
    with pytest.raises(ValueError, match="q has 2 entries, the arm 3 joints"):
        compiled.step(np.zeros(2), np.zeros(3), np.zeros(3), 0.01, motion, motion, motion)
    with pytest.raises(ValueError, match="19 numbers"):
        compiled.step(np.zeros(3), np.zeros(3), np.zeros(3), 0.01, motion, motion[:18], motion)


def _trajectory(steps):
    params = resolve(
        SIMULATOR_PARAMETERS,
        {"initial_positions": "shoulder=-0.5, elbow=0.3", "initial_velocities": "slew=0.3"},
    )
    simulation = ArmSimulation(load_arm(params), params)
    deck = random_deck(np.random.default_rng(8))  # held: a tilted, turning, accelerating deck
    for k in range(2 * steps + 1):
        simulation.deck.add(k * simulation.dt_ns // 2, deck)
    start = simulation.q.copy()
    states = []
    for _ in range(steps):
        # gravity held in the deck's attitude, a soft spring to the start: the arm sways
        tau = (
            simulation.arm.dynamics.gravity_torque(simulation.q, simulation.current_base())
            - 20000.0 * (simulation.q - start)
            - 8000.0 * simulation.v
        )
        simulation.offer_command(simulation.commands.active, simulation.t_ns, [], tau)
        simulation.step()
        states.append(np.concatenate([simulation.q, simulation.v]))
    return np.array(states)


@built
def test_the_simulator_integrates_the_same_trajectory_with_the_python_path(monkeypatch):
    compiled = _trajectory(100)
    monkeypatch.setenv(PYTHON_ONLY_VARIABLE, "1")  # read when a simulation makes its stepper
    python = _trajectory(100)
    assert np.ptp(python, axis=0).max() > 0.1  # the arm moved
    np.testing.assert_array_equal(compiled, python)


def _simulation(**params):
    params = resolve(SIMULATOR_PARAMETERS, params)
    return ArmSimulation(load_arm(params), params)


@built
def test_the_python_path_is_chosen_by_the_environment_and_said(monkeypatch):
    monkeypatch.setenv(PYTHON_ONLY_VARIABLE, "1")
    assert load_arm({}).dynamics.compiled_rk4() is None
    assert _simulation().stepping_note() == f"Python RK4 step ({PYTHON_ONLY_VARIABLE} is set)"
    monkeypatch.setenv(PYTHON_ONLY_VARIABLE, "0")
    assert load_arm({}).dynamics.compiled_rk4() is not None
    assert _simulation().stepping_note() == "compiled RK4 step"
    assert _simulation(integrator="semi_implicit_euler").stepping_note() == "Python semi_implicit_euler step"
    assert _simulation(viscous_friction="shoulder=50.0").stepping_note() == "Python RK4 step (joint friction)"


def test_a_missing_or_failing_extension_falls_back_to_the_python_path_and_says_why(monkeypatch):
    monkeypatch.setattr(compiled_module, "MovingBaseRk4", None)
    monkeypatch.setattr(compiled_module, "NOT_BUILT", "No module named 'arm_dynamics_pkg._moving_base_rk4'")
    simulation = _simulation(initial_velocities="slew=0.2")
    assert simulation.stepping_note() == (
        "Python RK4 step (the compiled one is not available: No module named "
        "'arm_dynamics_pkg._moving_base_rk4')"
    )

    class Unloadable:
        def __init__(self, floating, fixed):
            raise RuntimeError("input stream error")

    monkeypatch.setattr(compiled_module, "MovingBaseRk4", Unloadable)
    assert "cannot load the model: input stream error" in _simulation().stepping_note()

    class Wrong:  # loads, but is not this arm's dynamics
        def __init__(self, floating, fixed):
            pass

        def joint_accelerations(self, q, v, tau, motion):
            return np.zeros(len(q))

    monkeypatch.setattr(compiled_module, "MovingBaseRk4", Wrong)
    simulation = _simulation(initial_velocities="slew=0.2")
    assert "disagrees with the Python path" in simulation.stepping_note()
    deck = random_deck(np.random.default_rng(1))
    for k in range(3):
        simulation.deck.add(k * simulation.dt_ns // 2, deck)
    simulation.offer_command(simulation.commands.active, 0, [], np.zeros(3))
    simulation.step()  # by the Python path
    assert np.isfinite(simulation.q).all() and simulation.q[0] != 0.0

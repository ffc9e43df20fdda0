"""The compiled coupled step (src/hydraulic_actuator.hpp, MovingBaseRk4.hydraulic_step)
against the Python path it replaces (HydraulicArm.step in arm_dynamics_pkg.hydraulics).

The C++ mirrors each line of the Python (the same products, sums and libm calls in the
same order, compiled without fused multiply-adds), so whole trajectories are compared
exactly: through a tilted, turning deck, the force loops and the valve currents, the
end stops and cavitation, every state, torque, reading (/arm/actuators), stable-step
bound (which sets the sub-step count) and clamp count equal to the last bit.
"""

import math

import numpy as np
import pytest
from shipsim_common.parameter_spec import resolve

from hydraulic_simulation import hydraulic_simulation as _simulation
from arm_deck_samples import deck_sample, random_deck
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.compiled_rk4 import PYTHON_ONLY_VARIABLE, MovingBaseRk4
from arm_dynamics_pkg.hydraulics import coupled
from arm_dynamics_pkg.hydraulics.coupled import COMPILED_FIELDS, compiled_fields
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.simulation import ArmSimulation, SimulationStopped
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS

built = pytest.mark.skipif(
    MovingBaseRk4 is None or not hasattr(MovingBaseRk4, "hydraulic_step"),
    reason="the compiled RK4 step with hydraulics is not built here (arm_dynamics_pkg/setup.py)",
)


@pytest.fixture(autouse=True)
def _either_path_on_request(monkeypatch):
    monkeypatch.delenv(PYTHON_ONLY_VARIABLE, raising=False)  # a user's shell may have set it


def _run(steps, current=None, stiffness=20000.0, amplitude=0.1, seed=5, **overrides):
    """(every step's q, v, hydraulic state and mean torques; cavitation clamps) of a run on
    a deck that moves differently at every half sub-step."""
    sim = _simulation(**overrides)
    hyd = sim.hydraulics
    rng = np.random.default_rng(seed)
    decks = {}

    def base_at(t_ns):
        if t_ns not in decks:
            decks[t_ns] = base_motion(random_deck(rng))
        return decks[t_ns]

    q, v = sim.q.copy(), sim.v.copy()
    q0 = q.copy()
    rows = []
    for k in range(steps):
        t = k * sim.dt_ns * 1e-9
        target = q0 + amplitude * np.array([math.sin(2.0), math.sin(3.0), math.sin(4.0)]) * math.sin(
            math.pi * t
        )
        torque = (
            sim.arm.dynamics.gravity_torque(q, base_at(k * sim.dt_ns)) + stiffness * (target - q) - 8000.0 * v
        )
        currents = None if current is None else [current * math.sin(math.pi * t + j) for j in range(3)]
        q, v, mean = hyd.step(q.tolist(), v.tolist(), torque.tolist(), currents, base_at, k * sim.dt_ns)
        readings = [x for row in hyd.readings(q, v) for x in row[1:]]  # after the joint name
        stepper = hyd.compiled()
        stable = (
            hyd.pressure_step(q, v) if stepper is None else stepper.pressure_step(q, v, np.array(hyd.state))
        )
        rows.append(np.concatenate([q, v, hyd.state, mean, readings, [stable]]))
    return np.array(rows), hyd.cavitation_clamps, sim


CASES = {
    "force loops": {},
    "valve currents": {"current": 6.0},
    "a stiff pull": {"stiffness": 400000.0, "amplitude": 2.0},
    "full currents, cavitating": {"current": 20.0},  # also into an end stop
    # the force loop's flow-matching feedforward, both directions of piston speed
    "velocity feedforward": {"hydraulic_velocity_feedforward": 0.8, "amplitude": 0.5},
}


@built
@pytest.mark.parametrize("case", CASES)
def test_the_compiled_step_is_the_python_paths_to_the_bit(case, monkeypatch):
    compiled, compiled_clamps, sim = _run(120, **CASES[case])
    assert sim.stepping_note().startswith("compiled RK4 of the arm with its hydraulics")
    monkeypatch.setenv(PYTHON_ONLY_VARIABLE, "1")  # read when a simulation makes its stepper
    python, python_clamps, sim = _run(120, **CASES[case])
    assert sim.stepping_note().startswith(
        f"Python RK4 of the arm with its hydraulics ({PYTHON_ONLY_VARIABLE}"
    )
    assert np.ptp(python[:, :3], axis=0).max() > 0.01  # the arm moved
    np.testing.assert_array_equal(compiled, python)
    assert compiled_clamps == python_clamps
    if "cavitating" in case:
        assert python_clamps > 0  # the case reaches the clamp it is meant to check


@built
def test_the_cases_reach_the_branches_they_name():
    """Full currents drive a piston past a stroke end and the moderate ones open the valve
    both ways (else the comparison above would not check those branches)."""
    rows, _, sim = _run(120, **CASES["full currents, cavitating"])
    hyd = sim.hydraulics
    past = False
    for row in rows:
        for i, actuator in zip(hyd.joints, hyd.actuators):
            y = actuator.piston(row[i], 0.0)[0]
            past |= y < 0.0 or y > actuator.cylinder.stroke
    assert past
    rows, _, sim = _run(120, current=6.0)
    spools = rows[:, 6:18:4]
    assert spools.max() > 0.05 and spools.min() < -0.05


@built
def test_two_simulations_of_one_arm_keep_their_own_actuators():
    """Each HydraulicArm loads its actuators into a stepper of its own."""
    params = resolve(SIMULATOR_PARAMETERS, {"actuator": "hydraulic", "controllers": "pd"})
    arm = load_arm(params)
    small = ArmSimulation(arm, resolve(SIMULATOR_PARAMETERS, {**params, "hydraulic_supply_pressure": 100e5}))
    large = ArmSimulation(arm, params)
    assert small.hydraulics.compiled() is not large.hydraulics.compiled()
    fields = dict(
        zip((name for name, _ in COMPILED_FIELDS), compiled_fields(small.hydraulics.actuators[0], 0))
    )
    assert fields["supply"] == 100e5 and fields["joint"] == 0.0
    # Built after `small`, `large` must not have changed what small's stepper computes.
    base = base_motion(random_deck(np.random.default_rng(1)))
    q, v, torque = [0.1, 0.3, 0.2], [0.2, -0.1, 0.3], [2000.0, -30000.0, 15000.0]
    ends = []
    for hyd in (small.hydraulics, large.hydraulics):
        start = list(hyd.state)
        compiled = hyd._compiled_step(hyd.compiled(), 2, q, v, torque, None, lambda t: base, 0)
        hyd.state = list(start)
        python = hyd._python_step(2, q, v, torque, None, lambda t: base, 0, None)
        np.testing.assert_array_equal(np.concatenate(compiled), np.concatenate(python))
        ends.append(np.concatenate(compiled))
    assert not np.array_equal(*ends)  # the supply pressures differ


@built
def test_bad_shapes_are_refused_with_what_was_expected():
    sim = _simulation()
    stepper = sim.hydraulics.compiled()
    motion = base_motion(random_deck(np.random.default_rng(0))).motion
    motions = np.array([motion] * 5)
    state = np.array(sim.hydraulics.state)
    zeros = np.zeros(3)
    with pytest.raises(ValueError, match="4 numbers per actuator"):
        stepper.hydraulic_step(zeros, zeros, state[:-1], zeros, np.zeros(0), motions, 0.005)
    with pytest.raises(ValueError, match="one valve current per hydraulic actuator"):
        stepper.hydraulic_step(zeros, zeros, state, zeros, np.zeros(2), motions, 0.005)
    with pytest.raises(ValueError, match="2 n \\+ 1 rows"):
        stepper.hydraulic_step(zeros, zeros, state, zeros, np.zeros(0), motions[:4], 0.005)
    with pytest.raises(ValueError, match=f"{len(COMPILED_FIELDS)} numbers"):
        stepper.set_hydraulics([[0.0] * (len(COMPILED_FIELDS) - 1)])


@built
def test_a_compiled_step_that_reads_a_field_wrongly_is_refused_at_start(monkeypatch):
    """A build from other sources (or fields in another order) runs other physics: the
    start-up check of one step against the Python path puts the Python path in its place."""
    correct = coupled.compiled_fields
    index = [name for name, _ in COMPILED_FIELDS].index("dead_volume_b")

    def misread(actuator, joint):
        fields = correct(actuator, joint)
        fields[index] *= 1.5
        return fields

    monkeypatch.setattr(coupled, "compiled_fields", misread)
    sim = _simulation()
    assert "the compiled hydraulic step disagrees with the Python path" in sim.stepping_note()
    assert sim.hydraulics.compiled() is None
    monkeypatch.setattr(coupled, "compiled_fields", correct)
    assert _simulation().stepping_note().startswith("compiled RK4 of the arm with its hydraulics")


@pytest.mark.parametrize("python_only", [False, True], ids=["compiled", "python"])
def test_a_hydraulic_state_out_of_range_stops_the_run_with_a_reason_on_either_path(python_only, monkeypatch):
    """A chamber far below cavitation (what a too-long sub-step could leave): the Python
    path's exp overflows where the compiled one gives inf; both stop the same way."""
    if python_only:
        monkeypatch.setenv(PYTHON_ONLY_VARIABLE, "1")
    elif MovingBaseRk4 is None or not hasattr(MovingBaseRk4, "hydraulic_step"):
        pytest.skip("the compiled RK4 step with hydraulics is not built here")
    sim = _simulation()
    for k in range(5):
        sim.deck.add(k * sim.dt_ns // 2, deck_sample())
    sim.hydraulics.state[2] = -1e9  # [Pa]
    assert sim.offer_command("pd", 0, [], [0.0, 0.0, 0.0]) is None
    with pytest.raises(SimulationStopped, match=r"hydraulic state.* at t = 0\.010000 s"):
        sim.step()


@built
def test_the_compiled_readings_refuse_a_wrong_number_of_currents():
    hyd = _simulation().hydraulics
    stepper = hyd.compiled()
    q, v = np.zeros(3), np.zeros(3)
    with pytest.raises(ValueError, match="one valve current per hydraulic actuator"):
        stepper.hydraulic_readings(q, v, np.array(hyd.state), np.zeros(3), np.zeros(2))

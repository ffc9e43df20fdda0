"""ArmSimulation and CommandArbiter: the step logic shared by the node and the in-process runner."""

import numpy as np
import pytest
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.integrators import rk4_step
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS, resolve_simulator_parameters
from arm_dynamics_pkg.simulation import WATCHDOG, ArmSimulation, SimulationStopped

DT_NS = 10_000_000


def _simulation(**overrides):
    # No computation delay unless asked: these tests follow a command into the step it acts on.
    given = {"controllers": "pd, rlc", "command_timeout": 0.05, "command_delay_steps": 0, **overrides}
    params = resolve(SIMULATOR_PARAMETERS, given)
    simulation = ArmSimulation(load_arm(params), params)
    return simulation


def _still_deck(simulation, steps, sample=None):
    for k in range(2 * steps + 1):
        simulation.deck.add(k * DT_NS // 2, sample or deck_sample())


def test_step_is_rk4_of_the_arm_with_the_command_held():
    simulation = _simulation(initial_positions="shoulder=-0.5, elbow=0.3", initial_velocities="slew=0.2")
    deck = deck_sample(orientation_rpy=[0.05, 0.02, 0], angular_velocity=[0.1, 0, 0])
    _still_deck(simulation, 2, deck)
    assert simulation.ready()
    tau = np.array([100.0, -9000.0, -3000.0])
    assert simulation.offer_command("pd", 0, [], tau) is None
    record = simulation.step()
    base = base_motion(deck)
    q, v = rk4_step(
        lambda q, v, b: simulation.arm.joint_accelerations(q, v, tau, b),
        np.array([0.0, -0.5, 0.3]),
        np.array([0.2, 0, 0]),
        0.01,
        (base, base, base),
    )
    assert np.array_equal(simulation.q, q) and np.array_equal(simulation.v, v)
    assert record.t_ns == DT_NS and record.source == "pd" and np.array_equal(record.effort, tau)


def test_not_ready_without_the_end_of_step_sample():
    simulation = _simulation()
    simulation.deck.add(0, deck_sample())
    simulation.deck.add(DT_NS // 2, deck_sample())
    assert not simulation.ready()
    simulation.deck.add(DT_NS, deck_sample())
    assert simulation.ready()


@pytest.mark.parametrize(
    "names, efforts, reason",
    [
        ([], [1.0, float("nan"), 0.0], "non-finite effort"),
        ([], [1.0, float("inf"), 0.0], "non-finite effort"),
        (["slew", "shoulder", "wrist"], [1.0, 2.0, 3.0], "unknown joint names: wrist"),
        ([], [1.0, 2.0], "wrong length"),
        (["slew", "shoulder"], [1.0, 2.0], "wrong length"),
        (["slew", "shoulder", "elbow"], [1.0, 2.0], "wrong length"),
    ],
)
def test_bad_command_rejected_counted_previous_stays_until_timeout(names, efforts, reason):
    simulation = _simulation()
    _still_deck(simulation, 10)
    good = np.array([10.0, -9000.0, -2500.0])
    simulation.offer_command("pd", 0, [], good)
    simulation.step()
    for k in range(1, 10):
        rejection = simulation.offer_command("pd", k * DT_NS, names, efforts)
        assert rejection is not None and rejection.startswith(reason)
        assert simulation.commands.answered(k * DT_NS)
        record = simulation.step()
        if k * DT_NS <= 50_000_000:  # command_timeout 0.05 s: the good command is still in force
            assert record.source == "pd" and np.array_equal(record.effort, good)
        else:
            assert record.source == WATCHDOG and not record.effort.any()
    assert sum(simulation.commands.rejected.values()) == 9 and reason in simulation.commands.last_rejection
    assert simulation.watchdog_events == 1 and simulation.watchdog_steps == 4
    assert ("warning", "watchdog at t = 0.060000 s") in [(level, e[:26]) for level, e in simulation.events]


def test_command_stamped_ahead_of_sim_time_is_rejected_and_does_not_lock_out_later_ones():
    # A controller stamping wall time (no use_sim_time) sends stamps far ahead of /clock:
    # taken as the newest, such a stamp would keep every correctly stamped command out.
    simulation = _simulation()
    _still_deck(simulation, 2)
    wall_stamp = 1_797_000_000_000_000_000
    rejection = simulation.offer_command("pd", wall_stamp, [], [1.0, 2.0, 3.0])
    assert (
        rejection is not None
        and rejection.startswith("stamp ahead of sim time")
        and "use_sim_time" in rejection
    )
    assert simulation.commands.answered(0) and not simulation.commands.answered(DT_NS)
    assert simulation.commands.rejected["stamp ahead of sim time"] == 1
    assert simulation.step().source == WATCHDOG
    assert simulation.offer_command("pd", DT_NS, [], [4.0, 5.0, 6.0]) is None
    record = simulation.step()
    assert record.source == "pd" and np.array_equal(record.effort, [4.0, 5.0, 6.0])


def test_tip_wrench_stamped_ahead_of_sim_time_is_rejected():
    simulation = _simulation()
    _still_deck(simulation, 1)
    reason = simulation.offer_tip_wrench(DT_NS, "world", [0, 0, -1000.0], [0, 0, 0])
    assert reason is not None and "ahead of sim time" in reason and simulation.rejected_wrenches == 1
    assert simulation.last_wrench_rejection == reason
    free = _simulation()
    _still_deck(free, 1)
    for sim in (simulation, free):
        sim.offer_command("pd", 0, [], [0.0, 0.0, 0.0])
        sim.step()
    assert np.array_equal(simulation.q, free.q)  # the rejected wrench is not applied


def test_named_command_in_any_order_is_reordered():
    simulation = _simulation()
    _still_deck(simulation, 1)
    assert simulation.offer_command("pd", 0, ["elbow", "slew", "shoulder"], [3.0, 1.0, 2.0]) is None
    assert np.array_equal(simulation.step().effort, [1.0, 2.0, 3.0])


def test_watchdog_on_timeout_then_lifted_when_commands_resume():
    simulation = _simulation()
    _still_deck(simulation, 3)
    simulation.offer_command("pd", 0, [], [1.0, 2.0, 3.0])
    assert simulation.step(timed_out=True).source == WATCHDOG
    simulation.offer_command("pd", DT_NS, [], [4.0, 5.0, 6.0])
    record = simulation.step()
    assert (
        record.source == "pd"
        and np.array_equal(record.effort, [4.0, 5.0, 6.0])
        and not simulation.watchdog_active
    )
    assert any(level == "info" and "watchdog lifted" in e for level, e in simulation.events)


def test_hold_policy_is_gravity_compensation_plus_damping():
    simulation = _simulation(
        watchdog_policy="hold",
        hold_damping=4.0,
        initial_positions="shoulder=-0.7, elbow=0.2",
        initial_velocities="shoulder=0.1",
    )
    tilted = deck_sample(orientation_rpy=[0.1, -0.05, 0.0])
    _still_deck(simulation, 1, tilted)
    q, v = simulation.q.copy(), simulation.v.copy()
    record = simulation.step()
    arm = simulation.arm
    still = dict(orientation_rpy=[0.1, -0.05, 0.0])
    gravity = arm.bias(q, np.zeros(3), deck_sample(**still))
    assert np.allclose(record.effort, gravity - arm.mass_matrix(q) @ (4.0 * v), rtol=1e-12, atol=1e-9)
    # Held still: a stationary arm under gravity compensation does not accelerate.
    assert np.allclose(arm.forward_dynamics(q, np.zeros(3), gravity, deck_sample(**still)), 0, atol=1e-9)


def test_effort_saturated_at_urdf_limits_and_counted():
    simulation = _simulation()
    _still_deck(simulation, 1)
    simulation.offer_command("pd", 0, [], [7000.0, -30000.0, 100.0])
    record = simulation.step()
    assert record.saturated and np.array_equal(record.effort, [6000.0, -25000.0, 100.0])
    assert simulation.saturated_steps == 1


def test_non_finite_state_stops_and_keeps_the_last_state():
    simulation = _simulation()
    simulation.deck.add(0, deck_sample())
    simulation.deck.add(DT_NS // 2, deck_sample(linear_acceleration=[float("nan"), 0, 0]))
    simulation.deck.add(DT_NS, deck_sample())
    simulation.offer_command("pd", 0, [], [0.0, 0.0, 0.0])
    with pytest.raises(SimulationStopped, match="non-finite joint state at t = 0.010000 s"):
        simulation.step()
    assert simulation.t_ns == 0 and np.all(np.isfinite(simulation.q))


def test_joint_speed_above_its_limit_stops():
    simulation = _simulation(model="planar_1dof", payload_mass=1.0)
    _still_deck(simulation, 100)
    with pytest.raises(SimulationStopped, match="joint 'joint1' speed .* above its limit 20"):
        for k in range(100):
            simulation.offer_command("pd", k * DT_NS, [], [5000.0])
            simulation.step()


def test_position_limit_is_an_inelastic_stop():
    simulation = _simulation(initial_positions="elbow=1.49", initial_velocities="elbow=1.5")
    _still_deck(simulation, 5)
    for k in range(5):
        simulation.offer_command(
            "pd", k * DT_NS, [], simulation.arm.bias(simulation.q, np.zeros(3), deck_sample())
        )
        simulation.step()
    assert simulation.q[2] == 1.5 and simulation.v[2] == 0.0 and simulation.limit_stops >= 1


def test_tip_wrench_in_deck_frame_rotated_to_world():
    yawed = deck_sample(orientation_rpy=[0, 0, np.pi / 2])
    results = []
    for frame, force in (("deck", [100.0, 0, 0]), ("world", [0, 100.0, 0])):
        simulation = _simulation()
        _still_deck(simulation, 1, yawed)
        assert simulation.offer_tip_wrench(0, frame, force, [0, 0, 0]) is None
        simulation.offer_command("pd", 0, [], [0.0, 0.0, 0.0])
        simulation.step()
        results.append(simulation.q)
    assert np.allclose(results[0], results[1], rtol=0, atol=1e-15)
    assert _simulation().offer_tip_wrench(0, "tool0", [1, 0, 0], [0, 0, 0]) is not None


def test_switch_refuses_unknown_and_silent_controllers():
    simulation = _simulation()
    _still_deck(simulation, 2)
    ok, message = simulation.commands.select("lqr", 0)
    assert not ok and "not a configured controller" in message and simulation.commands.active == "pd"
    ok, message = simulation.commands.select("rlc", 0)
    assert not ok and "has sent no valid command" in message
    simulation.offer_command("pd", 0, [], [1.0, 1.0, 1.0])
    simulation.offer_command("rlc", 0, [], [2.0, 2.0, 2.0])
    ok, message = simulation.commands.select("rlc", 0)
    assert ok and "switched from 'pd' to 'rlc'" in message
    assert simulation.step().source == "rlc"


def test_reset_restores_the_initial_state_and_time_goes_on():
    simulation = _simulation(initial_positions="shoulder=-0.4")
    _still_deck(simulation, 3)
    simulation.offer_command("pd", 0, [], [0.0, 3000.0, 0.0])
    simulation.step()
    assert simulation.q[1] != -0.4
    simulation.reset()
    assert simulation.q[1] == -0.4 and not simulation.v.any() and simulation.t_ns == DT_NS


@pytest.mark.parametrize(
    "overrides, error, message",
    [
        (
            {"initial_positions": "wrist=0.1"},
            ParameterError,
            "parameter 'initial_positions': unknown joint 'wrist'",
        ),
        (
            {"initial_positions": "elbow=2.0"},
            ConfigurationError,
            "joint 'elbow' starts outside its URDF position limits",
        ),
        ({"initial_positions": "elbow=0.1, elbow=0.2"}, ParameterError, "joint 'elbow' is given twice"),
        (
            {"initial_velocities": "elbow=2.5"},
            ConfigurationError,
            "parameter 'initial_velocities': joint 'elbow' starts at 2.5, above its URDF speed limit 2",
        ),
        ({"dt": 0.000000003}, ParameterError, "parameter 'dt'"),
        (
            {"watchdog_policy": "hold", "hold_damping": 100.0},
            ParameterError,
            "parameter 'hold_damping': 100 1/s is too high for dt = 0.01 s: a damping held over each step needs "
            "hold_damping < 1/dt = 100",
        ),
        ({"controllers": " , "}, ParameterError, "parameter 'controllers': needs at least one"),
    ],
)
def test_bad_simulation_parameters_refused(overrides, error, message):
    with pytest.raises(error) as raised:
        _simulation(**overrides)
    assert message in str(raised.value)


def test_first_valid_answer_to_a_stamp_is_final():
    """A re-sent state may be answered twice; the step uses the first answer (determinism)."""
    simulation = _simulation()
    _still_deck(simulation, 1)
    assert simulation.offer_command("pd", 0, [], [1.0, 1.0, 1.0]) is None
    assert simulation.offer_command("pd", 0, [], [2.0, 2.0, 2.0]) is None
    assert np.array_equal(simulation.step().effort, [1.0, 1.0, 1.0])
    assert simulation.offer_command("pd", DT_NS, [], ["a", "b", "c"]).startswith("non-numeric effort")


def test_resolve_simulator_parameters_checks_the_parameters_together():
    assert resolve_simulator_parameters({"dt": 0.005})["dt"] == 0.005
    with pytest.raises(ConfigurationError, match="parameter 'dt'"):
        resolve_simulator_parameters({"dt": 0.001000001})
    with pytest.raises(ParameterError, match="active_controller"):
        resolve_simulator_parameters({"controllers": "pd", "active_controller": "rlc"})
    with pytest.raises(ParameterError, match="hold_damping"):
        resolve_simulator_parameters({"watchdog_policy": "hold", "hold_damping": 200.0})


def test_a_lockstep_switch_is_made_at_the_first_state_the_new_controller_answered():
    simulation = _simulation(active_controller="pd")
    names = simulation.arm.joint_names
    assert simulation.request_switch("rlc") is None and simulation.pending_switch == "rlc"
    simulation.offer_command("pd", 0, names, [0.0] * len(names))
    assert not simulation.answered()  # the controller switched to has not answered yet
    simulation.offer_command("rlc", 0, names, [0.0] * len(names))
    assert simulation.answered()
    accepted, _ = simulation.take_pending_switch()
    assert accepted and simulation.commands.active == "rlc" and simulation.take_pending_switch() is None
    accepted, _ = simulation.request_switch("unknown")  # decided at once: refused
    assert not accepted and simulation.commands.active == "rlc"


def test_refused_ship_motion_is_counted_in_the_status_and_the_rejections():
    simulation = _simulation()
    taken, reason = simulation.offer_ship_motion("odom", b"\x00\x01")
    assert not taken and reason.startswith("ship motion rejected:")
    status = simulation.status()
    assert status["rejected_ship_motion"] == 1 and status["t"] == "0.000000" and status["steps"] == 0
    assert ("ship motion message(s)", 1, reason) in simulation.rejections()


def test_a_reset_empties_the_command_delay_line():
    simulation = _simulation(command_delay_steps=1)
    _still_deck(simulation, 4)
    commands = [np.array([10.0 * k, -9000.0, -2500.0]) for k in range(1, 4)]
    applied = []
    for k, command in enumerate(commands):
        simulation.offer_command("pd", k * DT_NS, simulation.arm.joint_names, command)
        applied.append(simulation.step().effort)
        if k == 1:
            simulation.reset()  # the answer to the state before it is not applied after it
    np.testing.assert_array_equal(applied[0], commands[0])  # the first acts until one is a step old
    np.testing.assert_array_equal(applied[1], commands[0])
    np.testing.assert_array_equal(applied[2], commands[2])

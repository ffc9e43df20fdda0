"""Malformed, out-of-range, non-finite, wrongly stamped or framed, oversized and empty input
to the cores the nodes call for each message (hypothesis; settings profile in conftest).

The simulator's core (commands, ship motion, tip wrenches) and a controller's core
(/joint_states, setpoints, ship motion) are fed what a broken publisher could send: each
message is taken or refused as an independent rule says, each refusal is counted, and
nothing it publishes afterwards holds a NaN.
"""

import math

import numpy as np
import pytest
from geometry_msgs.msg import PointStamped
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from sensor_msgs.msg import JointState
from ship_motion_pkg.deck_cdr import odom_accel_cdr
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import ns_to_time

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulator_messages import joint_state_message
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation
from controllers_pkg.controller_core import ControllerCore, controller_parameters

pytestmark = pytest.mark.slow

JOINTS = ["slew", "shoulder", "elbow"]
DT_NS = 10_000_000
NOW_NS = 50 * DT_NS  # the simulator's time when the fuzzed input comes

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e308, -1e308, 5e-324, math.nan, math.inf, -math.inf]),
)
names = st.one_of(
    st.just([]),
    st.permutations(JOINTS),
    st.lists(st.sampled_from(JOINTS + ["wrist", "", "slew "]), max_size=5),
    st.lists(st.text(max_size=8), max_size=4),
)
# Stamps: the present, the past, ahead (a wall-clock publisher), the extremes of the type.
stamps = st.one_of(
    st.just(NOW_NS),
    st.integers(0, NOW_NS),
    st.integers(NOW_NS + 1, 2**31 * 10**9 - 1),
    st.sampled_from([0, NOW_NS - DT_NS, NOW_NS + 1, 2**31 * 10**9 - 1]),
)
efforts = st.one_of(st.lists(numbers, max_size=6), st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3))


class _Simulator:
    """One ArmSimulation at NOW_NS (stepped there with valid commands) for every example."""

    def __init__(self):
        params = resolve(SIMULATOR_PARAMETERS, {"controllers": "pd, rlc", "watchdog_policy": "hold"})
        self.sim = ArmSimulation(load_arm(params), params)
        self.deck_to(NOW_NS + DT_NS)
        while self.sim.t_ns < NOW_NS:
            self.sim.step(timed_out=True)  # the hold policy: the arm stays at rest

    def deck_to(self, t_ns):
        for k in range(0, 2 * (t_ns // DT_NS) + 1):
            self.sim.deck.add(k * DT_NS // 2, deck_sample())


_SIMULATOR = None


def simulator():
    global _SIMULATOR
    if _SIMULATOR is None:
        _SIMULATOR = _Simulator()
    return _SIMULATOR


def valid_command(controller, stamp, names, efforts, now):
    """The contract's rule (docs/interfaces.md) written out independently of the arbiter."""
    if controller not in ("pd", "rlc") or stamp > now:
        return False
    if len(efforts) != 3 or not all(math.isfinite(e) for e in efforts):
        return False
    return not names or sorted(names) == sorted(JOINTS)


def published_state_is_finite(sim):
    message = joint_state_message(sim)
    return all(math.isfinite(x) for x in [*message.position, *message.velocity, *message.effort])


_SETTINGS = settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@_SETTINGS
@given(st.sampled_from(["pd", "rlc", "ghost"]), stamps, names, efforts)
def test_the_simulator_takes_exactly_the_valid_commands_and_counts_the_rest(
    controller, stamp, names, efforts
):
    sim = simulator().sim
    before = sum(sim.commands.rejected.values())
    reason = sim.offer_command(controller, stamp, names, efforts)
    counted = sum(sim.commands.rejected.values()) - before
    assert (reason is None) == valid_command(controller, stamp, names, efforts, sim.t_ns), reason
    assert counted == (0 if reason is None else 1)
    # The state it then publishes is finite whatever was offered (a valid command is
    # saturated at the effort limits).
    step_from_rest(sim)
    assert published_state_is_finite(sim)


def step_from_rest(sim):
    """One step from the initial state (a reset keeps the time): examples stay independent."""
    sim.reset()
    for t in sim.stage_times():
        sim.deck.add(t, deck_sample())
    sim.step()


def _damaged(data, cut, flips):
    data = bytearray(data)
    for position, value in flips:
        if data:
            data[position % len(data)] = value
    return bytes(data[:cut]) if cut is not None else bytes(data)


ship_rows = st.lists(numbers, min_size=19, max_size=19) | st.builds(
    lambda rest: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, *rest],
    st.lists(st.floats(-1e3, 1e3), min_size=12, max_size=12),
)
damage = st.tuples(
    st.one_of(st.none(), st.integers(0, 400)),
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), max_size=4),
)
extra = st.one_of(st.just(b""), st.binary(max_size=64), st.just(b"\0" * (1 << 16)))


@_SETTINGS
@given(stamps, ship_rows, damage, damage, extra)
def test_ship_motion_of_any_bytes_is_taken_valid_or_refused_and_counted(
    stamp, row, odom_damage, accel_damage, tail
):
    sim = simulator().sim
    odom, accel = odom_accel_cdr(stamp, row)
    odom, accel = _damaged(odom, *odom_damage) + tail, _damaged(accel, *accel_damage)
    before = sim.rejected_ship_motion
    results = [sim.offer_ship_motion("odom", odom), sim.offer_ship_motion("accel", accel)]
    refused = [reason for _, reason in results if reason is not None]
    assert sim.rejected_ship_motion - before == len(refused)
    for taken, reason in results:
        assert not (taken and reason)
    if any(taken for taken, _ in results):
        # A sample taken is one a step can use: finite, unit quaternion (what the rule demands).
        newest = sim.deck.newest_ns
        sample = sim.deck.sample(newest)
        fields = ("position", "orientation_rpy", "linear_velocity", "angular_velocity")
        assert all(np.isfinite(np.concatenate([getattr(sample, f) for f in fields])))
    assert published_state_is_finite(sim)


@_SETTINGS
@given(
    stamps, st.sampled_from(["world", "deck", "", "map", "World"]), st.lists(numbers, min_size=6, max_size=6)
)
def test_tip_wrenches_are_taken_valid_or_refused_and_counted(stamp, frame, values):
    sim = simulator().sim
    before = sim.rejected_wrenches
    reason = sim.offer_tip_wrench(stamp, frame, values[:3], values[3:])
    valid = (
        frame in ("world", "deck")
        and stamp <= sim.t_ns
        and all(math.isfinite(x) and abs(x) <= 1e5 for x in values)
    )
    assert (reason is None) == valid, reason
    assert sim.rejected_wrenches - before == (0 if valid else 1)
    sim._wrenches.clear()  # the examples stay independent: nothing offered stays queued


class _Controller:
    def __init__(self, law):
        self.reports = []
        self.core = ControllerCore(
            law,
            resolve(controller_parameters(law), {"setpoint_frame": "joint", "setpoint": [0.0, 0.3, 0.2]}),
            report=lambda level, text, stamp: self.reports.append((level, text)),
        )
        self.core.on_confirmed(law)
        # A first state: setpoints are then resolved when offered, not held for the next one.
        self.core.answer(joint_state(0, JOINTS, [0.0, 0.3, 0.2], [0.0, 0.0, 0.0]))


_CONTROLLERS = {}


def controller(law):
    if law not in _CONTROLLERS:
        _CONTROLLERS[law] = _Controller(law)
    return _CONTROLLERS[law]


def joint_state(stamp, names, position, velocity):
    message = JointState(name=list(names))
    message.header.stamp = ns_to_time(stamp % (2**31 * 10**9))
    message.position, message.velocity = list(position), list(velocity)
    return message


# Found through the graph: a finite velocity too large to damp overflowed the safe command.
@example("pd", NOW_NS, JOINTS, [0.0, 0.3, 0.2], [1e308, 1e308, 1e308])
@_SETTINGS
@given(
    st.sampled_from(["pd", "ship_ff", "rlc"]),
    stamps,
    names,
    st.lists(numbers, max_size=5),
    st.lists(numbers, max_size=5),
)
def test_a_controller_answers_any_state_with_a_finite_command_or_refuses_and_counts_it(
    law, stamp, names, position, velocity
):
    made = controller(law)
    core = made.core
    before = dict(core.rejected)
    reports = len(made.reports)
    command = core.answer(joint_state(stamp, names, position, velocity))
    if command is None:
        assert core.rejected["joint_states"] == before.get("joint_states", 0) + 1
        assert len(made.reports) > reports  # said why
    else:
        assert all(math.isfinite(x) for x in command.effort), command.effort
        finite = all(math.isfinite(x) for x in [*position, *velocity])
        if not finite:  # answered with the gravity hold, counted as a faulted state
            assert core.rejected["faulted_states"] == before.get("faulted_states", 0) + 1


@_SETTINGS
@given(
    st.sampled_from(["deck", "world", "joint", "", "base_link"]), st.lists(numbers, min_size=3, max_size=3)
)
def test_point_setpoints_are_held_or_refused_and_counted(frame, point):
    core = controller("pd").core
    message = PointStamped()
    message.header.frame_id = frame
    message.point.x, message.point.y, message.point.z = point
    target = None if core.resolver.setpoint is None else np.array(core.resolver.setpoint.value)
    before = core.rejected["setpoint"]
    core.offer_point_setpoint(message)
    refused = core.rejected["setpoint"] - before
    assert refused in (0, 1)
    if frame not in ("deck", "world", "joint") or not all(map(math.isfinite, point)):
        assert refused == 1 or core._pending_setpoint is not None  # never taken as it is
    if refused and target is not None:
        assert np.array_equal(np.array(core.resolver.setpoint.value), target)  # the previous target stays
    command = core.answer(joint_state(NOW_NS, JOINTS, [0.0, 0.3, 0.2], [0.0, 0.0, 0.0]))
    assert command is not None and all(map(math.isfinite, command.effort))


@_SETTINGS
@given(names, st.lists(numbers, max_size=5))
def test_joint_setpoints_are_held_or_refused_and_counted(joint_names, positions):
    core = controller("rlc").core
    message = JointState(name=list(joint_names))
    message.position = list(positions)
    before = core.rejected["setpoint"]
    core.offer_joint_setpoint(message)
    refused = core.rejected["setpoint"] - before
    shaped = len(positions) == 3 and (not joint_names or sorted(joint_names) == sorted(JOINTS))
    if not shaped or not all(map(math.isfinite, positions)):
        assert refused == 1
    command = core.answer(joint_state(NOW_NS, JOINTS, [0.0, 0.3, 0.2], [0.0, 0.0, 0.0]))
    assert command is not None and all(map(math.isfinite, command.effort))


@_SETTINGS
@given(stamps, ship_rows, damage, extra)
def test_a_controller_refuses_ship_motion_it_cannot_read_and_counts_it(stamp, row, odom_damage, tail):
    core = controller("ship_ff").core
    odom, accel = odom_accel_cdr(stamp, row)
    before = core.rejected["ship_motion"]
    core.add_odom(_damaged(odom, *odom_damage) + tail)
    core.add_accel(accel)
    assert core.rejected["ship_motion"] - before in (0, 1, 2)
    command = core.answer(joint_state(stamp, JOINTS, [0.0, 0.3, 0.2], [0.0, 0.0, 0.0]))
    assert command is not None and all(map(math.isfinite, command.effort)), command

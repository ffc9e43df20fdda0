"""Controller benchmarks: one `update` of each control law on the 3-DOF arm with
the 500 lb payload, fed a sea state 5 deck sample per step, target <= 100 us so a 1 kHz
loop leaves room for DDS; plus a world-frame setpoint's per-step inverse kinematics.

The speed targets (the paper's scenario at >= 200x real time in process, ~50 us of
CPU per 10 ms step for everything) need the controller's whole per-state path cheap:
ControllerCore.answer_state (what the in-process runner calls; a deck sample given per
state as the runner does, dropped by the controllers that do not use it) for each law,
target <= 5 us for pd, and ControllerCore.answer (the node's: /joint_states message in,
command message out) for pd."""

from array import array

import numpy as np
from arm_dynamics_pkg import load_arm
from sensor_msgs.msg import JointState
from ship_motion_pkg import deck_motion
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import ns_to_time

from controllers_pkg.controller_core import ControllerCore, controller_parameters
from controllers_pkg.laws import CONTROLLER_NAMES, make_law
from controllers_pkg.setpoints import Setpoint, SetpointResolver
from bench._timing import best_per_call

DT = 0.01
WARM_UP = 2500  # steps: fills the RLC memories (T_d = 6 s) and the period estimator's lags
MEASURED = 500
REPEATS = 5


def _states(steps):
    """A slowly moving arm near the setpoint and the sea state 5 deck it is on."""
    motion = deck_motion({"sea_state": 5}, np.arange(steps) * DT)
    samples = [motion.sample(i) for i in range(steps)]
    k = np.arange(steps)[:, None]
    q = np.array([0.0, 0.3, 0.2]) + 0.01 * np.sin(0.05 * k * np.array([1.0, 1.3, 1.7]))
    v = 0.01 * 0.05 / DT * np.array([1.0, 1.3, 1.7]) * np.cos(0.05 * k * np.array([1.0, 1.3, 1.7]))
    return q, v, samples


def run():
    arm = load_arm({"payload_mass": 226.8})
    total = WARM_UP + REPEATS * MEASURED
    q, v, ships = _states(total)
    rows = []
    for name in CONTROLLER_NAMES:
        law = make_law(name, {}, arm)
        law.set_target(q[0])
        for k in range(WARM_UP):
            law.update(k * DT, q[k], v[k], ships[k])
        cost = best_per_call(
            lambda k: law.update(k * DT, q[k], v[k], ships[k]), MEASURED, first=WARM_UP, repeats=REPEATS
        )
        rows.append(
            {
                "name": f"{name} update",
                "value": cost * 1e6,
                "unit": "us",
                "target": "<= 100 us",
                "note": "ControlLaw.update, 3-DOF arm, 500 lb payload, sea state 5 deck sample",
            }
        )
    rows += _core_rows(q, v, ships)
    resolver = SetpointResolver(arm)
    resolver.request(Setpoint("world", arm.tip_position(q[0], ships[0])), q[0], ships[0])
    cost = best_per_call(lambda k: resolver.joint_target(ships[k]), MEASURED, first=1, repeats=REPEATS)
    rows.append(
        {
            "name": "world setpoint re-solve",
            "value": cost * 1e6,
            "unit": "us",
            "target": "",
            "note": "per-step IK of a world-frame tip target on the moving deck (added to the law's update)",
        }
    )
    return rows


def _core(name, target):
    values = resolve(
        controller_parameters(name),
        {"payload_mass": 226.8, "setpoint_frame": "joint", "setpoint": target.tolist()},
    )
    core = ControllerCore(name, values)
    core.on_confirmed(name)
    return core


def _core_rows(q, v, ships):
    period_ns = round(DT * 1e9)
    q, v = list(q), list(v)  # one array per state, as the runner copies the simulator's
    rows = []
    for name in CONTROLLER_NAMES:
        core = _core(name, q[0])

        def answer_state(k, core=core):
            core.add_deck_sample(k * period_ns, ships[k])
            core.answer_state(k * period_ns, q[k], v[k])

        for k in range(WARM_UP):
            answer_state(k)
        cost = best_per_call(answer_state, MEASURED, first=WARM_UP, repeats=REPEATS)
        rows.append(
            {
                "name": f"{name} answer_state",
                "value": cost * 1e6,
                "unit": "us",
                "target": "<= 5 us" if name == "pd" else "",
                "note": "ControllerCore.answer_state + add_deck_sample per state (in process), joint setpoint, "
                "active, 3-DOF arm, 500 lb payload, sea state 5",
            }
        )
    core = _core("pd", q[0])
    states = []
    for k, (position, velocity) in enumerate(zip(q, v)):  # as rclpy gives float64[]: array.array
        state = JointState(
            name=list(core.joint_names), position=array("d", position), velocity=array("d", velocity)
        )
        state.header.stamp = ns_to_time(k * period_ns)
        states.append(state)
    for k in range(WARM_UP):
        core.answer(states[k])
    cost = best_per_call(lambda k: core.answer(states[k]), MEASURED, first=WARM_UP, repeats=REPEATS)
    rows.append(
        {
            "name": "pd answer",
            "value": cost * 1e6,
            "unit": "us",
            "target": "",
            "note": "ControllerCore.answer: /joint_states message in, command message out (the node's path "
            "without DDS), pd, joint setpoint",
        }
    )
    return rows


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:28} {row['value']:8.1f} {row['unit']}  {row['target']}")

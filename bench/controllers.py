"""Controller benchmarks (issue 5): one `update` of each control law on the 3-DOF arm with
the 500 lb payload, fed a sea state 5 deck sample per step, target <= 100 us so a 1 kHz
loop leaves room for DDS; plus a world-frame setpoint's per-step inverse kinematics."""

import numpy as np
from arm_dynamics_pkg import load_arm
from ship_motion_pkg import deck_motion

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
        cost = best_per_call(lambda k: law.update(k * DT, q[k], v[k], ships[k]), MEASURED, first=WARM_UP, repeats=REPEATS)
        rows.append({"name": f"{name} update", "value": cost * 1e6, "unit": "us", "target": "<= 100 us",
                     "note": "ControlLaw.update, 3-DOF arm, 500 lb payload, sea state 5 deck sample"})
    resolver = SetpointResolver(arm)
    resolver.request(Setpoint("world", arm.tip_position(q[0], ships[0])), q[0], ships[0])
    cost = best_per_call(lambda k: resolver.joint_target(ships[k]), MEASURED, first=1, repeats=REPEATS)
    rows.append({"name": "world setpoint re-solve", "value": cost * 1e6, "unit": "us", "target": "",
                 "note": "per-step IK of a world-frame tip target on the moving deck (added to the law's update)"})
    return rows


if __name__ == "__main__":
    for row in run():
        print(f"{row['name']:28} {row['value']:8.1f} {row['unit']}  {row['target']}")

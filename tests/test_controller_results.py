"""The results table of issue 5, point 4, over short runs: sea state 5 (H1/3 = 7 ft,
T = 6 s), 500 lb payload, tip held still relative to the deck.

The closed loop is the simulator's own core (ArmSimulation: RK4 at dt = 0.01 s on the
exact moving-base dynamics, effort limits) fed with deck_motion of the packaged
scenario and a control law from make_law, in lockstep order: state at t_k, command
stamped t_k, applied over [t_k, t_k+1]. (A stand-in until the in-process runner of
bringup_scripts exists; it composes the same pieces.)

Errors are the tip's displacement in the deck frame from its target, horizontal
(deck x-y) and vertical (deck z), in inches as the paper reports them.
"""
import numpy as np
import pytest

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation
from bringup_scripts.scenario import load_scenario, node_parameters
from controllers_pkg.arm_terms import deck_tip_position
from controllers_pkg.deck_estimation import ImuDeckEstimator
from controllers_pkg.laws import make_law
from controllers_pkg.setpoints import Setpoint, SetpointResolver
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.parameters import SEA_STATE_PARAMETERS
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import seconds_to_ns

INCH = 0.0254
DT = 0.01
HOLD = np.array([0.0, 0.3, 0.2])  # boom 17 deg aft of vertical, forearm 11 deg up: tip 2.7 m out
# An MRU-class motion sensor: per-sample noise at 200 Hz, constant biases, 20 ms latency.
IMU = {"imu_accel_noise": 0.02, "imu_gyro_noise": 0.002, "imu_accel_bias": [0.02, -0.01, 0.03],
       "imu_gyro_bias": [0.001, -0.0005, 0.0008], "imu_latency": 0.02}
IMU_RATE = 200.0


def sea(scenario, **changes):
    parameters = load_scenario(scenario)
    values = node_parameters(parameters, "sea_state", {spec.name for spec in SEA_STATE_PARAMETERS})
    return resolve(SEA_STATE_PARAMETERS, {**values, **changes})


def tip_errors(scenario, controller, duration, settle, imu=None, params=None):
    """(horizontal, vertical) deck-frame tip errors [m] over [settle, duration]."""
    arm = load_arm({"payload_mass": 226.8})
    sim = ArmSimulation(arm, resolve(SIMULATOR_PARAMETERS, {
        "payload_mass": 226.8, "dt": DT, "controllers": controller, "active_controller": controller,
        "initial_positions": ", ".join(f"{n}={q}" for n, q in zip(arm.joint_names, HOLD))}))
    law = make_law(controller, {"dt": DT, **(params or {})}, arm)
    target_point = deck_tip_position(arm, HOLD)
    SetpointResolver(arm).request(Setpoint("deck", target_point), HOLD, accept=law.set_target)
    sea_values = sea(scenario, **(IMU if imu else {}))
    model = DeckMotionModel.from_parameters(sea_values)
    steps = int(round(duration / DT))
    grid = np.arange(2 * steps + 1) * DT / 2
    motion = model.evaluate(grid)
    for i, t in enumerate(grid):
        sim.deck.add(seconds_to_ns(t), motion.sample(i))
    measured = motion
    if imu:  # the law sees the deck only through the IMU, as the node with ship_source imu does
        imu_times = np.arange(int(round(duration * IMU_RATE)) + 1) / IMU_RATE
        readings = ImuModel.from_parameters(sea_values).read(model, imu_times)
        estimator = ImuDeckEstimator(sea_values["gravity"], 3.0)
        estimates = [estimator.update(*r) for r in zip(imu_times, readings.orientation, readings.angular_velocity,
                                                         readings.specific_force)]
        per_step = int(round(IMU_RATE * DT))
    errors = []
    for k in range(steps):
        t = k * DT
        ship = estimates[k * per_step] if imu else measured.sample(2 * k)
        torque = law.update(t, sim.q, sim.v, ship)
        assert law.last_fault is None
        sim.offer_command(controller, sim.t_ns, arm.joint_names, torque.tolist())
        sim.step()
        if t + DT >= settle:
            errors.append(deck_tip_position(arm, sim.q) - target_point)
    assert sim.watchdog_steps == 0 and sim.saturated_steps == 0
    errors = np.array(errors)
    return np.hypot(errors[:, 0], errors[:, 1]), np.abs(errors[:, 2])


def summary(errors):
    """(rms horizontal, rms vertical, max horizontal, max vertical) in inches."""
    horizontal, vertical = errors
    rms = lambda e: np.sqrt(np.mean(e ** 2)) / INCH
    return np.array([rms(horizontal), rms(vertical), horizontal.max() / INCH, vertical.max() / INCH])


def table(title, rows):
    lines = [title, f"{'controller':<22}{'rms h':>9}{'rms v':>9}{'max h':>9}{'max v':>9}  [inch]"]
    lines += [f"{name:<22}" + "".join(f"{x:9.4f}" for x in row) for name, row in rows.items()]
    print("\n" + "\n".join(lines))


def test_regular_waves_pd_exceeds_an_inch_and_rlc_cuts_it_tenfold():
    # 60 s = 10 wave periods; the last 2 are scored (RLC learns at 1 - k_r = 0.5 per period).
    rows = {name: summary(tip_errors("sea_state_5_regular", name, 60.0, 48.0)) for name in ("pd", "rlc")}
    table("sea state 5, regular waves (T = 6 s), last 12 s of 60 s", rows)
    assert rows["pd"][2] > 1.0 and rows["pd"][3] > 1.0  # the paper: horizontal and vertical error > 1 inch
    assert np.all(rows["pd"] / rows["rlc"] >= 10.0)  # the paper: "by over an order of magnitude"


@pytest.fixture(scope="module")
def irregular():
    # 200 s: the adaptive estimate needs period_max (20 s) of lags, then some periods of averages;
    # 60 … 200 s (about 20 wave periods) are scored.
    runs = {name: summary(tip_errors("sea_state_5_irregular", name, 200.0, 60.0))
            for name in ("pd", "rlc", "adaptive_rlc", "ship_ff")}
    runs["ship_ff + IMU, 20 ms"] = summary(tip_errors("sea_state_5_irregular", "ship_ff", 200.0, 60.0, imu=True))
    table("sea state 5, irregular Bretschneider waves, 60-200 s", runs)
    print("PD / controller:", {name: np.round(runs["pd"] / row, 2).tolist() for name, row in runs.items()})
    return runs


def test_irregular_waves_fixed_delay_rlc_gains_far_less(irregular):
    ratio = irregular["pd"] / irregular["rlc"]
    assert np.all(ratio < 3.0)  # nowhere near the tenfold of regular waves (the paper's Figs. 8-9)


def test_irregular_waves_adaptive_rlc_beats_rlc(irregular):
    assert np.all(irregular["adaptive_rlc"][:2] < irregular["rlc"][:2])  # rms, horizontal and vertical
    assert np.all(irregular["adaptive_rlc"][:2] < irregular["pd"][:2])


def test_irregular_waves_ship_ff_stays_tenfold_below_pd_also_through_a_noisy_late_imu(irregular):
    for name in ("ship_ff", "ship_ff + IMU, 20 ms"):
        assert np.all(irregular["pd"] / irregular[name] >= 10.0), name

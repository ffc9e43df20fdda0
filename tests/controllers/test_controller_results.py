"""The controllers' results table (docs/validation.md) over short runs: sea state 5 (H1/3 = 7 ft,
T = 6 s), 500 lb payload, tip held still relative to the deck.

Each run is the packaged scenario through the in-process runner (bringup_scripts:
sea_state's samples, the simulator's core at RK4 dt = 0.01 s on the exact moving-base
dynamics with effort limits, the controller node's core, in lockstep order), with the
arm started at HOLD and the controller given the deck-frame setpoint of the tip there.

Errors are the tip's displacement in the deck frame from its target, horizontal
(deck x-y) and vertical (deck z), in inches as the paper reports them.
"""

import numpy as np
import pytest

from arm_dynamics_pkg import load_arm
from bringup_scripts.inprocess_runner import run_scenario, sea_state_feed
from bringup_scripts.scenario import load_scenario
from controllers_pkg.arm_terms import deck_tip_position

pytestmark = pytest.mark.slow  # minutes of sim time per law

INCH = 0.0254
DT = 0.01  # the scenarios' step
HOLD = np.array([0.0, 0.3, 0.2])  # boom 17 deg aft of vertical, forearm 11 deg up: tip 2.7 m out
# An MRU-class motion sensor: per-sample noise at the scenarios' 200 Hz, constant biases, 20 ms latency.
IMU = {
    "imu_accel_noise": 0.02,
    "imu_gyro_noise": 0.002,
    "imu_accel_bias": [0.02, -0.01, 0.03],
    "imu_gyro_bias": [0.001, -0.0005, 0.0008],
    "imu_latency": 0.02,
}


def tip_errors(scenario, controller, duration, settle, imu=False, params=None, sea=None):
    """(horizontal, vertical) deck-frame tip errors [m] over the states after `settle` s;
    `sea`: a kept SeaStateFeed of `scenario` to share the sea state between runs."""
    arm = load_arm({"payload_mass": 226.8})
    target_point = deck_tip_position(arm, HOLD)
    parameters = load_scenario(scenario)
    parameters["simulator"]["initial_positions"] = ", ".join(
        f"{n}={q}" for n, q in zip(arm.joint_names, HOLD)
    )
    parameters[controller] = {"setpoint_frame": "deck", "setpoint": target_point.tolist(), **(params or {})}
    if imu:  # the law sees the deck only through the IMU
        parameters["sea_state"].update(IMU)
        parameters[controller]["ship_source"] = "imu"
    result = run_scenario(parameters, duration, schedule=[(0.0, controller)], sea=sea)
    assert set(result.source) == {controller} and not result.saturated.any() and result.stopped is None
    assert not [e for e in result.events if e.level != "info"], result.events  # no safe command, no refusal
    scored = np.round(result.t / DT) >= round(settle / DT)
    errors = result.tip_deck[scored] - target_point
    return np.hypot(errors[:, 0], errors[:, 1]), np.abs(errors[:, 2])


def summary(errors):
    """(rms horizontal, rms vertical, max horizontal, max vertical) in inches."""
    horizontal, vertical = errors
    rms = lambda e: np.sqrt(np.mean(e**2)) / INCH
    return np.array([rms(horizontal), rms(vertical), horizontal.max() / INCH, vertical.max() / INCH])


def table(title, rows):
    lines = [title, f"{'controller':<22}{'rms h':>9}{'rms v':>9}{'max h':>9}{'max v':>9}  [inch]"]
    lines += [f"{name:<22}" + "".join(f"{x:9.4f}" for x in row) for name, row in rows.items()]
    print("\n" + "\n".join(lines))


def test_regular_waves_pd_exceeds_an_inch_and_rlc_cuts_it_tenfold():
    # 60 s = 10 wave periods; the last 2 are scored (RLC learns at 1 - k_r = 0.5 per period).
    sea = sea_state_feed("sea_state_5_regular", keep=True)
    rows = {
        name: summary(tip_errors("sea_state_5_regular", name, 60.0, 48.0, sea=sea)) for name in ("pd", "rlc")
    }
    table("sea state 5, regular waves (T = 6 s), last 12 s of 60 s", rows)
    assert rows["pd"][2] > 1.0 and rows["pd"][3] > 1.0  # the paper: horizontal and vertical error > 1 inch
    assert np.all(rows["pd"] / rows["rlc"] >= 10.0)  # the paper: "by over an order of magnitude"


@pytest.fixture(scope="module")
def irregular():
    # 200 s: the adaptive estimate needs period_max (20 s) of lags, then some periods of averages;
    # 60 … 200 s (about 20 wave periods) are scored.
    sea = sea_state_feed("sea_state_5_irregular", keep=True)
    runs = {
        name: summary(tip_errors("sea_state_5_irregular", name, 200.0, 60.0, sea=sea))
        for name in ("pd", "rlc", "adaptive_rlc", "ship_ff")
    }
    del sea
    runs["ship_ff + IMU, 20 ms"] = summary(
        tip_errors("sea_state_5_irregular", "ship_ff", 200.0, 60.0, imu=True)
    )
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

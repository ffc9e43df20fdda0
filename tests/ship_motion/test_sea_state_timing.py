"""sea_state's timing against /clock: the look-ahead bound (a lockstep model of the
simulator and the node itself) and a /clock that goes back (a new simulator, a loop)."""

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from shipsim_common import qos
from shipsim_common.parameter_spec import ParameterError, resolve
from shipsim_common.stamps import NS_PER_S, ns_to_time, seconds_to_ns, time_to_ns

from conftest import python_module, wait_for
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import BLOCK, GridSampler
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.lookahead import check_lookahead, top_up_end
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

DEPTH = qos.SHIP_MOTION.depth


def lockstep_steps(dt, publish_rate, lookahead, steps):
    """Steps a model of the simulator makes against the top-up rule before it stalls.

    sea_state publishes 0 .. lookahead before any clock. The simulator at t publishes
    /clock t once it has the sample at t + dt or samples on both sides of it
    (DeckTrajectory.covers); sea_state tops up on that /clock (top_up_end); the
    controller answers and the simulator steps to t + dt."""
    dt_ns, period_ns, lookahead_ns = (
        seconds_to_ns(dt),
        int(round(NS_PER_S / publish_rate)),
        seconds_to_ns(lookahead),
    )
    published_to = lookahead_ns // period_ns * period_ns
    t = 0
    for step in range(steps):
        need = t + dt_ns
        if not (need % period_ns == 0 and need <= published_to) and not need < published_to:
            return step
        end = top_up_end(published_to, t, lookahead_ns, period_ns)  # on /clock t
        if end is not None:
            published_to = max(published_to, end // period_ns * period_ns)
        t = need
    return steps


@pytest.mark.parametrize(
    "dt, publish_rate",
    [
        (0.01, 200.0),
        (0.01, 30.0),
        (0.003, 1000.0),
        (0.05, 7.0),
        (0.01, 100.0),
        (0.01, 1000.0),
        (0.02, 1000.0),
        (0.01, 300.0),
    ],
)
def test_no_lookahead_allowed_stops_the_lockstep_and_zero_does(dt, publish_rate):
    shortest = max(4 * dt, 2 * dt + 1.0 / publish_rate)
    params = {"dt": dt, "publish_rate": publish_rate}
    check_lookahead({**params, "lookahead": shortest}, DEPTH)  # the bound itself is allowed
    for lookahead in shortest * np.array([1.0, 1.01, 1.13, 1.5, 1.99, 2.7, 5.0]):
        assert lockstep_steps(dt, publish_rate, lookahead, 3000) == 3000, lookahead
    # lookahead 0 (the deadlock reported): no first step, and it is refused
    assert lockstep_steps(dt, publish_rate, 0.0, 3000) == 0
    with pytest.raises(ParameterError, match=r"parameter 'lookahead': 0 s .* lookahead >= "):
        check_lookahead({**params, "lookahead": 0.0}, DEPTH)


def test_the_bound_is_needed_somewhere():
    # Just under 4 dt at a fast publish rate, the model does stall (the reviewed case).
    assert lockstep_steps(0.01, 1000.0, 0.025, 3000) < 3000


def test_lookahead_bounds_name_the_parameter_and_the_limit():
    params = resolve(SEA_STATE_PARAMETERS, {"publish_rate": 200.0, "dt": 0.01, "lookahead": 0.0399})
    with pytest.raises(
        ParameterError, match=r"'lookahead'.*max\(4 dt, 2 dt \+ 1/publish_rate\) = 0.04 s.*>= 0.04 s"
    ) as error:
        check_lookahead(params, DEPTH)
    assert "\n" not in str(error.value)
    # The QoS history: (depth - 1) periods ahead plus the sample at the clock fit, one more does not.
    check_lookahead({**params, "lookahead": (DEPTH - 1) / 200.0}, DEPTH)
    with pytest.raises(
        ParameterError, match=rf"'lookahead'.*more than the {DEPTH}.*<= {(DEPTH - 1) / 200.0:g} s"
    ):
        check_lookahead({**params, "lookahead": DEPTH / 200.0}, DEPTH)


NOISY = resolve(
    SEA_STATE_PARAMETERS,
    {"component_count": 20, "imu_accel_noise": 0.05, "imu_gyro_noise": 0.01, "publish_rate": 100.0},
)


def _sampler():
    return GridSampler(DeckMotionModel.from_parameters(NOISY), ImuModel.from_parameters(NOISY), 10_000_000)


def test_a_restarted_sampler_repeats_the_motion_and_the_imu_noise_only_from_the_first_block():
    # What the node's /clock-back warning claims: the deck motion's bits come back at any
    # block; the IMU noise stream restarts, so its bits come back only in block 0.
    first_pass = _sampler().blocks(0, 2 * BLOCK - 1)
    again_0 = _sampler().blocks(20, BLOCK - 1)[0][0]
    np.testing.assert_array_equal(again_0.imu, first_pass[0][0].imu)
    again_1 = _sampler().blocks(BLOCK + 20, 2 * BLOCK - 1)[0][0]
    np.testing.assert_array_equal(again_1.deck, first_pass[1][0].deck)
    np.testing.assert_array_equal(again_1.imu[:, :4], first_pass[1][0].imu[:, :4])  # orientation: no noise
    assert not np.any(again_1.imu[:, 4:] == first_pass[1][0].imu[:, 4:])


@pytest.mark.parametrize(
    "args, bound", [(["-p", "lookahead:=0.0"], "0.04"), (["-p", "dt:=0.05", "-p", "lookahead:=0.1"], "0.2")]
)
def test_a_lookahead_too_short_for_the_simulator_stops_the_node_with_one_line(spawn, args, bound):
    proc = spawn(
        python_module("ship_motion_pkg.sea_state_node", "--ros-args", "-p", "component_count:=5", *args),
        name="short_lookahead",
    )
    assert proc.wait(timeout=30) != 0
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert len(lines) == 1 and "'lookahead'" in lines[0] and f">= {bound} s" in lines[0], lines


def test_a_clock_going_back_restarts_the_samples_at_the_new_time(ros_node, spawn):
    node, executor = ros_node
    received = {Odometry: {}, Imu: {}}  # stamp [ns] -> every message received with it

    def store(kind):
        return lambda message: received[kind].setdefault(time_to_ns(message.header.stamp), []).append(message)

    node.create_subscription(Odometry, "/ship/odom", store(Odometry), qos.SHIP_MOTION)
    node.create_subscription(Imu, "/ship/imu", store(Imu), qos.SHIP_MOTION)
    clock = node.create_publisher(Clock, "/clock", qos.CLOCK)
    proc = spawn(
        python_module(
            "ship_motion_pkg.sea_state_node",
            "--ros-args",
            "-p",
            "component_count:=20",
            "-p",
            "publish_rate:=100.0",
            "-p",
            "lookahead:=0.5",
            "-p",
            "imu_accel_noise:=0.05",
            "-p",
            "imu_gyro_noise:=0.01",
        ),
        name="sea_state",
    )
    period = 10_000_000

    def copies(first_ms, last_ms):
        return [len(received[Odometry].get(k * period, [])) for k in range(first_ms // 10, last_ms // 10 + 1)]

    def spin_until(predicate, timeout):
        return wait_for(lambda: executor.spin_once(timeout_sec=0.02) or predicate(), timeout, interval=0.0)

    assert spin_until(lambda: min(copies(0, 500)) >= 1 and clock.get_subscription_count() > 0, 30.0), (
        proc.output()
    )
    # A run from 0 to 1 s: topped up at 0.3, 0.6 and 0.9 s (0.2 s left) to 0.8, 1.1, 1.4 s, each sample once.
    for k in range(11):
        clock.publish(Clock(clock=ns_to_time(k * 100_000_000)))
    assert spin_until(lambda: min(copies(0, 1400)) >= 1, 10.0), proc.output()
    assert max(copies(0, 1400)) == 1

    clock.publish(Clock(clock=ns_to_time(200_000_000)))  # a new run, or a replay looping: 0.2 .. 0.7 s again
    assert spin_until(lambda: min(copies(200, 700)) >= 2, 10.0), proc.output()
    clock.publish(Clock(clock=ns_to_time(500_000_000)))  # ... going on from there: topped up to 1.0 s
    assert spin_until(lambda: min(copies(200, 1000)) >= 2, 10.0), proc.output()
    spin_until(lambda: False, 0.3)
    assert copies(0, 190) == [1] * 20 and copies(1010, 1400) == [1] * 40 and max(copies(1410, 1500)) == 0
    # The same bits again: grid index 20 is in the first block, where the IMU noise repeats too.
    for kind in (Odometry, Imu):
        for stamp in range(200_000_000, 1_000_000_001, period):
            first, second = received[kind][stamp][:2]
            assert first == second, (kind.__name__, stamp)
    warnings = [line for line in proc.output().splitlines() if "/clock went back" in line]
    assert len(warnings) == 1 and "1.000000 s to 0.200000 s" in warnings[0], proc.output()
    assert proc.popen.poll() is None

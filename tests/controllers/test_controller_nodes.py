"""Controller nodes (and their bad input): one command per state with its stamp,
the active flag, the stamp-keyed deck buffer, NaN and setpoint refusals on /diagnostics,
parameter refusals at start."""

import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String

from arm_dynamics_pkg import load_arm
from conftest import python_module, wait_for
from controllers_pkg.controller_core import ControllerCore, controller_parameters
from controllers_pkg.deck_estimation import ImuDeckEstimator
from controllers_pkg.laws import make_law
from ship_motion_pkg.deck_messages import imu_message, messages_to_sample, sample_to_messages
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.imu_model import ImuModel
from shipsim_common import qos
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import ns_to_time, seconds_to_ns, time_to_ns

JOINTS = ["slew", "shoulder", "elbow"]
TARGET = [0.0, 0.3, 0.2]
REGULAR = {
    "motion_model": "regular",
    "regular_amplitudes": [0.3, 0.2, 1.0, 0.05, 0.05, 0.01],
    "regular_periods": [6.0] * 6,
}


class Probe:
    """The rest of the graph, in the test process: publishes states, ship motion, selections."""

    def __init__(self, controller):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("controller_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.commands, self.diagnostics = [], []
        self.state_pub = self.node.create_publisher(JointState, "/joint_states", qos.STATE)
        self.point_pub = self.node.create_publisher(PointStamped, "/arm/setpoint", qos.STATE)
        self.joints_pub = self.node.create_publisher(JointState, "/arm/setpoint_joints", qos.STATE)
        self.select_pub = self.node.create_publisher(String, "/arm/active_controller", qos.LATCHED)
        self.odom_pub = self.node.create_publisher(Odometry, "/ship/odom", qos.SHIP_MOTION)
        self.accel_pub = self.node.create_publisher(AccelStamped, "/ship/accel", qos.SHIP_MOTION)
        self.command_topic = f"/controllers/{controller}/joint_torque"
        self.node.create_subscription(JointState, self.command_topic, self.commands.append, qos.STATE)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, qos.STATE)

    def close(self):
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def spin_until(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while not predicate() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
        return predicate()

    def connected(self, timeout=30.0):
        """True once the controller subscribes to our states and publishes its command."""
        return self.spin_until(
            lambda: (
                self.state_pub.get_subscription_count() > 0
                and self.node.count_publishers(self.command_topic) > 0
            ),
            timeout,
        )

    def state(self, t, q, v=(0.0, 0.0, 0.0)):
        """Publish /joint_states at t [s]; return the command answering it."""
        stamp = ns_to_time(seconds_to_ns(t))
        before = len(self.commands)
        self.state_pub.publish(
            JointState(
                header=Header(stamp=stamp),
                name=JOINTS,
                position=[float(x) for x in q],
                velocity=[float(x) for x in v],
            )
        )
        assert self.spin_until(lambda: len(self.commands) > before, 10.0), "no command for the state"
        answer = self.commands[-1]
        assert time_to_ns(answer.header.stamp) == seconds_to_ns(t) and list(answer.name) == JOINTS
        return np.array(answer.effort)

    def diagnostic(self, words, timeout=5.0):
        """The first /diagnostics status whose message contains `words`, or None."""

        def find():
            return next((s for m in self.diagnostics for s in m.status if words in s.message), None)

        self.spin_until(lambda: find() is not None, timeout)
        return find()


@pytest.fixture
def probe():
    created = []

    def make(controller):
        created.append(Probe(controller))
        return created[-1]

    yield make
    for p in created:
        p.close()


def test_bad_parameters_refuse_start_with_the_name_and_range(spawn):
    node = spawn(
        python_module("controllers_pkg.rlc_node", "--ros-args", "-p", "learning_gain:=3.0"), name="rlc"
    )
    assert node.wait(timeout=60) == 2
    lines = node.output().strip().splitlines()
    assert lines[-1].startswith("rlc_node.py: parameter 'learning_gain'") and "(0, 1]" in lines[-1]
    node = spawn(
        python_module(
            "controllers_pkg.pd_node",
            "--ros-args",
            "-p",
            "setpoint_frame:=deck",
            "-p",
            "setpoint:=[6.0, 0.0, 0.0]",
        ),
        name="pd",
    )
    assert node.wait(timeout=60) == 2
    assert "parameter 'setpoint'" in node.output() and "out of reach" in node.output()
    node = spawn(
        python_module(
            "controllers_pkg.ship_ff_node",
            "--ros-args",
            "-p",
            "ship_source:=imu",
            "-p",
            "setpoint_frame:=world",
            "-p",
            "setpoint:=[1.0, 0.0, 2.0]",
        ),
        name="ship_ff",
    )
    assert node.wait(timeout=60) == 2
    assert "parameter 'setpoint_frame'" in node.output() and "use odom_accel" in node.output()


def test_pd_node_answers_every_state_and_integrates_only_while_active(spawn, probe):
    node = spawn(
        python_module(
            "controllers_pkg.pd_node",
            "--ros-args",
            "-p",
            "integral_time:=1.0",
            "-p",
            "setpoint_frame:=joint",
            "-p",
            f"setpoint:={TARGET}",
        ),
        name="pd",
    )
    p = probe("pd")
    assert p.connected(), node.output()
    assert wait_for(lambda: "waiting for /joint_states" in node.output(), 10)
    time.sleep(0.5)
    assert node.output().count("waiting for /joint_states") == 1  # said once, then quiet

    law = make_law("pd", {"integral_time": 1.0}, load_arm({}))
    law.set_target(TARGET)
    q = np.array(TARGET) + np.array([0.01, -0.02, 0.03])
    inactive = [p.state(0.01 * k, q) for k in range(4)]
    law.start(0.0, q, np.zeros(3))
    expected = law.update(0.0, q, np.zeros(3))
    for command in inactive:  # held at start: no integral builds up
        assert np.allclose(command, expected, rtol=1e-12)

    p.select_pub.publish(String(data="pd"))
    assert wait_for(lambda: "pd: active" in node.output(), 10), node.output()
    active = [p.state(0.04 + 0.01 * k, q) for k in range(5)]
    growth = np.diff(np.array(active), axis=0)
    assert np.all(np.abs(growth[:, 1]) > 1.0)  # the shoulder's integral term grows each step

    p.select_pub.publish(String(data="rlc"))
    assert wait_for(lambda: "pd: inactive" in node.output(), 10)
    assert np.allclose(p.state(0.2, q), expected, rtol=1e-12)  # back at start

    nan_command = p.state(0.21, [np.nan, 0.3, 0.2])
    assert np.all(np.isfinite(nan_command))
    status = p.diagnostic("safe command")
    assert (
        status is not None and status.level == status.ERROR and "non-finite joint position" in status.message
    )

    far = PointStamped()
    far.header.frame_id = "deck"
    far.point.x = 6.0
    p.point_pub.publish(far)
    status = p.diagnostic("refused")
    assert (
        status is not None
        and "out of reach" in status.message
        and "keeping the previous target" in status.message
    )
    assert np.allclose(p.state(0.22, q), expected, rtol=1e-12)  # still the old target


def _ship_ff_on_a_regular_sea(spawn, probe):
    """A ship_ff node holding TARGET, its probe, and publish(k): the regular sea's deck
    sample at k * 10 ms on /ship/odom + /ship/accel, returning the DeckSample it carries."""
    node = spawn(
        python_module(
            "controllers_pkg.ship_ff_node",
            "--ros-args",
            "-p",
            "setpoint_frame:=joint",
            "-p",
            f"setpoint:={TARGET}",
        ),
        name="ship_ff",
    )
    p = probe("ship_ff")
    assert p.connected(), node.output()
    model = DeckMotionModel.from_parameters(REGULAR)

    def publish(k):
        odom, accel = sample_to_messages(seconds_to_ns(0.01 * k), model.sample_at(0.01 * k)[0])
        p.odom_pub.publish(odom)
        p.accel_pub.publish(accel)
        return messages_to_sample(odom, accel)[1]

    return p, publish


def test_ship_ff_node_answers_with_the_deck_sample_of_the_state_not_the_newest(spawn, probe):
    p, publish = _ship_ff_on_a_regular_sea(spawn, probe)
    sent = {
        seconds_to_ns(0.01 * k): publish(k) for k in range(101)
    }  # 0 … 1 s: the sea runs ahead of the states
    time.sleep(1.0)
    p.spin_until(lambda: False, 0.5)

    law = make_law("ship_ff", {}, load_arm({}))
    law.set_target(TARGET)
    q, v = np.array(TARGET) + 0.01, np.array([0.1, 0.0, -0.1])
    for t, sample_time in ((0.5, 0.5), (0.503, 0.5), (0.61, 0.61)):
        command = p.state(t, q, v)
        law.start(t, q, v)
        expected = law.update(t, q, v, sent[seconds_to_ns(sample_time)])
        newest = law.update(t + 1e-9, q, v, sent[seconds_to_ns(1.0)])
        assert np.allclose(command, expected, rtol=1e-9), (t, command, expected)
        assert not np.allclose(command, newest, rtol=1e-6)  # the newest sample would give another command


def test_a_state_waits_for_its_own_deck_sample(spawn, probe):
    # In lockstep sea_state publishes the sample for t long before the state at t, but on
    # a loaded machine it can arrive after it: the answer must still use it.
    p, publish = _ship_ff_on_a_regular_sea(spawn, probe)
    samples = {k: publish(k) for k in range(5)}
    p.spin_until(lambda: False, 0.5)
    q, v = np.array(TARGET) + 0.01, np.array([0.1, 0.0, -0.1])
    before = len(p.commands)
    p.state_pub.publish(
        JointState(
            header=Header(stamp=ns_to_time(seconds_to_ns(0.06))),
            name=JOINTS,
            position=q.tolist(),
            velocity=v.tolist(),
        )
    )
    assert not p.spin_until(lambda: len(p.commands) > before, 0.1)  # waits for the sample at 0.06 s
    samples.update({k: publish(k) for k in range(5, 9)})
    assert p.spin_until(lambda: len(p.commands) > before, 5.0)
    law = make_law("ship_ff", {}, load_arm({}))
    law.set_target(TARGET)
    law.start(0.06, q, v)
    assert np.allclose(p.commands[-1].effort, law.update(0.06, q, v, samples[6]), rtol=1e-9)
    # No sample at all for a later state: answered after the wait, with the newest earlier one.
    started = time.monotonic()
    command = p.state(0.5, q, v)
    assert time.monotonic() - started >= 0.2
    law.start(0.5, q, v)
    assert np.allclose(command, law.update(0.5, q, v, samples[8]), rtol=1e-9)


def test_ship_ff_node_estimates_the_deck_from_the_imu(spawn, probe):
    node = spawn(
        python_module(
            "controllers_pkg.ship_ff_node",
            "--ros-args",
            "-p",
            "ship_source:=imu",
            "-p",
            "setpoint_frame:=joint",
            "-p",
            f"setpoint:={TARGET}",
        ),
        name="ship_ff",
    )
    p = probe("ship_ff")
    imu_pub = p.node.create_publisher(Imu, "/ship/imu", qos.SHIP_MOTION)
    assert p.connected() and p.spin_until(lambda: imu_pub.get_subscription_count() > 0, 20), node.output()
    times = np.arange(201) / 200.0
    readings = ImuModel(9.80665, accel_noise=0.02, gyro_noise=0.002, latency=0.02, seed=3).read(
        DeckMotionModel.from_parameters(REGULAR), times
    )
    estimator = ImuDeckEstimator(9.80665, 3.0)  # the node's default imu_rate_cutoff
    estimates = {}
    for t, o, w, f in zip(times, readings.orientation, readings.angular_velocity, readings.specific_force):
        imu_pub.publish(imu_message(seconds_to_ns(t), o, w, f))
        estimates[seconds_to_ns(t)] = estimator.update(t, o, w, f)
    time.sleep(1.0)
    p.spin_until(lambda: False, 0.5)
    law = make_law("ship_ff", {}, load_arm({}))
    law.set_target(TARGET)
    q, v = np.array(TARGET) - 0.01, np.zeros(3)
    command = p.state(0.7, q, v)
    law.start(0.7, q, v)
    # The node rebuilds the readings from messages (float64 both ways): the same estimate.
    assert np.allclose(command, law.update(0.7, q, v, estimates[seconds_to_ns(0.7)]), rtol=1e-9)


def test_pd_node_takes_the_deck_motion_only_while_a_world_setpoint_needs_it(spawn, probe):
    node = spawn(
        python_module(
            "controllers_pkg.pd_node",
            "--ros-args",
            "-p",
            "setpoint_frame:=joint",
            "-p",
            f"setpoint:={TARGET}",
        ),
        name="pd",
    )
    p = probe("pd")
    assert p.connected(), node.output()
    model = DeckMotionModel.from_parameters(REGULAR)
    messages = [sample_to_messages(seconds_to_ns(0.01 * k), model.sample_at(0.01 * k)[0]) for k in range(101)]
    for odom, accel in messages:  # kept for late joiners (TRANSIENT_LOCAL), as sea_state's are
        p.odom_pub.publish(odom)
        p.accel_pub.publish(accel)
    # The node's readers are discovered together with its /joint_states one (same participant);
    # a second more leaves a subscription that would be there time to show.
    p.spin_until(lambda: False, 1.0)
    assert p.odom_pub.get_subscription_count() == 0 and p.accel_pub.get_subscription_count() == 0

    # The same inputs through a core in this process: what the node must answer.
    core = ControllerCore(
        "pd", resolve(controller_parameters("pd"), {"setpoint_frame": "joint", "setpoint": TARGET})
    )
    q = np.array(TARGET) + 0.01
    assert np.array_equal(p.state(0.0, q), core.answer_state(0, q, np.zeros(3)))
    world = PointStamped()
    world.header.frame_id = "world"
    world.point.x, world.point.y, world.point.z = core.arm.tip_position(
        np.array(TARGET) + 0.05, model.sample_at(0.5)[0]
    )
    p.point_pub.publish(world)
    assert p.spin_until(
        lambda: p.odom_pub.get_subscription_count() > 0 and p.accel_pub.get_subscription_count() > 0, 20
    ), node.output()
    assert wait_for(lambda: "listening to the deck motion" in node.output(), 10), node.output()
    time.sleep(1.0)  # the kept history reaches the node
    core.offer_point_setpoint(world)
    for odom, accel in messages:
        core.add_deck_sample(*messages_to_sample(odom, accel))
    command = p.state(0.5, q)
    assert np.allclose(command, core.answer_state(seconds_to_ns(0.5), q, np.zeros(3)), rtol=1e-12)
    assert np.allclose(core.law.target, np.array(TARGET) + 0.05, atol=1e-5)  # the world point's joints
    assert "holding world setpoint" in node.output()

    p.joints_pub.publish(JointState(name=JOINTS, position=TARGET))  # no deck motion needed any more
    assert p.spin_until(lambda: p.odom_pub.get_subscription_count() == 0, 20), node.output()
    assert wait_for(lambda: "unsubscribed" in node.output(), 10), node.output()

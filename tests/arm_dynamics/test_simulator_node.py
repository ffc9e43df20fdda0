"""The `simulator` node in its own process, driven by a fake graph in the test process.

The fake graph publishes the ship motion (analytic heave and pitch through the
contract's message conversion), answers every /joint_states with a deterministic joint
torque per controller, and records /joint_states as raw CDR bytes, /diagnostics and the
latched controller state.
"""

import math
import threading
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PoseStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock as ClockMessage
from sensor_msgs.msg import JointState
from ship_motion_pkg.deck_messages import sample_to_messages
from shipsim_common import qos
from shipsim_common.stamps import time_to_ns
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from conftest import python_module, wait_for

DT_NS = 10_000_000
START = np.array([0.0, -0.2, 0.0])
# N m: gravity on the arm at START on a level deck (the simulator's own model, used only as a bias)
HOLD = load_arm({}).bias(START, np.zeros(3), deck_sample())


def deck_at(t):
    """Heave 0.5 m and pitch 0.05 rad at 0.8 rad/s: exact derivatives."""
    w = 0.8
    pitch, pitch_rate, pitch_acc = (
        0.05 * math.sin(w * t),
        0.05 * w * math.cos(w * t),
        -0.05 * w * w * math.sin(w * t),
    )
    return deck_sample(
        position=[0, 0, 0.5 * math.sin(w * t)],
        orientation_rpy=[0, pitch, 0],
        linear_velocity=[0, 0, 0.5 * w * math.cos(w * t)],
        angular_velocity=[0, pitch_rate, 0],
        linear_acceleration=[0, 0, -0.5 * w * w * math.sin(w * t)],
        angular_acceleration=[0, pitch_acc, 0],
    )


def pd_law(message):
    """A PD about START plus a constant hold torque: a function of the state only."""
    q, v = np.array(message.position), np.array(message.velocity)
    return HOLD + 20000.0 * (START - q) - 8000.0 * v


class FakeGraph:
    """Ship motion, controllers (name -> law(JointState) -> effort list or None) and recorders."""

    def __init__(self, controllers, seconds):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("fake_graph", context=self.context)
        self.laws = dict(controllers)
        self.raw_joint_states, self.joint_states, self.diagnostics, self.active_state, self.clock = (
            [],
            [],
            [],
            [],
            [],
        )
        odom_pub = self.node.create_publisher(Odometry, "/ship/odom", qos.SHIP_MOTION)
        accel_pub = self.node.create_publisher(AccelStamped, "/ship/accel", qos.SHIP_MOTION)
        self.torque_pubs = {
            name: self.node.create_publisher(JointState, f"/controllers/{name}/joint_torque", qos.STATE)
            for name in self.laws
        }
        self.select_pub = self.node.create_publisher(String, "/arm/active_controller", qos.LATCHED)
        self.node.create_subscription(JointState, "/joint_states", self._on_state, qos.STATE)
        self.node.create_subscription(
            JointState, "/joint_states", self.raw_joint_states.append, qos.STATE, raw=True
        )
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, qos.STATE)
        self.node.create_subscription(
            String, "/arm/active_controller_state", self.active_state.append, qos.LATCHED
        )
        self.node.create_subscription(ClockMessage, "/clock", self.clock.append, qos.CLOCK)
        for k in range(int(round(seconds * 2e9 / DT_NS)) + 3):
            t_ns = k * DT_NS // 2
            odom, accel = sample_to_messages(t_ns, deck_at(t_ns * 1e-9))
            odom_pub.publish(odom)
            accel_pub.publish(accel)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _on_state(self, message):
        self.joint_states.append(message)
        for name, law in self.laws.items():
            effort = law(message)
            if effort is not None:
                reply = JointState(name=list(message.name), effort=[float(e) for e in effort])
                reply.header.stamp = message.header.stamp
                self.torque_pubs[name].publish(reply)

    def call(self, service):
        client = self.node.create_client(Trigger, f"/simulator/{service}")
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert wait_for(future.done, 10.0)
        return future.result()

    def values(self, index=-1):
        status = self.diagnostics[index].status[0]
        return {kv.key: kv.value for kv in status.values}, status

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


@pytest.fixture
def graph():
    made = []

    def make(controllers, seconds):
        made.append(FakeGraph(controllers, seconds))
        return made[-1]

    yield make
    for g in made:
        g.close()


def simulator(spawn, *params, name="simulator"):
    args = ["--ros-args"] + [a for p in params for a in ("-p", p)]
    return spawn(python_module("arm_dynamics_pkg.simulator_node", *args), name=name)


def test_lockstep_runs_give_bit_identical_joint_states(spawn, graph):
    """Same scenario twice: the same bytes for every stamp. A state re-sent while its answer
    is late (resend_period, wall time) is a byte-identical copy, so runs are compared per stamp."""
    runs = []
    for run in range(2):
        fake = graph({"pd": pd_law}, 0.5)
        descriptions, tips, markers = [], [], []
        fake.node.create_subscription(String, "/robot_description", descriptions.append, qos.LATCHED)
        fake.node.create_subscription(PoseStamped, "/arm/tip_pose_world", tips.append, qos.STATE)
        fake.node.create_subscription(MarkerArray, "/arm/markers", markers.append, qos.STATE)
        proc = simulator(
            spawn, "duration:=0.5", "controllers:=pd", "initial_positions:=shoulder=-0.1", name=f"sim{run}"
        )
        assert proc.wait(timeout=60) == 0, proc.output()
        assert wait_for(lambda: descriptions, 5.0) and descriptions[0].data == load_arm({}).urdf
        assert wait_for(lambda: len(fake.joint_states) >= 51, 5.0)
        by_stamp = {}
        for raw in fake.raw_joint_states:
            stamp = time_to_ns(deserialize_message(raw, JointState).header.stamp)
            assert by_stamp.setdefault(stamp, raw) == raw  # a re-send repeats the bytes exactly
        assert sorted(by_stamp) == [k * DT_NS for k in range(51)]  # every step, on the grid
        runs.append(by_stamp)
        state = fake.joint_states[20]
        tip = [t for t in tips if t.header.stamp == state.header.stamp][0]
        expected = load_arm({}).tip_position(
            np.array(state.position), deck_at(time_to_ns(state.header.stamp) * 1e-9)
        )
        position = tip.pose.position
        assert tip.header.frame_id == "world" and np.allclose(
            [position.x, position.y, position.z], expected, atol=1e-9
        )
        assert markers and {m.ns for m in markers[-1].markers} == {"deck", "arm", "payload"}
        fake.close()
    assert runs[0] == runs[1]
    last = deserialize_message(runs[0][50 * DT_NS], JointState)
    assert last.name == ["slew", "shoulder", "elbow"] and abs(last.position[1] + 0.1) > 1e-4  # it moved


def test_bad_commands_rejected_previous_in_force_then_watchdog_then_lifted(spawn, graph):
    def flaky(message):
        k = time_to_ns(message.header.stamp) // DT_NS
        if 10 <= k < 40:
            return [float("nan"), 0.0, 0.0]  # rejected; the step-9 command stays in force for 0.2 s
        return list(HOLD + (1.0 if k < 10 else 4.0))

    fake = graph({"pd": flaky}, 0.6)
    proc = simulator(
        spawn, "duration:=0.6", "controllers:=pd", "command_timeout:=0.2", "initial_positions:=shoulder=-0.2"
    )
    assert proc.wait(timeout=60) == 0, proc.output()
    efforts = {time_to_ns(m.header.stamp) // DT_NS: list(m.effort) for m in fake.joint_states}
    assert efforts[10] == list(HOLD + 1.0) and efforts[30] == list(
        HOLD + 1.0
    )  # step k's effort shows at k + 1
    assert efforts[35] == [0.0, 0.0, 0.0]  # command age over 0.2 s: zero-torque watchdog
    assert efforts[45] == list(HOLD + 4.0)  # lifted when valid commands resume
    assert wait_for(lambda: fake.diagnostics, 5.0)
    values, _ = fake.values()
    assert values["rejected_commands.non-finite effort"] == "30" and values["watchdog_events"] == "1"
    assert values["watchdog_active"] == "False"
    log = proc.output()
    assert "watchdog at t = 0.300000 s" in log and "watchdog lifted at t = 0.400000 s" in log
    # logged at most once per diagnostics_period (1 s), not once per rejection
    rejection_lines = [line for line in log.splitlines() if "command(s) rejected" in line]
    assert 1 <= len(rejection_lines) <= 3 and "non-finite effort" in rejection_lines[-1]


def test_silent_controller_times_out_to_hold_policy(spawn, graph):
    fake = graph({"pd": lambda m: None if time_to_ns(m.header.stamp) >= 5 * DT_NS else list(HOLD)}, 0.2)
    proc = simulator(
        spawn,
        "duration:=0.2",
        "controllers:=pd",
        "command_timeout:=0.3",
        "resend_period:=0.02",
        "watchdog_policy:=hold",
        "initial_positions:=shoulder=-0.2",
    )
    assert proc.wait(timeout=60) == 0, proc.output()
    assert "watchdog at t = 0.050000 s: timed out waiting for 'pd'; applying hold" in proc.output()
    last = fake.joint_states[-1]
    assert time_to_ns(last.header.stamp) == 20 * DT_NS and max(abs(v) for v in last.velocity) < 0.05


def test_over_speed_stops_with_reason_and_non_zero_status(spawn, graph):
    fake = graph({"pd": lambda m: [5000.0]}, 1.0)
    proc = simulator(spawn, "model:=planar_1dof", "payload_mass:=1.0", "controllers:=pd", "duration:=1.0")
    assert proc.wait(timeout=60) == 1, proc.output()
    assert "joint 'joint1' speed" in proc.output() and "above its limit 20" in proc.output()
    assert wait_for(lambda: any("above its limit" in d.status[0].message for d in fake.diagnostics), 5.0)
    error = [d.status[0] for d in fake.diagnostics if "above its limit" in d.status[0].message][0]
    assert error.level == b"\x02"


def test_switch_refuses_unknown_then_takes_a_publishing_controller(spawn, graph):
    switched = {}

    def pd(message):
        k = time_to_ns(message.header.stamp) // DT_NS
        if k == 5 and "lqr" not in switched:
            switched["lqr"] = True
            fake.select_pub.publish(String(data="lqr"))
        if k == 10 and "rlc" not in switched:
            switched["rlc"] = k
            fake.select_pub.publish(String(data="rlc"))
        return list(HOLD)

    fake = graph({"pd": pd, "rlc": lambda m: list(HOLD + 1.0)}, 0.3)
    proc = simulator(spawn, "duration:=0.3", "controllers:=pd, rlc", "initial_positions:=shoulder=-0.2")
    assert proc.wait(timeout=60) == 0, proc.output()
    log = proc.output()
    assert (
        "refused switch to 'lqr': not a configured controller" in log and "switched from 'pd' to 'rlc'" in log
    )
    assert any("refused switch to 'lqr'" in d.status[0].message for d in fake.diagnostics)
    assert wait_for(lambda: [s.data for s in fake.active_state][-1:] == ["rlc"], 5.0)
    efforts = {time_to_ns(m.header.stamp) // DT_NS: list(m.effort) for m in fake.joint_states}
    assert efforts[10] == list(HOLD)
    assert efforts[13] == list(
        HOLD + 1.0
    )  # within one step of the request at step 10 (plus the state's lag of one)


def test_lockstep_switch_waits_for_the_new_controller_to_answer(spawn, graph):
    # An inactive controller can lag a lockstep running faster than real time (the demo's
    # swap was refused so): the switch is made at the first state it has answered.
    seen = set()

    def late_rlc(message):  # answers each state only when it is sent again
        k = time_to_ns(message.header.stamp) // DT_NS
        if k not in seen:
            seen.add(k)
            return None
        return list(HOLD + 1.0)

    def pd(message):
        if time_to_ns(message.header.stamp) // DT_NS == 8 and "asked" not in seen:
            seen.add("asked")
            fake.select_pub.publish(String(data="rlc"))
        return list(HOLD)

    fake = graph({"pd": pd, "rlc": late_rlc}, 0.2)
    proc = simulator(
        spawn,
        "duration:=0.2",
        "controllers:=pd, rlc",
        "command_timeout:=3.0",
        "resend_period:=0.05",
        "initial_positions:=shoulder=-0.2",
    )
    assert proc.wait(timeout=60) == 0, proc.output()
    log = proc.output()
    assert "refused" not in log and "switched from 'pd' to 'rlc' at t = 0.0" in log, log
    efforts = {time_to_ns(m.header.stamp) // DT_NS: list(m.effort) for m in fake.joint_states}
    assert efforts[20] == list(HOLD + 1.0)


def test_pause_step_resume(spawn, graph):
    fake = graph({"pd": pd_law}, 3.0)
    proc = simulator(spawn, "duration:=3.0", "controllers:=pd", "initial_positions:=shoulder=-0.2")
    assert wait_for(lambda: fake.clock, 30.0)
    assert fake.call("pause").success
    clock_ns = lambda: time_to_ns(fake.clock[-1].clock)  # noqa: E731
    paused_at = clock_ns()
    assert not wait_for(lambda: clock_ns() > paused_at + DT_NS, 0.5)  # at most the step in flight completes
    held = clock_ns()
    result = fake.call("step")
    assert result.success and wait_for(lambda: clock_ns() == held + DT_NS, 5.0)
    assert fake.call("reset").success
    assert fake.call("resume").success
    assert proc.wait(timeout=60) == 0, proc.output()
    assert "reset to the initial joint state" in proc.output()


def test_lockstep_waits_without_watchdog_for_a_controller_started_later(spawn, graph):
    proc = simulator(
        spawn,
        "duration:=0.2",
        "controllers:=pd",
        "command_timeout:=3.0",
        "resend_period:=0.05",
        "initial_positions:=shoulder=-0.2",
    )
    graph({}, 0.2)  # ship motion first, so the simulator is ready to step ...
    time.sleep(4.0)  # ... for more than a command timeout before any controller exists; then
    # 3 s from the controller's appearance is ample for its /joint_states subscription to match
    graph({"pd": lambda m: list(HOLD)}, 0.2)
    assert proc.wait(timeout=60) == 0, proc.output()
    assert "waiting for a publisher on /controllers/pd/joint_torque" in proc.output()
    assert "watchdog" not in proc.output()


def test_start_paused_publishes_the_initial_state_and_waits_for_resume(spawn, graph):
    fake = graph({"pd": pd_law}, 0.5)
    proc = simulator(
        spawn, "start_paused:=true", "duration:=0.5", "controllers:=pd", "initial_positions:=shoulder=-0.2"
    )
    assert wait_for(lambda: fake.joint_states, 30.0), proc.output()
    assert not wait_for(lambda: any(time_to_ns(m.header.stamp) > 0 for m in fake.joint_states), 1.0)
    assert fake.call("resume").success
    assert proc.wait(timeout=60) == 0, proc.output()
    assert time_to_ns(fake.joint_states[-1].header.stamp) == 50 * DT_NS


def test_rejected_ship_motion_and_wall_stamped_commands_are_logged_and_the_run_goes_on(spawn, graph):
    fake = graph({"pd": pd_law}, 0.3)
    proc = simulator(
        spawn, "start_paused:=true", "duration:=0.3", "controllers:=pd", "initial_positions:=shoulder=-0.2"
    )
    assert wait_for(lambda: fake.joint_states, 30.0), proc.output()
    # A driver's odometry in other frames (off the fake's sample grid, so it pairs with itself) ...
    odom, accel = sample_to_messages(1_234_567, deck_at(0.0))
    odom.header.frame_id = accel.header.frame_id = "map"
    odom_pub = fake.node.create_publisher(Odometry, "/ship/odom", qos.SHIP_MOTION)
    accel_pub = fake.node.create_publisher(AccelStamped, "/ship/accel", qos.SHIP_MOTION)
    # ... and a controller stamping wall time, without use_sim_time.
    torque_pub = fake.node.create_publisher(JointState, "/controllers/pd/joint_torque", qos.STATE)
    wall = JointState(name=list(fake.joint_states[0].name), effort=list(HOLD))
    wall.header.stamp.sec = 1_797_000_000
    assert wait_for(
        lambda: (
            fake.node.count_subscribers("/ship/odom")
            and odom_pub.get_subscription_count()
            and torque_pub.get_subscription_count()
        ),
        10.0,
    )
    odom_pub.publish(odom)
    accel_pub.publish(accel)
    torque_pub.publish(wall)
    assert wait_for(lambda: "rejected" in proc.output(), 10.0), proc.output()
    assert fake.call("resume").success
    assert proc.wait(timeout=60) == 0, proc.output()
    log = proc.output()
    assert "1 ship motion message(s) rejected; last: ship motion rejected:" in log
    assert "1 command(s) rejected; last: pd @ 1797000000000000000 ns: stamp ahead of sim time" in log
    assert time_to_ns(fake.joint_states[-1].header.stamp) == 30 * DT_NS  # the wall stamp locked nothing out
    assert "watchdog" not in log


def test_a_ship_motion_stall_is_logged(spawn):
    proc = simulator(spawn, "ship_motion_timeout:=0.5")  # and no sea_state at all
    assert wait_for(lambda: "waiting" in proc.output(), 20.0), proc.output()
    assert "for ship motion up to t = 0.010000 s (newest: none)" in proc.output()


def test_real_time_mode_runs_paced(spawn, graph):
    fake = graph({"pd": pd_law}, 0.3)
    proc = simulator(
        spawn,
        "mode:=real_time",
        "real_time_factor:=3.0",
        "duration:=0.3",
        "controllers:=pd",
        "integrator:=semi_implicit_euler",
        "initial_positions:=shoulder=-0.2",
    )
    assert proc.wait(timeout=60) == 0, proc.output()
    stamps = [time_to_ns(m.header.stamp) for m in fake.joint_states]
    assert stamps[-1] == 30 * DT_NS and stamps == sorted(set(stamps))


@pytest.mark.parametrize(
    "params, message",
    [
        (
            ["model:=urdf", "urdf_path:=/nonexistent.urdf"],
            "parameter 'urdf_path': cannot read '/nonexistent.urdf'",
        ),
        (["initial_positions:=wrist=0.1"], "parameter 'initial_positions': unknown joint 'wrist'"),
    ],
)
def test_refuses_to_start_with_one_clear_line(spawn, params, message):
    proc = simulator(spawn, *params)
    assert proc.wait(timeout=30) == 2
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], lines


def test_the_clock_source_does_not_listen_to_clock_and_builds_tip_poses_for_subscribers(spawn, graph):
    fake = graph({"pd": pd_law}, 0.5)
    proc = simulator(
        spawn,
        "start_paused:=true",
        "use_sim_time:=true",
        "controllers:=pd",
        "initial_positions:=shoulder=-0.2",
    )
    assert wait_for(lambda: fake.joint_states, 30.0), proc.output()
    assert wait_for(lambda: fake.node.count_publishers("/arm/tip_pose") == 1, 10.0)  # discovered
    listeners = [info.node_name for info in fake.node.get_subscriptions_info_by_topic("/clock")]
    assert "simulator" not in listeners and "fake_graph" in listeners, listeners
    tips = []
    fake.node.create_subscription(PoseStamped, "/arm/tip_pose", tips.append, qos.STATE)
    # The paused state is re-sent every resend_period: with a subscriber now, with its tip pose.
    assert wait_for(lambda: tips, 10.0), proc.output()
    # Independent reference: the floating-base model's tip on the t = 0 deck sample, which
    # is level at the origin, so deck and world coordinates coincide.
    expected = load_arm({}).tip_position(START, deck_at(0.0))
    position = tips[0].pose.position
    assert tips[0].header.frame_id == "deck" and time_to_ns(tips[0].header.stamp) == 0
    assert np.allclose([position.x, position.y, position.z], expected, atol=1e-12)

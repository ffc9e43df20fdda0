"""Garbage on every topic the nodes subscribe to, sent into the running graph (processes).

A publisher in the test process sends, drawn by a fixed seed, NaN, inf, wrong names and
lengths, stamps ahead of the clock, unknown frames, empty and oversized messages and
bytes that are no message at all (the in-process fuzzing with hypothesis is in
test_input_fuzzing.py) to the simulator, the controllers and sea_state while the
graph runs. Every node keeps running and exits 0 on Ctrl-C; nothing they publish holds a
NaN; the simulator and the controller count what they refused on /diagnostics; their
logs stay rate-limited (a line per kind and period, not one per message).
"""

import math
import random
import time

import pytest
from conftest import wait_for
from fault_graph import FaultGraph
from geometry_msgs.msg import PointStamped, WrenchStamped
from sensor_msgs.msg import JointState
from shipsim_common import qos
from std_msgs.msg import String

pytestmark = [pytest.mark.graph, pytest.mark.slow]

IMPOSTER = "imposter"  # the frame_id of what the test sends, so the probe tells it apart
BAD = [math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, 1.0]
NAMES = [
    [],
    ["slew", "shoulder", "elbow"],
    ["elbow", "slew", "shoulder"],
    ["wrist"],
    ["slew", "slew", "elbow"],
    [""],
]


def _numbers(rng, size):
    return [rng.choice(BAD) if rng.random() < 0.5 else rng.uniform(-1e3, 1e3) for _ in range(size)]


def _joint_state(rng):
    message = JointState(name=list(rng.choice(NAMES)))
    message.header.stamp.sec = rng.choice([0, 1, 10**6, 2**31 - 1])
    message.header.frame_id = IMPOSTER
    message.position = _numbers(rng, rng.choice([0, 2, 3, 4]))
    message.velocity = _numbers(rng, rng.choice([0, 3, 5]))
    message.effort = _numbers(rng, rng.choice([0, 3, 400]))  # 400: oversized
    return message


def _wrench(rng):
    message = WrenchStamped()
    message.header.stamp.sec = rng.choice([0, 10**6])
    message.header.frame_id = rng.choice(["world", "deck", "map", ""])
    w = message.wrench
    w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = _numbers(rng, 6)
    return message


def _point(rng):
    message = PointStamped()
    message.header.frame_id = rng.choice(["world", "deck", "map", ""])
    message.point.x, message.point.y, message.point.z = _numbers(rng, 3)
    return message


def _garbage(rng):
    return rng.choice([b"", bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))), b"\xff" * 5000])


MAKERS = {
    "/controllers/pd/joint_torque": _joint_state,
    "/joint_states": _joint_state,
    "/arm/setpoint_joints": _joint_state,
    "/arm/tip_wrench": _wrench,
    "/arm/setpoint": _point,
    "/ship/odom": _garbage,
    "/ship/accel": _garbage,
    "/arm/active_controller": lambda rng: String(data=rng.choice(["ghost", "", "pd "])),
}


# Bytes that are no message, on topics the nodes read as typed messages (rclpy then
# fails to deserialise them before any callback). Not on /clock: bytes that do decode are
# a valid time, a jump the nodes follow by design (tests/ship_motion/test_sea_state_timing).
RAW_ON_TYPED = ("/joint_states", "/arm/setpoint", "/arm/tip_wrench")


def fuzzed_messages(seed, count):
    """`count` (topic, message or bytes), every topic in turn, the content drawn by `seed`."""
    rng = random.Random(seed)
    makers = sorted(MAKERS.items()) + [(topic, _garbage) for topic in RAW_ON_TYPED]
    return [(makers[k % len(makers)][0], makers[k % len(makers)][1](rng)) for k in range(count)]


TYPES = {
    "/controllers/pd/joint_torque": (JointState, qos.STATE),
    "/joint_states": (JointState, qos.STATE),
    "/arm/setpoint_joints": (JointState, qos.STATE),
    "/arm/tip_wrench": (WrenchStamped, qos.STATE),
    "/arm/setpoint": (PointStamped, qos.STATE),
    "/ship/odom": (__import__("nav_msgs.msg", fromlist=["Odometry"]).Odometry, qos.SHIP_MOTION),
    "/ship/accel": (__import__("geometry_msgs.msg", fromlist=["AccelStamped"]).AccelStamped, qos.SHIP_MOTION),
    "/arm/active_controller": (String, qos.LATCHED),
}


@pytest.fixture
def fuzzed_graph(tmp_path):
    graph = FaultGraph(tmp_path, controllers=("pd", "ship_ff"), record=False)
    yield graph
    graph.close()


def test_garbage_on_every_subscribed_topic_is_refused_counted_and_never_published(fuzzed_graph):
    g = fuzzed_graph
    sent = fuzzed_messages(seed=17, count=400)
    g.up()
    node = g.probe.node
    seen_nan = []

    def check(topic):
        def on_message(message):
            if message.header.frame_id == IMPOSTER:
                return
            values = [*message.position, *message.velocity, *message.effort]
            if not all(map(math.isfinite, values)):
                seen_nan.append((topic, values))

        return on_message

    for topic in ("/joint_states", "/controllers/pd/joint_torque", "/controllers/ship_ff/joint_torque"):
        node.create_subscription(JointState, topic, check(topic), qos.STATE)
    publishers = {
        topic: node.create_publisher(kind, topic, profile) for topic, (kind, profile) in TYPES.items()
    }
    assert g.probe.wait_clock(0.5, 60), g.logs()
    started = time.monotonic()
    for topic, message in sent:
        publishers[topic].publish(message)  # bytes go out as they are: a serialized "message"
        time.sleep(0.01)
    t_after = g.probe.clock
    assert g.probe.wait_clock(t_after + 1.0, 60), g.logs()  # the run goes on
    assert not g.dead(), g.logs()

    kinds = {topic for topic, _ in sent}

    def counted():
        sim = g.probe.simulator_statuses()
        controller = [s for s in g.probe.statuses if s[1] == "controller pd"]
        if not sim or not controller:
            return False
        values, pd_values = sim[-1][4], {}
        for s in controller:
            pd_values.update(s[4])
        wanted = [
            ("/controllers/pd/joint_torque", values.get("rejected_commands", "0")),
            ("/arm/tip_wrench", values.get("rejected_tip_wrenches", "0")),
            ("/ship/odom", values.get("rejected_ship_motion", "0")),
            ("/joint_states", pd_values.get("rejected.joint_states", "0")),
        ]
        return all(int(n) > 0 for topic, n in wanted if topic in kinds)

    assert wait_for(counted, 20), (g.probe.simulator_statuses()[-1:], g.logs())
    elapsed = time.monotonic() - started
    assert not seen_nan, seen_nan[:3]
    # Rate-limited logs: a line per kind and diagnostics period (1 s), not one per message.
    for name in ("simulator", "pd", "ship_ff"):
        warnings = [line for line in g.log(name).splitlines() if line.startswith(("[WARN]", "[ERROR]"))]
        assert len(warnings) <= 6 * (elapsed + 2), (name, len(warnings), warnings[:10])
    statuses = g.stop(["simulator", "pd", "ship_ff", "sea_state"])
    assert all(status == 0 for status in statuses.values()), (statuses, g.logs())
    assert not g.unclean_logs(), g.unclean_logs()

"""The sea_state node: grid stamps, values equal to deck_motion, look-ahead after /clock,
late joiners, diagnostics, refused parameters at start-up and at run time."""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from shipsim_common import qos
from shipsim_common.parameter_spec import resolve
from shipsim_common.stamps import ns_to_time, time_to_ns

from conftest import python_module, wait_for
from ship_motion_pkg import deck_motion
from ship_motion_pkg.deck_messages import messages_to_sample
from ship_motion_pkg.deck_motion import SAMPLE_FIELDS, DeckMotionModel
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

PARAMS = {
    "sea_state": 6,
    "direction_count": 3,
    "component_count": 50,
    "mount_offset": [5.0, 1.0, 2.0],
    "ship_speed": 4.0,
    "wave_heading": 2.6,
    "seed": 3,
    "publish_rate": 100.0,
    "lookahead": 0.5,
    "imu_accel_bias": [0.0, 0.1, 0.0],
    "imu_latency": 0.02,
}
PERIOD_NS = 10_000_000


def ros_args(params):
    args = ["--ros-args"]
    for name, value in params.items():
        args += ["-p", f"{name}:={value}"]
    return args


def collect(node, message_type, topic, qos_profile=qos.SHIP_MOTION):
    received = {}

    def store(message):
        received[time_to_ns(message.header.stamp)] = message

    node.create_subscription(message_type, topic, store, qos_profile)
    return received


def spin_until(executor, predicate, timeout):
    def step():
        executor.spin_once(timeout_sec=0.02)
        return predicate()

    return wait_for(step, timeout, interval=0.0)


def test_samples_on_the_grid_equal_deck_motion_and_follow_the_clock(ros_node, spawn):
    node, executor = ros_node
    odom = collect(node, Odometry, "/ship/odom")
    accel = collect(node, AccelStamped, "/ship/accel")
    imu = collect(node, Imu, "/ship/imu")
    wave = collect(node, PointStamped, "/ship/wave_elevation")
    diagnostics = []
    node.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    clock = node.create_publisher(Clock, "/clock", qos.CLOCK)
    proc = spawn(python_module("ship_motion_pkg.sea_state_node", *ros_args(PARAMS)), name="sea_state")

    # Before any clock: t = 0 .. lookahead, 51 samples.
    expected = [k * PERIOD_NS for k in range(51)]
    assert spin_until(executor, lambda: all(len(r) >= 51 for r in (odom, accel, imu, wave)), 30.0), (
        proc.output()
    )
    assert sorted(odom) == expected and sorted(accel) == expected and sorted(imu) == expected

    # Values: exactly what deck_motion(params, t) gives at the stamps, after the conversion.
    t = np.array(expected) / 1e9
    reference = deck_motion(PARAMS, t)
    for i, stamp in enumerate(expected):
        t_ns, sample = messages_to_sample(odom[stamp], accel[stamp])
        assert t_ns == stamp
        for name in SAMPLE_FIELDS:
            # the quaternion/rotation round trip of the messages costs a few ulps
            np.testing.assert_allclose(getattr(sample, name), getattr(reference, name)[i], rtol=0, atol=1e-12)
        assert wave[stamp].point.z == pytest.approx(reference.wave_elevation[i], abs=1e-12)
    readings = ImuModel.from_parameters(resolve(SEA_STATE_PARAMETERS, PARAMS)).read(
        DeckMotionModel.from_parameters(PARAMS), t
    )
    for i, stamp in enumerate(expected):
        f = imu[stamp].linear_acceleration
        np.testing.assert_allclose([f.x, f.y, f.z], readings.specific_force[i], atol=1e-12)
        assert imu[stamp].header.frame_id == "deck"

    # A clock at 0.3 s: the look-ahead is topped up to 0.3 + 0.5 s, nothing sent twice.
    clock.publish(Clock(clock=ns_to_time(300_000_000)))
    expected = [k * PERIOD_NS for k in range(81)]
    assert spin_until(executor, lambda: len(odom) >= 81, 10.0), proc.output()
    spin_until(executor, lambda: False, 0.3)
    assert sorted(odom) == expected

    # Run-time changes: out of range refused with the range; in range refused as fixed.
    client = node.create_client(SetParameters, "/sea_state/set_parameters")
    assert client.wait_for_service(timeout_sec=10.0)

    def set_parameter(name, value):
        parameter = Parameter(
            name=name, value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
        )
        future = client.call_async(SetParameters.Request(parameters=[parameter]))
        spin_until(executor, future.done, 10.0)
        return future.result().results[0]

    refused = set_parameter("component_count", 0)
    assert not refused.successful and "component_count" in refused.reason and "[1, 5000]" in refused.reason
    fixed = set_parameter("component_count", 10)
    assert not fixed.successful and "fixed" in fixed.reason

    # ... and the node keeps running: the next clock still tops up.
    clock.publish(Clock(clock=ns_to_time(600_000_000)))
    assert spin_until(executor, lambda: len(odom) >= 111, 10.0), proc.output()
    assert proc.popen.poll() is None

    # A late joiner still gets the look-ahead already published (transient local).
    late = collect(node, Odometry, "/ship/odom")
    assert spin_until(executor, lambda: len(late) >= 111, 10.0)
    assert spin_until(
        executor, lambda: any(s.name == "sea_state" for d in diagnostics for s in d.status), 5.0
    )
    status = [s for d in diagnostics for s in d.status if s.name == "sea_state"][-1]
    assert dict((v.key, v.value) for v in status.values)["period_ns"] == str(PERIOD_NS)


@pytest.mark.parametrize(
    "name, value",
    [
        ("significant_wave_height", "-1.0"),
        ("sea_state", "10"),
        ("component_count", "0"),
        ("wave_heading", ".nan"),
        ("ship_speed", "99.0"),
        ("vessel", "dinghy"),
    ],
)
def test_bad_parameters_stop_the_node_with_one_line_naming_them(spawn, name, value):
    proc = spawn(
        python_module(
            "ship_motion_pkg.sea_state_node", "--ros-args", "-p", "sea_state:=-1", "-p", f"{name}:={value}"
        ),
        name="bad",
    )
    status = proc.wait(timeout=30)
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert status != 0
    assert len(lines) == 1, lines
    assert f"'{name}'" in lines[0] and ("range" in lines[0] or "one of" in lines[0])


def test_unreadable_rao_file_stops_the_node(spawn, tmp_path):
    proc = spawn(
        python_module(
            "ship_motion_pkg.sea_state_node",
            "--ros-args",
            "-p",
            "rao_source:=table",
            "-p",
            f"rao_file:={tmp_path / 'missing.csv'}",
        ),
        name="bad_file",
    )
    assert proc.wait(timeout=30) != 0
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert len(lines) == 1 and "rao_file" in lines[0], lines


def test_every_parameter_has_help_text():
    # shown by `ros2 param describe sea_state <name>`, with the allowed range
    for spec in SEA_STATE_PARAMETERS:
        assert len(spec.description) > 10, spec.name

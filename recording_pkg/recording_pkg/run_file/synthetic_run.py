"""A run with closed-form signals written straight through RunWriter, for checks and benchmarks.

Every quantity the analysis reports has a known value here (stated in `SyntheticRun`),
so tests compare metrics with closed forms and the benchmark gets realistic traffic
(the contract topics at the control rate) without the node graph.

Signals (t in s, all sinusoids complete whole periods over `duration`):
- tip in deck = setpoint + (Ax sin ωt, Ay cos ωt, Az sin 2ωt); /arm/setpoint (deck) once at 0;
- deck in world: heave H sin(ω_s t), yaw Y sin(ω_s t) (a yaw keeps horizontal and
  vertical error magnitudes, so world errors equal deck errors);
- applied effort (C1 sin ωt, C2); controller commands the same; pd active from 0, rlc
  from duration/2; a watchdog WARN on /diagnostics at 1/4 of the run, OK statuses at 1 Hz.
"""

from dataclasses import dataclass

import numpy as np

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.run_file.writer import RunWriter
from recording_pkg.run_file.columns import numeric_spans

STATE_QOS = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile(depth=0)])
SHIP_QOS = rosbag2_layout.qos_profiles_yaml(
    [rosbag2_layout.qos_profile(depth=0, durability="transient_local")]
)


@dataclass
class SyntheticRun:
    duration: float = 4.0
    rate: float = 1000.0
    omega: float = 2 * np.pi * 0.5  # tip oscillation, rad/s
    amplitude: tuple = (0.010, 0.020, 0.005)  # Ax, Ay, Az in m
    setpoint: tuple = (1.2, 0.0, 0.8)
    ship_omega: float = 2 * np.pi / 7.5  # rad/s
    heave: float = 0.6  # m
    yaw: float = 0.05  # rad
    effort: tuple = (30.0, -12.0)  # C1 amplitude, C2 constant, N·m
    joints: tuple = ("shoulder", "elbow")

    # closed forms of the metrics
    def horizontal_rms(self):
        ax, ay, _ = self.amplitude
        return float(np.sqrt((ax**2 + ay**2) / 2))

    def horizontal_max(self):
        return float(max(self.amplitude[:2]))

    def vertical_rms(self):
        return self.amplitude[2] / np.sqrt(2)


def message_rows(type_name, template, columns, n):
    """(n, size) uint8 CDR of `template` with each numeric path in `columns` set per row."""
    data = message_types.serialize(message_types.build(type_name, template))
    spans = numeric_spans(type_name, data)
    rows = np.repeat(np.frombuffer(data, dtype=np.uint8)[None, :], n, axis=0)
    for path, values in columns.items():
        span = spans[path]
        typed = np.asarray(values).astype(span.dtype.newbyteorder("<")).reshape(n, -1)
        rows[:, span.start : span.end] = typed.view(np.uint8).reshape(n, -1)
    return rows


def _stamp_columns(prefix, ns):
    return {f"{prefix}.sec": ns // 1_000_000_000, f"{prefix}.nanosec": ns % 1_000_000_000}


def _template(type_name, **fields):
    message = message_types.to_plain(message_types.build(type_name))
    for path, value in fields.items():
        node = message
        *parents, leaf = path.split(".")
        for name in parents:
            node = node[name]
        node[leaf] = value
    return message


def write_synthetic_run(path, spec=None, overwrite=True, chunk_size=1 << 20):
    """Write the run of `spec` (a SyntheticRun) to `path`; return {topic: messages written}."""
    spec = spec or SyntheticRun()
    n = int(round(spec.duration * spec.rate))
    ns = np.arange(n, dtype=np.int64) * round(1e9 / spec.rate)
    t = ns / 1e9
    ship_n = 2 * n  # ship motion on the RK4 stage grid, dt/2
    ship_ns = np.arange(ship_n, dtype=np.int64) * round(0.5e9 / spec.rate)
    ship_t = ship_ns / 1e9
    ax, ay, az = spec.amplitude
    tip_deck = np.asarray(spec.setpoint) + np.column_stack(
        [ax * np.sin(spec.omega * t), ay * np.cos(spec.omega * t), az * np.sin(2 * spec.omega * t)]
    )
    heave = spec.heave * np.sin(spec.ship_omega * ship_t)
    yaw = spec.yaw * np.sin(spec.ship_omega * ship_t)
    yaw_at_t = spec.yaw * np.sin(spec.ship_omega * t)
    cos, sin = np.cos(yaw_at_t), np.sin(yaw_at_t)
    tip_world = np.column_stack(
        [
            cos * tip_deck[:, 0] - sin * tip_deck[:, 1],
            sin * tip_deck[:, 0] + cos * tip_deck[:, 1],
            tip_deck[:, 2] + spec.heave * np.sin(spec.ship_omega * t),
        ]
    )
    effort = np.column_stack([spec.effort[0] * np.sin(spec.omega * t), np.full(n, spec.effort[1])])
    joints = list(spec.joints)

    streams = {}  # topic -> (type, qos, rows, log ns, publish ns)

    def add(topic, type_name, qos, rows, log_ns, publish_ns):
        streams[topic] = (type_name, qos, rows, log_ns, publish_ns)

    add(
        "/clock",
        "rosgraph_msgs/msg/Clock",
        STATE_QOS,
        message_rows(
            "rosgraph_msgs/msg/Clock", _template("rosgraph_msgs/msg/Clock"), _stamp_columns("clock", ns), n
        ),
        ns,
        ns,
    )
    for topic, values, frame in (
        ("/arm/tip_pose", tip_deck, "deck"),
        ("/arm/tip_pose_world", tip_world, "world"),
    ):
        template = _template(
            "geometry_msgs/msg/PoseStamped", **{"header.frame_id": frame, "pose.orientation.w": 1.0}
        )
        columns = {
            **_stamp_columns("header.stamp", ns),
            "pose.position.x": values[:, 0],
            "pose.position.y": values[:, 1],
            "pose.position.z": values[:, 2],
        }
        add(
            topic,
            "geometry_msgs/msg/PoseStamped",
            STATE_QOS,
            message_rows("geometry_msgs/msg/PoseStamped", template, columns, n),
            ns,
            ns,
        )
    joint_template = _template(
        "sensor_msgs/msg/JointState",
        name=joints,
        position=[0.0] * len(joints),
        velocity=[0.0] * len(joints),
        effort=[0.0] * len(joints),
    )
    add(
        "/joint_states",
        "sensor_msgs/msg/JointState",
        STATE_QOS,
        message_rows(
            "sensor_msgs/msg/JointState",
            joint_template,
            {
                **_stamp_columns("header.stamp", ns),
                "position": np.column_stack([0.1 * np.sin(spec.omega * t)] * len(joints)),
                "effort": effort,
            },
            n,
        ),
        ns,
        ns,
    )
    torque_template = _template("sensor_msgs/msg/JointState", name=joints, effort=[0.0] * len(joints))
    for name in ("pd", "rlc"):
        add(
            f"/controllers/{name}/joint_torque",
            "sensor_msgs/msg/JointState",
            STATE_QOS,
            message_rows(
                "sensor_msgs/msg/JointState",
                torque_template,
                {**_stamp_columns("header.stamp", ns), "effort": effort},
                n,
            ),
            ns,
            ns,
        )
    half_yaw = yaw / 2
    odom_template = _template(
        "nav_msgs/msg/Odometry", **{"header.frame_id": "world", "child_frame_id": "deck"}
    )
    # Ship motion is published ahead of the clock: logged when the sample before it is due.
    ship_log = np.maximum(0, ship_ns - ship_ns[1] if ship_n > 1 else ship_ns)
    add(
        "/ship/odom",
        "nav_msgs/msg/Odometry",
        SHIP_QOS,
        message_rows(
            "nav_msgs/msg/Odometry",
            odom_template,
            {
                **_stamp_columns("header.stamp", ship_ns),
                "pose.pose.position.z": heave,
                "pose.pose.orientation.z": np.sin(half_yaw),
                "pose.pose.orientation.w": np.cos(half_yaw),
            },
            ship_n,
        ),
        ship_log,
        ship_ns,
    )
    accel_template = _template("geometry_msgs/msg/AccelStamped", **{"header.frame_id": "deck"})
    add(
        "/ship/accel",
        "geometry_msgs/msg/AccelStamped",
        SHIP_QOS,
        message_rows(
            "geometry_msgs/msg/AccelStamped",
            accel_template,
            {
                **_stamp_columns("header.stamp", ship_ns),
                "accel.linear.z": -spec.heave * spec.ship_omega**2 * np.sin(spec.ship_omega * ship_t),
            },
            ship_n,
        ),
        ship_log,
        ship_ns,
    )
    writer = RunWriter(
        path,
        overwrite=overwrite,
        chunk_size=chunk_size,
        metadata={"shipsim_run": {"seed": "7", "parameters": "synthetic: true\n"}},
    )
    for topic, (type_name, qos, *_rest) in streams.items():
        writer.add_topic(topic, type_name, qos)
    writer.add_topic("/arm/setpoint", "geometry_msgs/msg/PointStamped", STATE_QOS)
    writer.add_topic(
        "/arm/active_controller",
        "std_msgs/msg/String",
        rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile(depth=0, durability="transient_local")]),
    )
    writer.add_topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", STATE_QOS)
    events = _events(spec)
    counts = {topic: len(s[3]) for topic, s in streams.items()}
    # Write in log-time order, as a recorder would receive them.
    order = sorted(((int(log), topic, i) for topic, s in streams.items() for i, log in enumerate(s[3])))
    merged = _merge(order, events)
    for log, topic, item in merged:
        if isinstance(item, bytes):
            writer.write(topic, item, log, log)
        else:
            _, _, rows, log_ns, publish_ns = streams[topic]
            writer.write(topic, rows[item].tobytes(), int(log_ns[item]), int(publish_ns[item]))
    writer.close()
    for _, topic, _ in events:
        counts[topic] = counts.get(topic, 0) + 1
    return counts


def _events(spec):
    """(log ns, topic, CDR) of the sparse messages: setpoint, controller selections, diagnostics."""

    def encode(type_name, message):
        return message_types.serialize(message_types.build(type_name, message))

    point = _template("geometry_msgs/msg/PointStamped", **{"header.frame_id": "deck"})
    point["point"] = dict(zip("xyz", spec.setpoint))
    events = [(0, "/arm/setpoint", encode("geometry_msgs/msg/PointStamped", point))]
    for start, name in ((0.0, "pd"), (spec.duration / 2, "rlc")):
        events.append(
            (round(start * 1e9), "/arm/active_controller", encode("std_msgs/msg/String", {"data": name}))
        )
    watchdog_at = round(spec.duration / 4 * 1e9)
    for second in range(int(spec.duration) + 1):
        stamp = second * 1_000_000_000
        statuses = [
            {
                "level": 0,
                "name": "simulator: real-time factor",
                "message": "ok",
                "hardware_id": "",
                "values": [{"key": "real_time_factor", "value": "1.0"}],
            }
        ]
        events.append(
            (
                stamp,
                "/diagnostics",
                encode(
                    "diagnostic_msgs/msg/DiagnosticArray",
                    {"header": {"stamp": _time(stamp), "frame_id": ""}, "status": statuses},
                ),
            )
        )
    events.append(
        (
            watchdog_at,
            "/diagnostics",
            encode(
                "diagnostic_msgs/msg/DiagnosticArray",
                {
                    "header": {"stamp": _time(watchdog_at), "frame_id": ""},
                    "status": [
                        {
                            "level": 1,
                            "name": "simulator: command watchdog",
                            "message": "command timeout: held last torque",
                            "hardware_id": "",
                            "values": [{"key": "step", "value": "1000"}],
                        }
                    ],
                },
            ),
        )
    )
    return sorted(events, key=lambda e: e[0])


def _time(ns):
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def _merge(dense, sparse):
    """Dense (log, topic, row) and sparse (log, topic, bytes) in one log-time order."""
    result, k = [], 0
    for log, topic, row in dense:
        while k < len(sparse) and sparse[k][0] <= log:
            result.append(sparse[k])
            k += 1
        result.append((log, topic, row))
    result.extend(sparse[k:])
    return result

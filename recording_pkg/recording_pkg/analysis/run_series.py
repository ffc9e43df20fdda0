"""The time series of a run that the analysis uses, loaded once from its MCAP file.

Times are seconds of sim time: header stamps for stamped state (tip poses, ship motion,
joint states, torque commands, setpoints, diagnostics) and log time (receive time) for
the controller selection, which has no stamp: /arm/active_controller_state (what the
simulator applies) when recorded, else the requests on /arm/active_controller. The first
URDF on /robot_description is kept (the tip of a joint setpoint, tip_reference; the
joints' effort limits). The deck's acceleration is /ship/accel's linear part (deck
axes, as sea_state publishes it), the wave elevation the z of /ship/wave_elevation.
Missing topics give None.
"""

import re
from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np

from recording_pkg.run_file.reader import open_run
from recording_pkg.run_file.columns import load_topics

TIP_DECK, TIP_WORLD, SETPOINT, ODOMETRY = (
    "/arm/tip_pose",
    "/arm/tip_pose_world",
    "/arm/setpoint",
    "/ship/odom",
)
JOINT_STATES, ACTIVE_CONTROLLER, DIAGNOSTICS = "/joint_states", "/arm/active_controller", "/diagnostics"
ROBOT_DESCRIPTION = "/robot_description"
ACCELERATION, WAVE_ELEVATION = "/ship/accel", "/ship/wave_elevation"
# The simulator's confirmed selection: a refused request on /arm/active_controller is not a switch.
ACTIVE_CONTROLLER_STATE = "/arm/active_controller_state"
# The simulator's hydraulic actuators (JointState entries 'joint/cylinder', 'joint/spool',
# 'joint/pressure_a', 'joint/pressure_b'; docs/interfaces.md), when any joint is hydraulic.
ACTUATORS = "/arm/actuators"
_TORQUE_TOPIC = re.compile(r"^/controllers/([^/]+)/joint_torque$")


@dataclass
class Series:
    t: np.ndarray  # (n,) s
    values: np.ndarray  # (n, k) or (n,) object
    names: Optional[list] = None  # joint names, frame id ... when meaningful


@dataclass
class RunSeries:
    path: str
    truncated: Optional[str]
    metadata: Dict[str, Dict[str, str]]
    counts: Dict[str, int]
    tip_deck: Optional[Series] = None
    tip_world: Optional[Series] = None
    setpoint: Optional[Series] = None  # values (n, 3); names = [frame_id]
    deck_position: Optional[Series] = None  # world position of deck (n, 3)
    deck_orientation: Optional[Series] = None  # quaternion xyzw (n, 4)
    deck_acceleration: Optional[Series] = (
        None  # linear acceleration of the deck origin, deck axes (n, 3) m/s²
    )
    wave_elevation: Optional[Series] = None  # (n,) m at the ship reference point
    joint_effort: Optional[Series] = None
    joint_position: Optional[Series] = None  # names = joint names
    controller_torque: Dict[str, Series] = field(default_factory=dict)
    active_controller: Optional[Series] = None
    diagnostics: Optional[Series] = None  # values: list of DiagnosticStatus dicts per message
    robot_description: Optional[str] = None  # the first URDF on /robot_description
    actuator_position: Optional[Series] = None  # /arm/actuators position (n, 4 m); names its entries
    actuator_effort: Optional[Series] = None  # /arm/actuators effort (force N, current mA)


def _seconds(ns):
    return np.asarray(ns, dtype=np.int64) / 1e9


def _by_stamp(entry, key):
    """Series of entry[key] on header stamps, sorted by stamp, repeated stamps kept once."""
    stamps, first = np.unique(entry["publish_time"], return_index=True)
    return Series(_seconds(stamps), entry[key][first])


def load_run_series(path):
    """RunSeries of the MCAP run at `path` (RunFileError for a file that is not a run)."""
    run = open_run(path)
    topics = run.topics()
    request = {
        TIP_DECK: ["pose.position"],
        TIP_WORLD: ["pose.position"],
        ODOMETRY: ["pose.pose.position", "pose.pose.orientation"],
        JOINT_STATES: ["name", "effort", "position"],
        ACTIVE_CONTROLLER: ["data"],
        ACTIVE_CONTROLLER_STATE: ["data"],
        DIAGNOSTICS: ["status"],
    }
    if topics.get(ACCELERATION) == "geometry_msgs/msg/AccelStamped":
        request[ACCELERATION] = ["accel.linear"]
    if topics.get(WAVE_ELEVATION) == "geometry_msgs/msg/PointStamped":
        request[WAVE_ELEVATION] = ["point"]
    if topics.get(ROBOT_DESCRIPTION) == "std_msgs/msg/String":
        request[ROBOT_DESCRIPTION] = ["data"]
    if topics.get(SETPOINT) == "geometry_msgs/msg/PointStamped":
        request[SETPOINT] = ["point", "header.frame_id"]
    if topics.get(ACTUATORS) == "sensor_msgs/msg/JointState":
        request[ACTUATORS] = ["name", "position", "effort"]
    torque_topics = {t: m.group(1) for t in topics if (m := _TORQUE_TOPIC.match(t))}
    for topic in torque_topics:
        request[topic] = ["name", "effort"]
    data = load_topics(run, {t: f for t, f in request.items() if t in topics})
    run.close()  # what follows uses the arrays, the metadata and the note
    series = RunSeries(
        path=str(path),
        truncated=run.truncated,
        metadata=run.metadata,
        counts={t: len(v["log_time"]) for t, v in data.items()},
    )
    if data.get(TIP_DECK) is not None and len(data[TIP_DECK]["log_time"]):
        series.tip_deck = _by_stamp(data[TIP_DECK], "pose.position")
    if data.get(TIP_WORLD) is not None and len(data[TIP_WORLD]["log_time"]):
        series.tip_world = _by_stamp(data[TIP_WORLD], "pose.position")
    if data.get(SETPOINT) is not None and len(data[SETPOINT]["log_time"]):
        entry = data[SETPOINT]
        order = np.argsort(entry["publish_time"], kind="stable")
        series.setpoint = Series(
            _seconds(entry["publish_time"][order]),
            entry["point"][order],
            [str(f) for f in entry["header.frame_id"][order]],
        )
    if data.get(ODOMETRY) is not None and len(data[ODOMETRY]["log_time"]):
        series.deck_position = _by_stamp(data[ODOMETRY], "pose.pose.position")
        series.deck_orientation = _by_stamp(data[ODOMETRY], "pose.pose.orientation")
    if data.get(ACCELERATION) is not None and len(data[ACCELERATION]["log_time"]):
        series.deck_acceleration = _by_stamp(data[ACCELERATION], "accel.linear")
    if data.get(WAVE_ELEVATION) is not None and len(data[WAVE_ELEVATION]["log_time"]):
        elevation = _by_stamp(data[WAVE_ELEVATION], "point")
        series.wave_elevation = Series(elevation.t, np.asarray(elevation.values, dtype=float)[:, 2])
    if data.get(JOINT_STATES) is not None and len(data[JOINT_STATES]["log_time"]):
        series.joint_effort = _per_joint(data[JOINT_STATES], "effort")
        try:  # positions only serve to find the URDF's tip link (tip_reference): optional
            series.joint_position = _per_joint(data[JOINT_STATES], "position")
        except ValueError:
            series.joint_position = None
    if data.get(ACTUATORS) is not None and len(data[ACTUATORS]["log_time"]):
        series.actuator_position = _per_joint(data[ACTUATORS], "position")
        series.actuator_effort = _per_joint(data[ACTUATORS], "effort")
    for topic, controller in torque_topics.items():
        if len(data[topic]["log_time"]):
            series.controller_torque[controller] = _per_joint(data[topic], "effort")
    selection = (
        ACTIVE_CONTROLLER_STATE
        if len(data.get(ACTIVE_CONTROLLER_STATE, {}).get("log_time", []))
        else ACTIVE_CONTROLLER
    )
    if data.get(selection) is not None and len(data[selection]["log_time"]):
        entry = data[selection]
        series.active_controller = Series(_seconds(entry["log_time"]), entry["data"])
    if data.get(ROBOT_DESCRIPTION) is not None and len(data[ROBOT_DESCRIPTION]["log_time"]):
        series.robot_description = str(data[ROBOT_DESCRIPTION]["data"][0])
    if data.get(DIAGNOSTICS) is not None and len(data[DIAGNOSTICS]["log_time"]):
        entry = data[DIAGNOSTICS]
        series.diagnostics = Series(_seconds(entry["publish_time"]), entry["status"])
    return series


def _per_joint(entry, key):
    """`key` (effort, position) per joint; the joint names of the first message (a changing
    set is refused)."""
    series = _by_stamp(entry, key)
    names = entry["name"][0]
    values = series.values
    if values.dtype == object:
        raise ValueError(f"the number of joints changes during the run; {key} cannot be tabulated")
    return Series(series.t, values, list(names))

"""The simulator's outgoing messages built from an ArmSimulation; message types only, no rclpy.

The node publishes these and the in-process runner records the same ones, so a run
through the graph and one in process carry identical bytes for identical states.
"""

import numpy as np
import pinocchio
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from shipsim_common.stamps import ns_to_time
from visualization_msgs.msg import Marker, MarkerArray

WORLD_FRAME = "world"
DECK_FRAME = "deck"
DECK_SIZE = (4.0, 3.0, 0.05)  # m, drawn for viewers only
PAYLOAD_RADIUS = 0.15  # m, drawn for viewers only


def clock_message(t_ns):
    return Clock(clock=ns_to_time(t_ns))


def joint_state_message(simulation):
    """/joint_states at the simulation's time: position, velocity, and the effort applied
    over the step that ended there (zero before the first step)."""
    message = JointState()
    message.header.stamp = ns_to_time(simulation.t_ns)
    message.name = list(simulation.arm.joint_names)
    message.position = simulation.q.tolist()
    message.velocity = simulation.v.tolist()
    message.effort = simulation.effort.tolist()
    return message


# /arm/actuators: per hydraulic joint J four entries of a JointState (docs/interfaces.md).
ACTUATOR_ENTRIES = ("cylinder", "spool", "pressure_a", "pressure_b")


def actuator_state_message(simulation):
    """/arm/actuators at the simulation's time, or None without hydraulic joints: for
    joint J, 'J/cylinder' (position: pin-to-pin length m, velocity: its rate m/s, effort:
    p_A A_A - p_B A_B N), 'J/spool' (position: opening -1..1, velocity: its rate 1/s,
    effort: valve current mA), 'J/pressure_a' and 'J/pressure_b' (position: absolute
    pressure Pa)."""
    hydraulics = simulation.hydraulics
    if hydraulics is None:
        return None
    message = JointState()
    message.header.stamp = ns_to_time(simulation.t_ns)
    names, position, velocity, effort = [], [], [], []
    for joint, length, rate, force, spool, spool_rate, current, p_a, p_b in hydraulics.readings(
        simulation.q.tolist(), simulation.v.tolist()
    ):
        names += [f"{joint}/{entry}" for entry in ACTUATOR_ENTRIES]
        position += [length, spool, p_a, p_b]
        velocity += [rate, spool_rate, 0.0, 0.0]
        effort += [force, current, 0.0, 0.0]
    message.name, message.position, message.velocity, message.effort = names, position, velocity, effort
    return message


def _pose(t_ns, frame, position, rotation):
    message = PoseStamped()
    message.header.stamp = ns_to_time(t_ns)
    message.header.frame_id = frame
    message.pose.position.x, message.pose.position.y, message.pose.position.z = (float(p) for p in position)
    # Column-major: eigenpy 3.13 leaks the copy it makes of a row-major 3x3 (about 80 B a
    # quaternion, two per published state: 0.5 MB a minute at 50 Hz).
    x, y, z, w = pinocchio.Quaternion(np.asfortranarray(rotation, dtype=float)).coeffs()
    orientation = message.pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = float(x), float(y), float(z), float(w)
    return message


def tip_pose_messages(simulation):
    """(/arm/tip_pose in `deck`, /arm/tip_pose_world in `world`) at the simulation's time."""
    (relative, relative_rotation), (position, rotation) = simulation.tip_poses()
    return (
        _pose(simulation.t_ns, DECK_FRAME, relative, relative_rotation),
        _pose(simulation.t_ns, WORLD_FRAME, position, rotation),
    )


def marker_array(simulation):
    """/arm/markers: the deck as a plate, the arm as a line through its joints, the payload."""
    base = simulation.current_base()
    stamp = ns_to_time(simulation.t_ns)
    deck = Marker(type=Marker.CUBE, action=Marker.ADD, ns="deck", id=0)
    deck_pose = _pose(simulation.t_ns, WORLD_FRAME, base.configuration[:3], base.rotation).pose
    deck.pose = deck_pose
    deck.scale.x, deck.scale.y, deck.scale.z = DECK_SIZE
    deck.color.r, deck.color.g, deck.color.b, deck.color.a = 0.5, 0.5, 0.55, 1.0
    points = simulation.arm.dynamics.link_positions(simulation.q, base)
    arm = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns="arm", id=1)
    arm.pose.orientation.w = 1.0
    arm.points = [
        Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in [base.configuration[:3]] + points
    ]
    arm.scale.x = 0.08
    arm.color.r, arm.color.g, arm.color.b, arm.color.a = 0.9, 0.6, 0.1, 1.0
    payload = Marker(type=Marker.SPHERE, action=Marker.ADD, ns="payload", id=2)
    payload.pose.position = arm.points[-1]
    payload.pose.orientation.w = 1.0
    payload.scale.x = payload.scale.y = payload.scale.z = 2 * PAYLOAD_RADIUS
    payload.color.r, payload.color.g, payload.color.b, payload.color.a = 0.2, 0.3, 0.8, 1.0
    for marker in (deck, arm, payload):
        marker.header.stamp = stamp
        marker.header.frame_id = WORLD_FRAME
    return MarkerArray(markers=[deck, arm, payload])


def diagnostics_message(t_ns, level, summary, values, hardware_id="arm"):
    """/diagnostics with one status 'simulator'; `values` a dict shown as key/value pairs."""
    status = DiagnosticStatus(
        level=level,
        name="simulator",
        message=summary,
        hardware_id=hardware_id,
        values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()],
    )
    message = DiagnosticArray(status=[status])
    message.header.stamp = ns_to_time(t_ns)
    return message

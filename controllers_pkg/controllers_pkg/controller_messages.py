"""The controllers' messages ⇄ core values; message types only, no rclpy.

Setpoints come on two topics because a ROS topic has one type:
- /arm/setpoint, geometry_msgs/PointStamped: a tip point, header.frame_id `deck` (hold
  it relative to the deck) or `world` (hold it still in space);
- /arm/setpoint_joints, sensor_msgs/JointState: a joint target, `position` by `name`
  (every joint once; without names, all joints in the arm's order).
Commands go out as sensor_msgs/JointState (name + effort) stamped with the state they answer.
"""

from array import array

from sensor_msgs.msg import JointState

from controllers_pkg.setpoints import Setpoint, SetpointRefused


def point_setpoint(message):
    """Setpoint of a PointStamped (its frame_id is the setpoint's frame; refused later if unknown)."""
    point = message.point
    return Setpoint(message.header.frame_id, [point.x, point.y, point.z])


def joint_setpoint(message, joint_names):
    """Setpoint("joint", ...) of a JointState, positions reordered to `joint_names`."""
    positions = list(message.position)
    if not message.name:
        return Setpoint("joint", positions)
    unknown = [name for name in message.name if name not in joint_names]
    if unknown or len(message.name) != len(positions) or sorted(message.name) != sorted(joint_names):
        raise SetpointRefused(
            f"a joint setpoint needs one position for each of {', '.join(joint_names)}, got names "
            f"{list(message.name)} with {len(positions)} positions"
        )
    by_name = dict(zip(message.name, positions))
    return Setpoint("joint", [by_name[name] for name in joint_names])


def joint_state_values(message, joint_names):
    """(q, v) of /joint_states in the arm's joint order: the message's own sequences when
    it is in that order (the usual case, no copy), else reordered lists; ValueError
    naming what is wrong."""
    names, position, velocity = message.name, message.position, message.velocity
    if names == joint_names and len(position) == len(velocity) == len(names):
        return position, velocity
    names = list(names)
    if names != list(joint_names):
        if sorted(names) != sorted(joint_names):
            raise ValueError(f"/joint_states names {names} are not the arm's joints {list(joint_names)}")
        order = [names.index(name) for name in joint_names]
    else:
        order = range(len(names))
    if len(position) != len(names) or len(velocity) != len(names):
        raise ValueError(
            f"/joint_states has {len(position)} positions and {len(velocity)} "
            f"velocities for {len(names)} joints"
        )
    return [position[i] for i in order], [velocity[i] for i in order]


def torque_message(stamp, joint_names, torque, message=None):
    """The command: name + effort, header.stamp = the answered state's stamp. `message`,
    when given, is a command built before for the same `joint_names`, refilled instead of
    building another (a JointState costs more to build than to fill)."""
    if message is None:
        message = JointState(name=list(joint_names))
    message.header.stamp = stamp
    message.effort = array("d", torque)
    return message

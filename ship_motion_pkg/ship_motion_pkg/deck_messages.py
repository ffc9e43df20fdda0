"""DeckSample ⇄ ROS messages, in the frames of the contract (docs/design.md); no rclpy.

More in docs/ship_motion.md (ship_motion_pkg.deck_messages).
"""

import numpy as np
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from shipsim_common.stamps import ns_to_time, time_to_ns

from shipsim_common.rotations import Attitude, rpy_from_quaternion
from ship_motion_pkg.deck_motion import SAMPLE_FIELDS, DeckMotion, DeckSample

WORLD_FRAME = "world"
DECK_FRAME = "deck"

# A row of FIELDS numbers: the Odometry's pose position (3) and orientation (x, y, z, w),
# its twist linear (3) and angular (3), the AccelStamped's linear (3) and angular (3).
FIELDS = 19
_POSITION, _QUATERNION, _DECK_VECTORS = slice(0, 3), slice(3, 7), slice(7, 19)


def motion_to_fields(motion):
    """(n, FIELDS) rows of the messages of the n samples of `motion` (anything with the
    DeckSample fields as (n, 3) arrays in `world`, e.g. a DeckMotion, whose Attitude is used)."""
    attitude = (
        motion.attitude if isinstance(motion, DeckMotion) else Attitude(np.asarray(motion.orientation_rpy).T)
    )
    # (3, 4, n): the four vectors of each sample, component-major (a DeckMotion's arrays are views of such).
    world = np.array(
        [
            motion.linear_velocity.T,
            motion.angular_velocity.T,
            motion.linear_acceleration.T,
            motion.angular_acceleration.T,
        ]
    ).swapaxes(0, 1)
    deck = attitude.to_deck(world).swapaxes(0, 1).reshape(12, -1)
    return np.concatenate([motion.position.T, attitude.quaternion(), deck]).T.copy()


def fields_to_samples(fields):
    """The six DeckSample fields, each (n, 3) in `world`, of (n, FIELDS) message rows:
    (position, orientation_rpy, linear_velocity, angular_velocity, linear_acceleration,
    angular_acceleration)."""
    fields = np.asarray(fields, dtype=float)
    attitude = Attitude(rpy_from_quaternion(fields[:, _QUATERNION]).T)
    # (3, 4, n), as in motion_to_fields.
    world = attitude.to_world(fields[:, _DECK_VECTORS].reshape(-1, 4, 3).transpose(2, 1, 0)).transpose(
        2, 1, 0
    )
    return (fields[:, _POSITION], attitude.rpy.T, world[:, 0], world[:, 1], world[:, 2], world[:, 3])


def deck_samples(fields):
    """[DeckSample] of (n, FIELDS) message rows (each field a row view of one array per field)."""
    return list(map(DeckSample, *fields_to_samples(fields)))


def _set_vector(target, values):
    target.x, target.y, target.z = values


def fields_to_messages(t_ns, row):
    """(Odometry, AccelStamped) stamped `t_ns` (int ns) carrying the FIELDS floats of `row`."""
    row = [float(x) for x in row]
    stamp = ns_to_time(int(t_ns))
    odom = Odometry()
    odom.header.stamp = stamp
    odom.header.frame_id = WORLD_FRAME
    odom.child_frame_id = DECK_FRAME
    pose, twist = odom.pose.pose, odom.twist.twist
    _set_vector(pose.position, row[0:3])
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = row[3:7]
    _set_vector(twist.linear, row[7:10])
    _set_vector(twist.angular, row[10:13])
    accel = AccelStamped()
    accel.header.stamp = stamp
    accel.header.frame_id = DECK_FRAME
    _set_vector(accel.accel.linear, row[13:16])
    _set_vector(accel.accel.angular, row[16:19])
    return odom, accel


def messages_to_fields(odom, accel):
    """(t_ns, [FIELDS floats]) of a matching Odometry + AccelStamped pair.

    ValueError when the stamps differ or the frames are not those of the contract.
    """
    t_ns = time_to_ns(odom.header.stamp)
    if time_to_ns(accel.header.stamp) != t_ns:
        raise ValueError(f"odometry stamped {t_ns} ns but acceleration {time_to_ns(accel.header.stamp)} ns")
    frames = (odom.header.frame_id, odom.child_frame_id, accel.header.frame_id)
    if frames != (WORLD_FRAME, DECK_FRAME, DECK_FRAME):
        raise ValueError(
            f"frames (odom, child, accel) must be ({WORLD_FRAME}, {DECK_FRAME}, {DECK_FRAME}), got {frames}"
        )
    pose, twist, acc = odom.pose.pose, odom.twist.twist, accel.accel
    p, o = pose.position, pose.orientation
    return t_ns, [
        p.x,
        p.y,
        p.z,
        o.x,
        o.y,
        o.z,
        o.w,
        *(c for v in (twist.linear, twist.angular, acc.linear, acc.angular) for c in (v.x, v.y, v.z)),
    ]


def messages_to_sample(odom, accel):
    """(t_ns, DeckSample in `world`) of a matching Odometry + AccelStamped pair.

    ValueError when the stamps differ or the frames are not those of the contract.
    """
    t_ns, row = messages_to_fields(odom, accel)
    return t_ns, deck_samples(np.array([row]))[0]


def sample_to_messages(t_ns, sample):
    """(Odometry, AccelStamped) of the DeckSample `sample` stamped `t_ns` (int ns)."""
    one = DeckSample(
        *(np.asarray(getattr(sample, name), dtype=float).reshape(1, 3) for name in SAMPLE_FIELDS)
    )
    return fields_to_messages(t_ns, motion_to_fields(one)[0])


def imu_message(t_ns, orientation, angular_velocity, specific_force):
    """sensor_msgs/Imu in frame `deck`: quaternion (x, y, z, w) of `deck` in `world`,
    angular velocity [rad/s] and specific force [m/s²] in `deck` axes."""
    message = Imu()
    message.header.stamp = ns_to_time(int(t_ns))
    message.header.frame_id = DECK_FRAME
    o = message.orientation
    o.x, o.y, o.z, o.w = map(float, orientation)
    _set_vector(message.angular_velocity, map(float, angular_velocity))
    _set_vector(message.linear_acceleration, map(float, specific_force))
    return message


def wave_elevation_message(t_ns, elevation):
    """geometry_msgs/PointStamped in `world` with z = the wave elevation [m]."""
    message = PointStamped()
    message.header.stamp = ns_to_time(int(t_ns))
    message.header.frame_id = WORLD_FRAME
    message.point.z = float(elevation)
    return message

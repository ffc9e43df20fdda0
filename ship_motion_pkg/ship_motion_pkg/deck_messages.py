"""DeckSample ⇄ ROS messages, in the frames of the contract (docs/design.md); no rclpy.

/ship/odom (nav_msgs/Odometry): header.frame_id `world`, child_frame_id `deck`; pose =
the deck in `world`; twist in `deck`: Rᵀv and Rᵀω (REP 105).
/ship/accel (geometry_msgs/AccelStamped): frame `deck`; Rᵀ·d²p/dt² and Rᵀ·dω/dt.
/ship/imu (sensor_msgs/Imu): frame `deck`; orientation of `deck` in `world`, angular
velocity and specific force in `deck`.
/ship/wave_elevation (geometry_msgs/PointStamped): frame `world`; z is the wave
elevation at the ship reference point, x = y = 0.
The simulator, the controllers and the in-process runner convert with these same
functions, so the graph and the runner see the same numbers.
"""
import numpy as np
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu
from shipsim_common.stamps import ns_to_time, time_to_ns

from ship_motion_pkg.attitude import quaternion_from_rpy, rotation_matrix, rpy_from_quaternion
from ship_motion_pkg.deck_motion import DeckSample

WORLD_FRAME = "world"
DECK_FRAME = "deck"


def _set_vector(target, values):
    target.x, target.y, target.z = map(float, values)


def _vector(source):
    return np.array([source.x, source.y, source.z])


def _set_quaternion(target, quaternion):
    target.x, target.y, target.z, target.w = map(float, quaternion)


def _quaternion(source):
    return np.array([source.x, source.y, source.z, source.w])


def _deck_frame(rpy, world_vectors):
    """Rᵀ·v for each (..., 3) vector in `world_vectors`, R = R(rpy)."""
    rotation_t = np.swapaxes(rotation_matrix(rpy), -1, -2)
    return [np.einsum("...ij,...j->...i", rotation_t, v) for v in world_vectors]


def _messages(t_ns, position, quaternion, velocity, rate, acceleration, angular_acceleration):
    stamp = ns_to_time(int(t_ns))
    odom = Odometry()
    odom.header.stamp = stamp
    odom.header.frame_id = WORLD_FRAME
    odom.child_frame_id = DECK_FRAME
    _set_vector(odom.pose.pose.position, position)
    _set_quaternion(odom.pose.pose.orientation, quaternion)
    _set_vector(odom.twist.twist.linear, velocity)
    _set_vector(odom.twist.twist.angular, rate)
    accel = AccelStamped()
    accel.header.stamp = stamp
    accel.header.frame_id = DECK_FRAME
    _set_vector(accel.accel.linear, acceleration)
    _set_vector(accel.accel.angular, angular_acceleration)
    return odom, accel


def sample_to_messages(t_ns, sample):
    """(Odometry, AccelStamped) of the DeckSample `sample` stamped `t_ns` (int ns)."""
    deck = _deck_frame(sample.orientation_rpy, [sample.linear_velocity, sample.angular_velocity,
                                                sample.linear_acceleration, sample.angular_acceleration])
    return _messages(t_ns, sample.position, quaternion_from_rpy(sample.orientation_rpy), *deck)


def motion_to_messages(stamps_ns, motion):
    """[(Odometry, AccelStamped)] for each row of the DeckMotion `motion`, stamped
    `stamps_ns`; the same messages as `sample_to_messages`, rotations done at once."""
    deck = _deck_frame(motion.orientation_rpy, [motion.linear_velocity, motion.angular_velocity,
                                                motion.linear_acceleration, motion.angular_acceleration])
    rows = zip(stamps_ns, motion.position.tolist(), quaternion_from_rpy(motion.orientation_rpy).tolist(),
               *(d.tolist() for d in deck))
    return [_messages(*row) for row in rows]


def messages_to_sample(odom, accel):
    """(t_ns, DeckSample in `world`) of a matching Odometry + AccelStamped pair.

    ValueError when the stamps differ or the frames are not those of the contract.
    """
    t_ns = time_to_ns(odom.header.stamp)
    if time_to_ns(accel.header.stamp) != t_ns:
        raise ValueError(f"odometry stamped {t_ns} ns but acceleration {time_to_ns(accel.header.stamp)} ns")
    frames = (odom.header.frame_id, odom.child_frame_id, accel.header.frame_id)
    if frames != (WORLD_FRAME, DECK_FRAME, DECK_FRAME):
        raise ValueError(f"frames (odom, child, accel) must be ({WORLD_FRAME}, {DECK_FRAME}, {DECK_FRAME}), got {frames}")
    rpy = rpy_from_quaternion(_quaternion(odom.pose.pose.orientation))
    rotation = rotation_matrix(rpy)
    return t_ns, DeckSample(
        position=_vector(odom.pose.pose.position),
        orientation_rpy=rpy,
        linear_velocity=rotation @ _vector(odom.twist.twist.linear),
        angular_velocity=rotation @ _vector(odom.twist.twist.angular),
        linear_acceleration=rotation @ _vector(accel.accel.linear),
        angular_acceleration=rotation @ _vector(accel.accel.angular))


def imu_message(t_ns, orientation, angular_velocity, specific_force):
    """sensor_msgs/Imu in frame `deck`: quaternion (x, y, z, w) of `deck` in `world`,
    angular velocity [rad/s] and specific force [m/s²] in `deck` axes."""
    message = Imu()
    message.header.stamp = ns_to_time(int(t_ns))
    message.header.frame_id = DECK_FRAME
    _set_quaternion(message.orientation, orientation)
    _set_vector(message.angular_velocity, angular_velocity)
    _set_vector(message.linear_acceleration, specific_force)
    return message


def wave_elevation_message(t_ns, elevation):
    """geometry_msgs/PointStamped in `world` with z = the wave elevation [m]."""
    message = PointStamped()
    message.header.stamp = ns_to_time(int(t_ns))
    message.header.frame_id = WORLD_FRAME
    message.point.z = float(elevation)
    return message

"""/tf for 3D viewers, derived from the recorded ship and arm state (the graph has no tf2).

- From /ship/odom: `world` -> `deck` (the Odometry's frame_id -> child_frame_id, its pose).
- From /joint_states and the URDF on /robot_description: every URDF joint's parent ->
  child link transform (Pinocchio forward kinematics), and `deck` -> the URDF's root
  link as identity when the root has another name (the arm is bolted at the `deck`
  origin, see docs/interfaces.md "Frames").
Each tf2_msgs/TFMessage (from rosbags' typestore: tf2_msgs has no wheel) carries the
stamp of the message it comes from. Viewers need far less than the control rate, so
each source is decimated to `rate_hz` on its header stamps (the first message at or
after each multiple of 1/rate_hz; 0 keeps every message).
"""

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.run_file.urdf_kinematics import UrdfError, UrdfKinematics

TF_TYPE = "tf2_msgs/msg/TFMessage"
_IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


class _Decimator:
    def __init__(self, rate_hz):
        self.period = round(1e9 / rate_hz) if rate_hz > 0 else 0
        self.next = None

    def due(self, stamp):
        if self.period == 0:
            return True
        if self.next is not None and self.next - self.period <= stamp < self.next:
            return False
        self.next = (stamp // self.period + 1) * self.period
        return True


def tf_message_cdr(transforms):
    """CDR of a TFMessage; `transforms` are (stamp_ns, parent, child, xyz, quaternion_xyzw)."""
    make = message_types.message
    return message_types.serialize(
        make(
            TF_TYPE,
            transforms=[
                make(
                    "geometry_msgs/msg/TransformStamped",
                    header=make("std_msgs/msg/Header", stamp=message_types.stamp(stamp_ns), frame_id=parent),
                    child_frame_id=child,
                    transform=make(
                        "geometry_msgs/msg/Transform",
                        translation=make("geometry_msgs/msg/Vector3", **dict(zip("xyz", map(float, xyz)))),
                        rotation=make("geometry_msgs/msg/Quaternion", **dict(zip("xyzw", map(float, q)))),
                    ),
                )
                for stamp_ns, parent, child, xyz, q in transforms
            ],
        )
    )


class TfSynthesizer:
    """Turn raw source messages into TFMessage CDR: `offer(topic, data) -> [(cdr, stamp_ns)]`."""

    topic = "/tf"
    type_name = TF_TYPE
    # tf2_ros' dynamic broadcaster QoS: reliable, volatile, keep last 100.
    qos_yaml = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile(depth=100)])

    def __init__(
        self,
        rate_hz=50.0,
        odometry_topic="/ship/odom",
        joint_states_topic="/joint_states",
        description_topic="/robot_description",
        mount_frame="deck",
    ):
        if rate_hz < 0:
            raise ValueError(f"tf rate {rate_hz} Hz must be >= 0 (0 keeps every message)")
        self.type_hash = message_types.type_hash(self.type_name)
        self.odometry_topic, self.joint_states_topic, self.description_topic = (
            odometry_topic,
            joint_states_topic,
            description_topic,
        )
        self.source_topics = frozenset((odometry_topic, joint_states_topic, description_topic))
        self.mount_frame = mount_frame
        self._odometry_due = _Decimator(rate_hz)
        self._joints_due = _Decimator(rate_hz)
        self.kinematics = None
        self.problem = None  # why the last robot description gave no arm transforms

    def offer(self, topic, data):
        """The TFMessages (CDR, stamp ns) that the source message `data` on `topic` gives."""
        try:
            return self._offer(topic, data)
        except Exception as error:  # a malformed message or URDF must not stop the recording
            self.problem = f"no {self.topic} from a malformed {topic} message: {error}"
            return []

    def _offer(self, topic, data):
        if topic == self.description_topic:
            urdf = message_types.deserialize(data, "std_msgs/msg/String").data
            try:
                self.kinematics, self.problem = UrdfKinematics(urdf), None
            except UrdfError as error:
                self.kinematics, self.problem = None, f"no arm transforms on {self.topic}: {error}"
            return []
        if topic == self.odometry_topic:
            stamp = message_types.stamp_ns(data)
            if not self._odometry_due.due(stamp):
                return []
            odometry = message_types.deserialize(data, "nav_msgs/msg/Odometry")
            pose = odometry.pose.pose
            translation = [pose.position.x, pose.position.y, pose.position.z]
            rotation = [pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w]
            return [
                (
                    tf_message_cdr(
                        [(stamp, odometry.header.frame_id, odometry.child_frame_id, translation, rotation)]
                    ),
                    stamp,
                )
            ]
        if topic == self.joint_states_topic and self.kinematics is not None:
            stamp = message_types.stamp_ns(data)
            if not self._joints_due.due(stamp):
                return []
            state = message_types.deserialize(data, "sensor_msgs/msg/JointState")
            transforms = [
                (stamp, parent, child, xyz, quaternion)
                for parent, child, xyz, quaternion in self.kinematics.joint_transforms(
                    list(state.name), list(state.position)
                )
            ]
            if self.kinematics.root_link != self.mount_frame:
                transforms.insert(0, (stamp, self.mount_frame, self.kinematics.root_link, *_IDENTITY))
            return [(tf_message_cdr(transforms), stamp)]
        return []

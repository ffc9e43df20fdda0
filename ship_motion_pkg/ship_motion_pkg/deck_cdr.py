"""sea_state's messages as CDR bytes, straight from and to the numbers they carry.

Building an Odometry in Python (with its two 36-element covariances) and converting it
for the middleware costs several times more than computing the sample; so sea_state
publishes, and the simulator subscribes, serialized messages. The layout is the
standard ROS 2 CDR encoding (little-endian, 4-byte encapsulation header, each primitive
aligned to its size from the end of that header) of nav_msgs/Odometry and
geometry_msgs/AccelStamped (and sensor_msgs/Imu, geometry_msgs/PointStamped, written
only) with the frames of the contract (deck_messages) and zero covariances, exactly the
messages deck_messages builds. `odom_accel_cdr` and `cdr_fields` are inverses; rclpy
reads the bytes as the same messages, and its serialisation of them differs only in the
padding between fields (which it leaves uninitialised, and which `cdr_fields` skips).
"""

import struct

from shipsim_common.stamps import NS_PER_S

from ship_motion_pkg.deck_messages import DECK_FRAME, WORLD_FRAME

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little-endian
_STAMP = struct.Struct("<iI")
_LENGTH = struct.Struct("<I")
_POSE = struct.Struct("<7d")
_VECTORS = struct.Struct("<6d")
_COVARIANCE = bytes(36 * 8)


def _string(text):
    data = text.encode() + b"\x00"
    return _LENGTH.pack(len(data)) + data


def _pad(payload, alignment):
    return payload + bytes(-len(payload) % alignment)


def _header(t_ns, frame):
    return _STAMP.pack(*divmod(int(t_ns), NS_PER_S)) + _string(frame)


def _doubles(values):
    return struct.pack(f"<{len(values)}d", *values)


def imu_cdr(t_ns, orientation, angular_velocity, specific_force):
    """sensor_msgs/Imu bytes of deck_messages.imu_message (covariances zero)."""
    covariance = bytes(9 * 8)
    payload = _pad(_header(t_ns, DECK_FRAME), 8) + _doubles([float(x) for x in orientation]) + covariance
    payload += _doubles([float(x) for x in angular_velocity]) + covariance
    return _ENCAPSULATION + payload + _doubles([float(x) for x in specific_force]) + covariance


def wave_elevation_cdr(t_ns, elevation):
    """geometry_msgs/PointStamped bytes of deck_messages.wave_elevation_message."""
    return _ENCAPSULATION + _pad(_header(t_ns, WORLD_FRAME), 8) + _doubles([0.0, 0.0, float(elevation)])


def odom_accel_cdr(t_ns, row):
    """(Odometry bytes, AccelStamped bytes) stamped `t_ns` (int ns) carrying the 19
    deck_messages.FIELDS floats of `row` (what fields_to_messages builds, serialized)."""
    row = [float(x) for x in row]
    odom = _pad(_pad(_header(t_ns, WORLD_FRAME), 4) + _string(DECK_FRAME), 8)
    odom += _POSE.pack(*row[0:7]) + _COVARIANCE + _VECTORS.pack(*row[7:13]) + _COVARIANCE
    accel = _pad(_header(t_ns, DECK_FRAME), 8) + _VECTORS.pack(*row[13:19])
    return _ENCAPSULATION + odom, _ENCAPSULATION + accel


class _Reader:
    """Sequential CDR reads from a serialized message (`data` with its encapsulation header)."""

    def __init__(self, data, what):
        if len(data) < 4 or data[:2] != _ENCAPSULATION[:2]:
            raise ValueError(f"{what}: not little-endian CDR ({bytes(data[:4]).hex() or 'empty'})")
        self.data, self.what, self.offset = data, what, 4

    def _take(self, layout, alignment):
        self.offset += -(self.offset - 4) % alignment
        end = self.offset + layout.size
        if end > len(self.data):
            raise ValueError(f"{self.what}: truncated at byte {self.offset} of {len(self.data)}")
        values = layout.unpack_from(self.data, self.offset)
        self.offset = end
        return values

    def stamp_ns(self):
        sec, nanosec = self._take(_STAMP, 4)
        return sec * NS_PER_S + nanosec

    def string(self):
        (length,) = self._take(_LENGTH, 4)
        end = self.offset + length
        if length == 0 or end > len(self.data) or self.data[end - 1] != 0:
            raise ValueError(f"{self.what}: malformed string at byte {self.offset}")
        text = bytes(self.data[self.offset : end - 1]).decode(errors="replace")
        self.offset = end
        return text

    def doubles(self, layout):
        return self._take(layout, 8)

    def skip_covariance(self):
        self.offset += -(self.offset - 4) % 8 + len(_COVARIANCE)


def stamp_of(data):
    """The header stamp [int ns] of serialized Odometry or AccelStamped bytes (ValueError if malformed)."""
    return _Reader(data, "ship motion message").stamp_ns()


def cdr_fields(odom, accel):
    """(t_ns, [19 FIELDS floats]) of serialized Odometry + AccelStamped bytes (what
    messages_to_fields returns for the deserialized pair); ValueError when either is
    malformed, the stamps differ or the frames are not those of the contract."""
    reader = _Reader(odom, "/ship/odom")
    t_ns, frame, child = reader.stamp_ns(), reader.string(), reader.string()
    pose = reader.doubles(_POSE)
    reader.skip_covariance()
    twist = reader.doubles(_VECTORS)
    reader = _Reader(accel, "/ship/accel")
    accel_ns, accel_frame = reader.stamp_ns(), reader.string()
    acceleration = reader.doubles(_VECTORS)
    if accel_ns != t_ns:
        raise ValueError(f"odometry stamped {t_ns} ns but acceleration {accel_ns} ns")
    frames = (frame, child, accel_frame)
    if frames != (WORLD_FRAME, DECK_FRAME, DECK_FRAME):
        raise ValueError(
            f"frames (odom, child, accel) must be ({WORLD_FRAME}, {DECK_FRAME}, {DECK_FRAME}), got {frames}"
        )
    return t_ns, [*pose, *twist, *acceleration]

"""tf2_msgs/msg/TFMessage without tf2_msgs (not on PyPI): its definition, type hash and CDR.

The `.msg` text is the one line of tf2_msgs' TFMessage.msg; the RIHS01 hash is computed
from that description and the installed geometry_msgs/TransformStamped description with
rosidl's own hash function, so it is the hash a ROS install of tf2_msgs reports.
"""
import functools
import json

from recording_pkg import cdr, message_definitions

TYPE_NAME = "tf2_msgs/msg/TFMessage"
MSG_TEXT = "geometry_msgs/TransformStamped[] transforms\n"
_TRANSFORM_STAMPED = "geometry_msgs/msg/TransformStamped"
_UNBOUNDED_SEQUENCE_OF_NESTED = 145  # type_description_interfaces/FieldType: NESTED_TYPE + 144


def _rihs01_hash():
    """RIHS01 of TFMessage, '' when geometry_msgs' description or rosidl's hasher is absent."""
    try:
        from rosidl_generator_type_description import calculate_type_hash
    except ImportError:
        return ""
    path = message_definitions.installed_file(_TRANSFORM_STAMPED, ".json")
    if path is None:
        return ""
    stamped = json.loads(path.read_text())["type_description_msg"]
    referenced = [stamped["type_description"], *stamped["referenced_type_descriptions"]]
    description = {
        "type_description": {"type_name": TYPE_NAME, "fields": [{
            "name": "transforms",
            "type": {"type_id": _UNBOUNDED_SEQUENCE_OF_NESTED, "capacity": 0, "string_capacity": 0,
                     "nested_type_name": _TRANSFORM_STAMPED},
            "default_value": ""}]},
        "referenced_type_descriptions": sorted(referenced, key=lambda t: t["type_name"]),
    }
    return calculate_type_hash(description)


def register():
    """Make TFMessage known to `message_definitions` (idempotent)."""
    if not message_definitions.is_registered(TYPE_NAME):
        message_definitions.register_definition(TYPE_NAME, MSG_TEXT, _rihs01_hash())


@functools.lru_cache(maxsize=1)
def _table():
    register()
    return message_definitions.parse_schema(TYPE_NAME, message_definitions.schema_text(TYPE_NAME))


def encode_tf_message(transforms):
    """CDR of a TFMessage; `transforms` are (stamp_ns, parent, child, xyz, quaternion_xyzw)."""
    message = {"transforms": [
        {"header": {"stamp": cdr.time_value(stamp_ns), "frame_id": parent}, "child_frame_id": child,
         "transform": {"translation": dict(zip("xyz", map(float, translation))),
                       "rotation": dict(zip("xyzw", map(float, rotation)))}}
        for stamp_ns, parent, child, translation, rotation in transforms]}
    return cdr.encode(message, _table(), "tf2_msgs/TFMessage")

"""ROS 2 message types for the run files, from rosbags' typestore (ROS 2 Jazzy).

Schema texts (`ros2msg`, the root definition and every dependency after a line of `=`),
RIHS01 type hashes, CDR serialisation and deserialisation all come from the typestore,
which also holds types that have no wheel (tf2_msgs). A type the store lacks but that is
installed (a user's own package) is added from its `.msg` files on AMENT_PREFIX_PATH,
parsed by rosbags. `from_rclpy` turns an rclpy message into the typestore's class, so
the in-process runner writes the same canonical bytes whatever rclpy leaves in padding.
"""

from __future__ import annotations

import functools
import os
import struct
from pathlib import Path
from typing import Any, Callable

import numpy as np
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import Nodetype

TIME_TYPES = ("builtin_interfaces/msg/Time", "builtin_interfaces/msg/Duration")
NUMPY_TYPES = {
    "bool": np.bool_,
    "byte": np.int8,  # as rosbags reads a byte, so both paths of columns agree
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}

STORE = get_typestore(Stores.ROS2_JAZZY)


class DefinitionError(LookupError):
    """A message type that is neither in the typestore nor installed; the message names it."""


class DecodeError(ValueError):
    """Bytes that do not hold a message of the given type."""


def short_name(type_name: str) -> str:
    """`pkg/msg/Type` or `pkg/Type` -> `pkg/Type`."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return f"{parts[0]}/{parts[2]}"
    if len(parts) == 2:
        return type_name
    raise DefinitionError(f"'{type_name}' is not a message type name like pkg/msg/Type")


def full_name(type_name: str) -> str:
    """`pkg/Type` or `pkg/msg/Type` -> `pkg/msg/Type` (schema and ROS topic type names)."""
    package, name = short_name(type_name).split("/")
    return f"{package}/msg/{name}"


def _installed_msg(type_name: str) -> Path | None:
    package, _, name = full_name(type_name).split("/")
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        path = Path(prefix) / "share" / package / "msg" / f"{name}.msg"
        if path.is_file():
            return path
    return None


def ensure_known(type_name: str) -> str:
    """The full name of `type_name`, added to the store from installed `.msg` files if needed."""
    name = full_name(type_name)
    pending, seen = [name], set()
    while pending:
        current = pending.pop()
        if current in STORE.fielddefs or current in seen:
            continue
        seen.add(current)
        path = _installed_msg(current)
        if path is None:
            raise DefinitionError(
                f"no definition of '{current}': not in rosbags' ROS 2 Jazzy typestore and "
                f"not under share/<pkg>/msg of AMENT_PREFIX_PATH"
            )
        types = get_types_from_msg(path.read_text(), current)
        pending += [dep for dep in _dependencies(types[current]) if dep not in types]
        try:
            STORE.register(types)
        except Exception as error:  # rosbags raises TypesysError for a conflicting definition
            raise DefinitionError(f"cannot add '{current}' to the typestore: {error}") from None
    return name


def _dependencies(fielddef) -> list[str]:
    found = []
    for _, (kind, detail) in fielddef[1]:
        if kind == Nodetype.NAME:
            found.append(detail)
        elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.NAME:
            found.append(detail[0][1])
    return found


@functools.lru_cache(maxsize=None)
def schema_text(type_name: str) -> str:
    """The `ros2msg` schema text of `type_name` (its definition and its dependencies')."""
    return STORE.generate_msgdef(ensure_known(type_name), ros_version=2)[0]


@functools.lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of `type_name` (as `ros2 topic info -v` reports it)."""
    return STORE.hash_rihs01(ensure_known(type_name))


def register_schema(type_name: str, text: str) -> str:
    """Make the type of a recorded `ros2msg` schema known (for files of types not installed):
    rosbags parses the whole text, the root definition and every `MSG:` block after it."""
    name = full_name(type_name)
    if name not in STORE.fielddefs:
        try:
            STORE.register(get_types_from_msg(text, name))
        except Exception as error:  # rosbags raises its own parse and type errors
            raise DefinitionError(f"schema of '{name}' cannot be parsed: {error}") from None
    return name


def has_header(type_name: str) -> bool:
    """Whether the first field of `type_name` is a `std_msgs/Header header` (its stamp first)."""
    fields = STORE.fielddefs[ensure_known(type_name)][1]
    return bool(fields) and fields[0][1] == (Nodetype.NAME, "std_msgs/msg/Header")


def deserialize(data: bytes | memoryview, type_name: str) -> Any:
    """The typestore's message object of CDR `data` (DecodeError when it is not one).

    Bytes after the last field are ignored: rmw serialisers may leave up to a few words
    of them, which rosbags' own size check refuses.
    """
    name = full_name(type_name)
    if len(data) < 4 or bytes(data[:1]) != b"\x00" or data[1] not in (0, 1):
        raise DecodeError(f"not a {name}: {len(data)} bytes without a CDR encapsulation header")
    try:
        msgdef = STORE.get_msgdef(ensure_known(name))
        read = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
        value, end = read(memoryview(data)[4:], 0, msgdef.cls, STORE)
    except (SerdeError, KeyError, IndexError, ValueError, struct.error, UnicodeDecodeError) as error:
        raise DecodeError(f"not a {name}: {error}") from None
    if end + 4 > len(data):
        raise DecodeError(f"not a {name}: {len(data)} bytes end inside the message")
    return value


def stamp_ns(data: bytes | memoryview) -> int:
    """The stamp [int ns] a serialized stamped message starts with (a std_msgs/Header's
    stamp, or a rosgraph_msgs/Clock): the message read as the builtin_interfaces Time it
    begins with (DecodeError when it is too short)."""
    time = deserialize(data, "builtin_interfaces/msg/Time")
    return time.sec * 1_000_000_000 + time.nanosec


def serialize(message: Any, type_name: str | None = None) -> bytes:
    """Little-endian CDR of a typestore message object (its `__msgtype__` unless given)."""
    return bytes(STORE.serialize_cdr(message, type_name or message.__msgtype__))


def message(type_name: str, **fields: Any) -> Any:
    """A typestore message object of `type_name` with `fields`."""
    return STORE.types[ensure_known(type_name)](**fields)


def stamp(ns: int, type_name: str = "builtin_interfaces/msg/Time") -> Any:
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return STORE.types[type_name](sec=sec, nanosec=nanosec)


def to_plain(value: Any) -> Any:
    """Nested dicts, lists and Python numbers of a typestore message (for analysis tables)."""
    if hasattr(value, "__msgtype__"):
        return {
            name: to_plain(getattr(value, name))
            for name, _ in STORE.fielddefs[value.__msgtype__][1]
            if name != "structure_needs_at_least_one_member"
        }
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list):
        return [to_plain(v) for v in value]
    return value


def type_name_of(rclpy_message: Any) -> str:
    """`pkg/msg/Type` of an rclpy message object or class."""
    cls = rclpy_message if isinstance(rclpy_message, type) else type(rclpy_message)
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def from_rclpy(rclpy_message: Any) -> Any:
    """The typestore object equal to an rclpy message (field by field)."""
    return _converter(type_name_of(rclpy_message))(rclpy_message)


def serialize_rclpy(rclpy_message: Any) -> bytes:
    """Canonical CDR of an rclpy message: every padding byte zero, nothing after the last field."""
    name = type_name_of(rclpy_message)
    return bytes(STORE.serialize_cdr(_converter(name)(rclpy_message), name))


@functools.lru_cache(maxsize=None)
def _converter(type_name: str) -> Callable[[Any], Any]:
    name = ensure_known(type_name)
    cls = STORE.types[name]
    fields = [(field, _field_converter(kind, detail)) for field, (kind, detail) in STORE.fielddefs[name][1]]
    if [field for field, _ in fields] == ["structure_needs_at_least_one_member"]:
        return lambda value: cls(structure_needs_at_least_one_member=0)

    def convert(value):
        return cls(**{field: make(getattr(value, field)) for field, make in fields})

    return convert


def _signed_octet(value: int) -> int:
    return value - 256 if value > 127 else value


def _field_converter(kind, detail) -> Callable[[Any], Any]:
    if kind == Nodetype.BASE:
        base = detail[0]
        if base == "byte":  # rosbags packs a byte as int8, rclpy holds it as one unsigned octet
            return lambda v: _signed_octet(v[0] if isinstance(v, (bytes, bytearray)) else int(v))
        if base == "char":
            return lambda v: v[0] if isinstance(v, (bytes, bytearray)) else int(v)
        return lambda v: v
    if kind == Nodetype.NAME:
        return lambda v: _converter(detail)(v)
    (inner_kind, inner), _ = detail
    if inner_kind == Nodetype.BASE and inner[0] in NUMPY_TYPES:
        dtype = NUMPY_TYPES[inner[0]]
        if inner[0] in ("byte", "char", "uint8"):
            return lambda v: (
                np.frombuffer(bytes(v), dtype=np.uint8).copy()
                if isinstance(v, (bytes, bytearray))
                else np.asarray([x[0] if isinstance(x, bytes) else x for x in v], dtype=np.uint8)
            )
        return lambda v: np.asarray(v, dtype=dtype)
    if inner_kind == Nodetype.BASE:
        return list
    return lambda v: [_converter(inner)(item) for item in v]


def build(type_name: str, values: dict | None = None) -> Any:
    """A typestore message of `type_name` from nested dicts (as `to_plain` gives them);
    fields not given take rosidl's defaults (zeros, empty strings and sequences)."""
    name = ensure_known(type_name)
    values = values or {}
    unknown = set(values) - {field for field, _ in STORE.fielddefs[name][1]}
    if unknown:
        raise KeyError(f"{name} has no field {', '.join(sorted(unknown))}")
    fields = {}
    for field, (kind, detail) in STORE.fielddefs[name][1]:
        given = field in values
        value = values.get(field)
        if kind == Nodetype.BASE:
            base = detail[0]
            default = (
                ""
                if base == "string"
                else False
                if base == "bool"
                else 0.0
                if base.startswith("float")
                else 0
            )
            fields[field] = value if given else default
        elif kind == Nodetype.NAME:
            fields[field] = build(detail, value if given else None)
        else:
            (inner_kind, inner), size = detail
            if not given:
                value = [] if kind == Nodetype.SEQUENCE else [None] * size
            if inner_kind == Nodetype.BASE and inner[0] in NUMPY_TYPES:
                numbers = [0 if v is None else v for v in value]
                fields[field] = np.asarray(numbers, dtype=NUMPY_TYPES[inner[0]])
            elif inner_kind == Nodetype.BASE:
                fields[field] = ["" if v is None else v for v in value]
            else:
                fields[field] = [build(inner, v) for v in value]
    return STORE.types[name](**fields)

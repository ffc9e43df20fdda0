"""Plain CDR (XCDR1, as ROS 2 rmw implementations put on the wire), read by message definition.

A message is a 4-byte encapsulation header (byte 1: 0 big endian, 1 little endian) and
the fields in order, each primitive aligned to its size counted from the end of that
header; strings and sequences are a uint32 count (a string's includes its NUL) and the
elements. `decode` turns bytes into nested dicts; `layout` also reports where every field
lies, which lets `topic_arrays` read many messages of the same shape with numpy at once.
"""
import struct
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

from recording_pkg.message_definitions import PRIMITIVE_SIZES

_STRUCT_CODES = {"bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
                 "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q", "float32": "f", "float64": "d"}
NUMPY_CODES = {"bool": "u1", "byte": "u1", "char": "u1", "int8": "i1", "uint8": "u1", "int16": "i2", "uint16": "u2",
               "int32": "i4", "uint32": "u4", "int64": "i8", "uint64": "u8", "float32": "f4", "float64": "f8"}
TIME_TYPES = ("builtin_interfaces/Time", "builtin_interfaces/Duration")


class CdrError(ValueError):
    """Bytes that do not hold a message of the given type."""


@dataclass
class Span:
    """Where a field's bytes lie in one message: [start, end), and for primitives how to read them."""

    start: int
    end: int
    type: str
    count: int = 1          # elements, for primitive arrays and sequences
    is_array: bool = False


@dataclass
class Layout:
    """Every field's span by dotted path, and each (offset, value) count read on the way.

    Another message of the same size with the same counts at the same offsets has every
    field at the same place, so one layout serves all messages of that shape.
    """

    spans: Dict[str, Span] = field(default_factory=dict)
    counts: List[Tuple[int, int]] = field(default_factory=list)
    little_endian: bool = True


class _Reader:
    __slots__ = ("data", "pos", "order", "layout")

    def __init__(self, data, layout):
        if len(data) < 4:
            raise CdrError(f"{len(data)} bytes are too few for a CDR encapsulation header")
        self.data = data
        self.order = "<" if data[1] & 1 else ">"
        self.pos = 4
        self.layout = layout

    def align(self, size):
        self.pos += -(self.pos - 4) % size

    def primitives(self, type_name, count):
        size = PRIMITIVE_SIZES[type_name]
        if count:
            # An empty sequence has no elements to align (Fast CDR writes no padding).
            self.align(size)
        end = self.pos + size * count
        if end > len(self.data):
            raise CdrError(f"message ends inside a {type_name} at byte {self.pos}")
        values = struct.unpack_from(f"{self.order}{count}{_STRUCT_CODES[type_name]}", self.data, self.pos)
        start, self.pos = self.pos, end
        return start, values

    def count(self):
        start, (value,) = self.primitives("uint32", 1)
        if self.layout is not None:
            self.layout.counts.append((start, value))
        return value

    def string(self):
        length = self.count()
        start, end = self.pos, self.pos + length
        if end > len(self.data) or length == 0:
            raise CdrError(f"bad string length {length} at byte {start - 4}")
        self.pos = end
        return bytes(self.data[start:end - 1]).decode("utf-8", errors="replace")


def _value(reader, table, field_, path):
    layout = reader.layout
    if field_.array == "fixed":
        count = field_.size
    elif field_.array == "sequence":
        count = reader.count()
    else:
        count = None
    if field_.type in PRIMITIVE_SIZES:
        start, values = reader.primitives(field_.type, 1 if count is None else count)
        if layout is not None:
            layout.spans[path] = Span(start, reader.pos, field_.type, len(values), count is not None)
        return values[0] if count is None else list(values)
    start = reader.pos
    if field_.type == "wstring":
        raise CdrError(f"field '{path}': wstring is not supported")
    if field_.type == "string":
        value = reader.string() if count is None else [reader.string() for _ in range(count)]
    elif count is None:
        value = _struct(reader, table, field_.type, path)
    else:
        value = [_struct(reader, table, field_.type, f"{path}.{i}") for i in range(count)]
    if layout is not None:
        layout.spans[path] = Span(start, reader.pos, field_.type, 1 if count is None else count, count is not None)
    return value


def _struct(reader, table, type_name, prefix):
    fields = table[type_name]
    if not fields:
        # rosidl gives an empty message one uint8 member so that it has a size.
        reader.primitives("uint8", 1)
        return {}
    return {f.name: _value(reader, table, f, f"{prefix}.{f.name}" if prefix else f.name) for f in fields}


def decode(data, table, type_name):
    """The message in `data` as nested dicts and lists (type table from `parse_schema`)."""
    try:
        return _struct(_Reader(memoryview(data), None), table, type_name, "")
    except struct.error as error:
        raise CdrError(str(error)) from None


def layout(data, table, type_name):
    """(decoded message, Layout) of one message; see `Layout`."""
    found = Layout()
    reader = _Reader(memoryview(data), found)
    found.little_endian = reader.order == "<"
    try:
        value = _struct(reader, table, type_name, "")
    except struct.error as error:
        raise CdrError(str(error)) from None
    return value, found


def leading_time_ns(data):
    """The Time a message starts with, in ns: header.stamp (std_msgs/Header first) or Clock.clock."""
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def has_header(table, type_name):
    """Whether the first field of `type_name` is `std_msgs/Header header` (stamp first)."""
    fields = table[type_name]
    return bool(fields) and fields[0].type == "std_msgs/Header" and fields[0].array is None


class _Writer:
    __slots__ = ("buffer",)

    def __init__(self):
        self.buffer = bytearray(b"\x00\x01\x00\x00")

    def primitives(self, type_name, values):
        if values:
            self.buffer += bytes(-(len(self.buffer) - 4) % PRIMITIVE_SIZES[type_name])
            self.buffer += struct.pack(f"<{len(values)}{_STRUCT_CODES[type_name]}", *values)

    def string(self, text):
        encoded = text.encode("utf-8")
        self.primitives("uint32", [len(encoded) + 1])
        self.buffer += encoded + b"\x00"


def _encode_value(writer, table, field_, value):
    if field_.array == "sequence":
        writer.primitives("uint32", [len(value)])
    elif field_.array == "fixed" and len(value) != field_.size:
        raise CdrError(f"field '{field_.name}' needs {field_.size} elements, got {len(value)}")
    items = [value] if field_.array is None else list(value)
    if field_.type in PRIMITIVE_SIZES:
        writer.primitives(field_.type, items)
    elif field_.type == "string":
        for item in items:
            writer.string(item)
    elif field_.type == "wstring":
        raise CdrError(f"field '{field_.name}': wstring is not supported")
    else:
        for item in items:
            _encode_struct(writer, table, field_.type, item)


def _encode_struct(writer, table, type_name, value):
    fields = table[type_name]
    if not fields:
        writer.primitives("uint8", [0])
    for field_ in fields:
        _encode_value(writer, table, field_, value[field_.name])


def encode(message, table, type_name):
    """Little-endian CDR of `message` (nested dicts and lists shaped as `decode` returns them)."""
    writer = _Writer()
    try:
        _encode_struct(writer, table, type_name, message)
    except (KeyError, struct.error, TypeError) as error:
        raise CdrError(f"cannot encode {type_name}: {error!r}") from None
    return bytes(writer.buffer)


def time_value(ns):
    """builtin_interfaces Time/Duration dict of integer nanoseconds."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def default_value(table, type_name):
    """A message of `type_name` with zeros, empty strings and empty sequences (rosidl defaults)."""
    def value(field_):
        if field_.type in PRIMITIVE_SIZES:
            single = False if field_.type == "bool" else 0.0 if field_.type.startswith("float") else 0
        elif field_.type in ("string", "wstring"):
            single = ""
        else:
            single = None
        make = (lambda: default_value(table, field_.type)) if single is None else (lambda: single)
        if field_.array == "fixed":
            return [make() for _ in range(field_.size)]
        return [] if field_.array == "sequence" else make()
    return {f.name: value(f) for f in table[type_name]}

"""Clean CDR bytes of rosidl message objects, for writers that have no DDS in between.

`rclpy.serialization.serialize_message` leaves whatever was in memory in the alignment
gaps and appends junk after the last field, so two serialisations of one message can
differ. `encode_message` writes the bytes an rmw puts on the wire for the message with
every gap zeroed and nothing after the last field: plain little-endian CDR (XCDR1, see
cdr), driven by the type's definition as rosbag2 stores it (message_definitions), the
same tables `cdr.decode` reads. So equal messages give equal bytes, and a run written
in one process can be compared byte for byte with another.

Field values are read as rosidl's Python classes hold them: numbers and bools, `bytes`
of length one for `byte`, ints for `char`, str for `string`, lists, array.array or
numpy arrays for arrays and sequences. `wstring` fields are refused (CdrError), as cdr
refuses to decode them.
"""
import struct
import sys
from array import array

import numpy as np

from recording_pkg.cdr import CdrError
from recording_pkg.message_definitions import PRIMITIVE_SIZES, parse_schema, schema_text, short_name

_CODES = {"bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
          "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q", "float32": "f", "float64": "d"}
_NUMPY = {"bool": "<u1", "byte": "<u1", "char": "<u1", "int8": "<i1", "uint8": "<u1", "int16": "<i2",
          "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "int64": "<i8", "uint64": "<u8", "float32": "<f4",
          "float64": "<f8"}
_COUNT = struct.Struct("<I")
_LITTLE = sys.byteorder == "little"
_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR little endian, no options

_plans = {}  # "pkg/Type" -> [(field name, writer function)], compiled once per type


def type_name_of(message):
    """`pkg/msg/Type` of a rosidl message object (or class)."""
    cls = message if isinstance(message, type) else type(message)
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def encode_message(message):
    """The CDR bytes (encapsulation header included) of the rosidl message `message`."""
    key = short_name(type_name_of(message))
    buffer = bytearray(_ENCAPSULATION)
    try:
        _write_struct(buffer, _plan(key, None), message)
    except (AttributeError, TypeError, struct.error, ValueError) as error:
        raise CdrError(f"cannot encode {key}: {error}") from None
    return bytes(buffer)


def _plan(key, table):
    plan = _plans.get(key)
    if plan is None:
        if table is None or key not in table:
            table = parse_schema(key, schema_text(key))
        plan = _plans[key] = [(f.name, _field_writer(f, table)) for f in table[key]]
    return plan


def _pad(buffer, size):
    buffer += bytes(-(len(buffer) - 4) % size)


def _write_struct(buffer, plan, message):
    if not plan:
        buffer.append(0)  # rosidl gives an empty message one uint8 member
        return
    for name, write in plan:
        write(buffer, getattr(message, name))


def _octet(value):
    """A `byte` (bytes of length one in rosidl) or `char`/`uint8` (int) as an int."""
    return value[0] if isinstance(value, (bytes, bytearray)) else value


def _primitive_values(type_name, values):
    """The element bytes of a primitive array or sequence (no count, no padding)."""
    if type_name in ("byte", "char") or (type_name == "uint8" and isinstance(values, (bytes, bytearray))):
        if isinstance(values, (bytes, bytearray)):
            return bytes(values)
        return bytes(_octet(v) for v in values)
    if isinstance(values, np.ndarray):
        return values.astype(_NUMPY[type_name], copy=False).tobytes()
    if isinstance(values, array) and _LITTLE and values.itemsize == PRIMITIVE_SIZES[type_name] \
            and values.typecode == _CODES[type_name]:
        return values.tobytes()
    return struct.pack(f"<{len(values)}{_CODES[type_name]}", *values)


def _string_bytes(text):
    encoded = text.encode("utf-8")
    return _COUNT.pack(len(encoded) + 1) + encoded + b"\x00"


def _field_writer(field, table):
    """A function (buffer, value) that appends `field`'s bytes."""
    kind, array_kind, size = field.type, field.array, field.size
    if kind == "wstring":
        def refuse(buffer, value):
            raise TypeError(f"field '{field.name}': wstring is not supported")
        return refuse
    if array_kind == "fixed":
        def check(value):
            if len(value) != size:
                raise ValueError(f"field '{field.name}' needs {size} elements, got {len(value)}")
    else:
        def check(value):
            pass

    if kind in PRIMITIVE_SIZES:
        width = PRIMITIVE_SIZES[kind]
        if array_kind is None:
            single = struct.Struct(f"<{_CODES[kind]}")
            octet = kind in ("byte", "char")

            def write_primitive(buffer, value):
                _pad(buffer, width)
                buffer += single.pack(_octet(value) if octet else value)
            return write_primitive

        def write_primitives(buffer, values):
            check(values)
            if array_kind == "sequence":
                _pad(buffer, 4)
                buffer += _COUNT.pack(len(values))
            if len(values):  # an empty sequence has no elements to align (as Fast CDR writes it)
                _pad(buffer, width)
                buffer += _primitive_values(kind, values)
        return write_primitives

    if kind == "string":
        def write_strings(buffer, value):
            items = [value] if array_kind is None else value
            check(items)
            _pad(buffer, 4)
            if array_kind == "sequence":
                buffer += _COUNT.pack(len(items))
            for item in items:
                _pad(buffer, 4)
                buffer += _string_bytes(item)
        return write_strings

    def write_nested(buffer, value):
        plan = _plan(kind, table)
        if array_kind is None:
            _write_struct(buffer, plan, value)
            return
        check(value)
        if array_kind == "sequence":
            _pad(buffer, 4)
            buffer += _COUNT.pack(len(value))
        for item in value:
            _write_struct(buffer, plan, item)
    return write_nested

"""ROS 2 message definitions as rosbag2 stores them in MCAP schemas (encoding `ros2msg`).

A schema's text is the root type's `.msg` file verbatim, then, for every type it depends
on (each once, depth first in order of first use), a line of 80 `=`, a line
`MSG: pkg/Type` and that type's `.msg` text. This is the layout rosbag2's MCAP storage
writes and Foxglove, `mcap-ros2-support` and `rosbags` parse.

`.msg` files are found under `<prefix>/share/<pkg>/msg/<Type>.msg` for every prefix on
AMENT_PREFIX_PATH; types that are not installed (tf2_msgs is not on PyPI) can be
registered with their text by hand (`register_definition`).
"""
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

SEPARATOR = "=" * 80

# CDR sizes of the primitive types; `byte` and `char` are octets in ROS 2.
PRIMITIVE_SIZES = {
    "bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1, "int16": 2, "uint16": 2,
    "int32": 4, "uint32": 4, "int64": 8, "uint64": 8, "float32": 4, "float64": 8,
}
STRING_TYPES = ("string", "wstring")

_hand_written = {}          # "pkg/Type" -> (.msg text, RIHS01 hash or "")
_FIELD = re.compile(r"^(?P<type>[A-Za-z_][\w/]*)(?P<bound><=\d+)?(?P<array>\[(?P<size><=)?(?P<n>\d*)\])?\s+(?P<name>\w+)(?P<rest>.*)$")


class DefinitionError(LookupError):
    """A message type whose definition cannot be found or parsed; the message names it."""


@dataclass(frozen=True)
class Field:
    """One field of a message: `type` is a primitive, `string`/`wstring` or nested `pkg/Type`.

    `array` is None (a single value), "fixed" (`size` elements) or "sequence"
    (a uint32 count first; `size` is the bound or None).
    """

    name: str
    type: str
    array: Optional[str] = None
    size: Optional[int] = None

    @property
    def nested(self):
        return self.type not in PRIMITIVE_SIZES and self.type not in STRING_TYPES


def short_name(type_name):
    """`pkg/msg/Type` or `pkg/Type` -> `pkg/Type` (the form used after `MSG:`)."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return f"{parts[0]}/{parts[2]}"
    if len(parts) == 2:
        return type_name
    raise DefinitionError(f"'{type_name}' is not a message type name like pkg/msg/Type")


def full_name(type_name):
    """`pkg/Type` or `pkg/msg/Type` -> `pkg/msg/Type` (schema and ROS topic type names)."""
    package, name = short_name(type_name).split("/")
    return f"{package}/msg/{name}"


def register_definition(type_name, msg_text, type_hash=""):
    """Make a type that is not installed known by its `.msg` text (and RIHS01 hash)."""
    _hand_written[short_name(type_name)] = (msg_text, type_hash)


def _prefixes():
    return [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


def is_registered(type_name):
    """Whether `type_name` was registered by hand."""
    return short_name(type_name) in _hand_written


def installed_file(type_name, suffix):
    """The first `share/<pkg>/msg/<Type><suffix>` on AMENT_PREFIX_PATH, or None."""
    package, name = short_name(type_name).split("/")
    for prefix in _prefixes():
        path = Path(prefix) / "share" / package / "msg" / f"{name}{suffix}"
        if path.is_file():
            return path
    return None


def msg_text(type_name):
    """The `.msg` text of one type (not its dependencies)."""
    key = short_name(type_name)
    if key in _hand_written:
        return _hand_written[key][0]
    path = installed_file(key, ".msg")
    if path is None:
        raise DefinitionError(
            f"no definition of '{full_name(type_name)}': not under share/<pkg>/msg of AMENT_PREFIX_PATH "
            f"({os.pathsep.join(_prefixes()) or 'unset'}) and not registered by hand")
    return path.read_text()


def type_hash(type_name):
    """The RIHS01 type hash of an installed or registered type, '' when unknown."""
    key = short_name(type_name)
    if key in _hand_written:
        return _hand_written[key][1]
    path = installed_file(key, ".json")
    if path is None:
        return ""
    wanted = full_name(key)
    for entry in json.loads(path.read_text()).get("type_hashes", []):
        if entry.get("type_name") == wanted:
            return entry.get("hash_string", "")
    return ""


def parse_fields(text, package):
    """Fields of one `.msg` text; constants and comments skipped; nested names qualified."""
    fields = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        match = _FIELD.match(line)
        if match is None:
            raise DefinitionError(f"cannot parse the line '{raw.strip()}' of a {package} message")
        if match.group("rest").lstrip().startswith("="):
            continue  # a constant: NAME=value
        base = match.group("type")
        if base not in PRIMITIVE_SIZES and base not in STRING_TYPES:
            parts = base.split("/")
            base = f"{package}/{parts[0]}" if len(parts) == 1 else short_name(base)
        array, size = None, None
        if match.group("array"):
            digits = match.group("n")
            if digits and not match.group("size"):
                array, size = "fixed", int(digits)
            else:
                array, size = "sequence", int(digits) if digits else None
        fields.append(Field(match.group("name"), base, array, size))
    return fields


def _dependencies(type_name, seen, order):
    key = short_name(type_name)
    for field in parse_fields(msg_text(key), key.split("/")[0]):
        if field.nested and field.type not in seen:
            seen.add(field.type)
            order.append(field.type)
            _dependencies(field.type, seen, order)


def schema_text(type_name):
    """The rosbag2 `ros2msg` schema text of `type_name` (root `.msg` plus dependencies)."""
    root = short_name(type_name)
    order = []
    _dependencies(root, {root}, order)
    blocks = [msg_text(root)]
    for dependency in order:
        blocks.append(f"{SEPARATOR}\nMSG: {dependency}\n{msg_text(dependency)}")
    return "\n".join(blocks)


def parse_schema(type_name, text):
    """Type table {'pkg/Type': [Field, ...]} of a `ros2msg` schema text, root first."""
    root = short_name(type_name)
    blocks = re.split(r"^=+\s*$", text, flags=re.MULTILINE)
    table = {root: parse_fields(blocks[0], root.split("/")[0])}
    for block in blocks[1:]:
        block = block.lstrip("\n")
        header, _, body = block.partition("\n")
        if not header.startswith("MSG:"):
            raise DefinitionError(f"schema of '{type_name}': a dependency block lacks its 'MSG: pkg/Type' line")
        name = short_name(header[4:].strip())
        table[name] = parse_fields(body, name.split("/")[0])
    for fields in table.values():
        for field in fields:
            if field.nested and field.type not in table:
                raise DefinitionError(f"schema of '{type_name}' uses '{field.type}' but does not define it")
    return table

"""Load a run into numpy arrays by topic and field path (the analysis API).

    data = load_topics("run.mcap", {"/joint_states": ["position", "effort"],
                                    "/arm/tip_pose": ["pose.position", "pose.position.z"]})
    data["/joint_states"]["position"]      # (n, joints) float64
    data["/arm/tip_pose"]["publish_time"]  # (n,) int64 ns (the header stamp)

Every topic's entry has `log_time` and `publish_time` (int64 ns) and one array per
requested path, rows in log-time order. A path names a field with dots:
- a number -> (n,); a fixed array or a sequence of numbers -> (n, k);
- a builtin_interfaces Time or Duration -> (n,) int64 nanoseconds;
- a message of numbers only (e.g. `pose.position`) -> (n, fields) float64;
- anything else (strings, sequences of messages) -> an object array of Python values
  (dicts and lists as `cdr.decode` gives them).
Topics absent from the file are absent from the result; a path that the topic's type
does not have raises KeyError naming topic, path and type.

Speed: messages of a topic that share a size and the same string and sequence lengths
share one layout (`cdr.layout`), so each field is read for all of them at once with
numpy fancy indexing; values such as names and frame ids are decoded once per distinct
value. A truncated file is read up to its last complete chunk (see run_reader).
"""
from dataclasses import dataclass
from typing import Dict, List

import numpy as np

from recording_pkg import cdr
from recording_pkg.message_definitions import PRIMITIVE_SIZES, parse_schema, short_name
from recording_pkg.mcap_records import MESSAGE_PREFIX
from recording_pkg.run_reader import RunFile, gather, open_run

_DATA_AT = MESSAGE_PREFIX.size            # the message data follows the record prefix
_LENGTH_AT, _PUBLISH_AT, _LOG_AT = 1, 23, 15


@dataclass
class _Template:
    layout: cdr.Layout
    checks: np.ndarray           # offsets (in the data) of the counts to compare
    expected: np.ndarray         # their values


class _TopicReader:
    def __init__(self, topic, schema, paths):
        self.topic = topic
        self.type_name = short_name(schema.name)
        self.table = parse_schema(schema.name, schema.data.decode("utf-8"))
        self.paths = list(paths)
        for path in self.paths:
            _check_path(self.table, self.type_name, path, topic)
        self.templates = {}      # data length -> [_Template]
        self.parts = []          # (order keys, {"log_time", "publish_time", path: values})

    def read(self, block_data, offsets, order_base):
        lengths = gather(block_data, offsets + _LENGTH_AT, 8).view("<u8").ravel().astype(np.int64) - (_DATA_AT - 9)
        starts = offsets + _DATA_AT
        order = order_base + np.arange(len(offsets))
        raw = np.frombuffer(block_data, dtype=np.uint8)
        if np.all(lengths == lengths[0]):
            self._read_same_size(raw, starts, order, offsets, int(lengths[0]), block_data)
            return
        for length in np.unique(lengths):
            chosen = lengths == length
            self._read_same_size(raw, starts[chosen], order[chosen], offsets[chosen], int(length), block_data)

    def _read_same_size(self, raw, starts, order, offsets, length, block_data):
        remaining = np.arange(len(starts))
        templates = self.templates.setdefault(length, [])
        while len(remaining):
            matched = None
            for template in templates:
                ok = _matches(raw, starts[remaining], template)
                if ok.any():
                    matched = (template, ok)
                    break
            if matched is None:
                first = bytes(raw[starts[remaining[0]]:starts[remaining[0]] + length])
                _, found = cdr.layout(first, self.table, self.type_name)
                template = _Template(found, np.array([o for o, _ in found.counts], dtype=np.int64),
                                     np.array([v for _, v in found.counts], dtype=np.uint32))
                templates.append(template)
                continue
            template, ok = matched
            rows = remaining[ok]
            remaining = remaining[~ok]
            values = {"log_time": gather(block_data, offsets[rows] + _LOG_AT, 8).view("<u8").ravel().astype(np.int64),
                      "publish_time": gather(block_data, offsets[rows] + _PUBLISH_AT, 8).view("<u8").ravel().astype(np.int64)}
            for path in self.paths:
                values[path] = self._field(raw, starts[rows], length, template.layout, path)
            self.parts.append((order[rows], values))

    def _field(self, raw, starts, length, layout, path):
        span = layout.spans.get(path)
        order = "<" if layout.little_endian else ">"
        if span is not None and span.type in PRIMITIVE_SIZES:
            values = _primitives(raw, starts, span, order)
            return values if span.is_array else values[:, 0]
        if span is not None and span.type in cdr.TIME_TYPES and not span.is_array:
            sec = _primitives(raw, starts, layout.spans[path + ".sec"], order)[:, 0].astype(np.int64)
            nanosec = _primitives(raw, starts, layout.spans[path + ".nanosec"], order)[:, 0].astype(np.int64)
            return sec * 1_000_000_000 + nanosec
        if span is not None and span.type not in ("string", "wstring") and not span.is_array:
            inside = [s for p, s in layout.spans.items() if p.startswith(path + ".")]
            leaves = [s for s in inside if s.type in PRIMITIVE_SIZES]
            if all(not s.is_array and s.type not in ("string", "wstring") for s in inside):
                return np.column_stack([_primitives(raw, starts, s, order)[:, 0].astype(np.float64) for s in leaves])
        # Decode each distinct value once: its bytes (or the whole message's) are the key.
        begin, end = (span.start, span.end) if span is not None else (0, length)
        keys = raw[starts[:, None] + np.arange(begin, end)] if end > begin else np.zeros((len(starts), 1), np.uint8)
        if np.all(keys == keys[0]):
            first, inverse = np.zeros(1, dtype=np.int64), np.zeros(len(starts), dtype=np.int64)
        else:
            _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        decoded = np.empty(len(first), dtype=object)
        for k, row in enumerate(first):
            message = cdr.decode(bytes(raw[starts[row]:starts[row] + length]), self.table, self.type_name)
            decoded[k] = _pick(message, path)
        return decoded[inverse.ravel()]

    def result(self):
        if not self.parts:
            return None
        keys = np.concatenate([k for k, _ in self.parts])
        order = np.argsort(keys, kind="stable")
        merged = {}
        for name in ["log_time", "publish_time", *self.paths]:
            merged[name] = _concatenate([values[name] for _, values in self.parts])[order]
        return merged


def _primitives(raw, starts, span, order):
    dtype = np.dtype(order + cdr.NUMPY_CODES[span.type])
    width = span.end - span.start
    if width == 0:
        return np.zeros((len(starts), 0), dtype=dtype)
    rows = raw[starts[:, None] + np.arange(span.start, span.end)]
    return rows.view(dtype).reshape(len(starts), -1).astype(dtype.newbyteorder("="))


def _matches(raw, starts, template):
    if not len(template.checks):
        return np.ones(len(starts), dtype=bool)
    counts = raw[starts[:, None, None] + template.checks[None, :, None] + np.arange(4)]
    order = "<" if template.layout.little_endian else ">"
    values = counts.reshape(len(starts), -1).view(order + "u4")
    return np.all(values == template.expected[None, :], axis=1)


def _concatenate(parts):
    if all(isinstance(p, np.ndarray) and p.dtype != object for p in parts) and len({p.shape[1:] for p in parts}) == 1:
        return np.concatenate(parts)
    rows = np.empty(sum(len(p) for p in parts), dtype=object)
    position = 0
    for part in parts:
        for row in part:
            rows[position] = row
            position += 1
    return rows


def _pick(message, path):
    value = message
    for name in path.split("."):
        value = value[name]
    return value


def _check_path(table, type_name, path, topic):
    current = type_name
    names = path.split(".")
    for depth, name in enumerate(names):
        fields = {f.name: f for f in table.get(current, [])} if current else {}
        if name not in fields:
            raise KeyError(f"{topic}: type {type_name} has no field '{path}'")
        field = fields[name]
        if field.array is not None and depth < len(names) - 1:
            raise KeyError(f"{topic}: '{path}' goes into the array '{name}'; request '{name}' instead")
        current = field.type if field.nested else None


def load_topics(run, request):
    """{topic: {"log_time", "publish_time", path: array}} for `request` {topic: [paths]}.

    `run` is a path or an open RunFile (see the module docstring for the array shapes).
    """
    if not isinstance(run, RunFile):
        run = open_run(run)
    run.discover_channels()
    readers: Dict[int, _TopicReader] = {}
    by_topic: Dict[str, List[_TopicReader]] = {}
    for channel in run.channels.values():
        if channel.topic in request and channel.schema_id in run.schemas:
            reader = _TopicReader(channel.topic, run.schemas[channel.schema_id], request[channel.topic] or [])
            readers[channel.id] = reader
            by_topic.setdefault(channel.topic, []).append(reader)
    base = 0
    for block in run.blocks(list(readers)):
        for channel_id, offsets in block.offsets.items():
            readers[channel_id].read(block.data, offsets, base)
            base += len(offsets)
    result = {}
    for topic, topic_readers in by_topic.items():
        parts = [r.result() for r in topic_readers]
        parts = [p for p in parts if p is not None]
        if not parts:
            result[topic] = _empty(topic_readers[0])
        elif len(parts) == 1:
            result[topic] = parts[0]
        else:
            order = np.argsort(np.concatenate([p["log_time"] for p in parts]), kind="stable")
            result[topic] = {k: _concatenate([p[k] for p in parts])[order] for k in parts[0]}
    return result


def _empty(reader):
    empty = {"log_time": np.zeros(0, np.int64), "publish_time": np.zeros(0, np.int64)}
    for path in reader.paths:
        empty[path] = np.zeros(0)
    return empty

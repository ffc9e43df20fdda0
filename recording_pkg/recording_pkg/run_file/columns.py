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
- anything else (strings, sequences of messages) -> an object array of plain values
  (dicts, lists and numbers, `message_types.to_plain`).
Topics absent from the file are absent from the result; a path that the topic's type
does not have raises KeyError naming topic, path and type.

Speed: messages come from the library (reader.chunk_messages: only the wanted
channels are parsed). Messages of a topic that share a length and every byte outside
their numeric fields share one layout, so each numeric field is read for all of them
at once with numpy. The layout is not hand-written CDR: it is found by asking rosbags'
serialiser where each numeric field's bytes go (two serialisations with different
values of the field differ exactly there). Messages that fit no layout (more than
_MAX_LAYOUTS shapes) are decoded one by one by rosbags.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Dict, List

import numpy as np
from rosbags.typesys.base import Nodetype

from recording_pkg.run_file import message_types
from recording_pkg.run_file.reader import RunFile, open_run

_MAX_LAYOUTS = 32  # per topic and message length


@dataclass
class _Leaf:
    path: str
    base: str  # primitive type name
    dtype: np.dtype
    count: int  # elements (1 for a scalar)
    is_array: bool
    start: int = 0
    end: int = 0


@dataclass
class _Layout:
    reference: np.ndarray  # the bytes of the message the layout was found on
    structure: np.ndarray  # positions that must equal `reference` for a message to share it
    leaves: Dict[str, _Leaf]
    constant: Dict[str, Any]  # decoded values of paths with no numeric leaf inside


def _leaves(type_name: str, value: Any, prefix: str = "") -> List[_Leaf]:
    """Numeric fields (scalars, fixed arrays, sequences of numbers) of a message object."""
    found = []
    for name, (kind, detail) in message_types.STORE.fielddefs[type_name][1]:
        if name == "structure_needs_at_least_one_member":
            continue
        path = f"{prefix}{name}"
        field = getattr(value, name)
        if kind == Nodetype.BASE and detail[0] in message_types.NUMPY_TYPES:
            found.append(_Leaf(path, detail[0], np.dtype(message_types.NUMPY_TYPES[detail[0]]), 1, False))
        elif kind == Nodetype.NAME:
            found += _leaves(detail, field, path + ".")
        elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            (inner_kind, inner), _ = detail
            if inner_kind == Nodetype.BASE and inner[0] in message_types.NUMPY_TYPES and len(field):
                found.append(
                    _Leaf(path, inner[0], np.dtype(message_types.NUMPY_TYPES[inner[0]]), len(field), True)
                )
    return found


def _get(message, path):
    for name in path.split("."):
        message = getattr(message, name)
    return message


def _set(message, path, value):
    *parents, leaf = path.split(".")
    for name in parents:
        message = getattr(message, name)
    setattr(message, leaf, value)


def _sentinel(leaf: _Leaf, fill: int):
    """A value of the leaf's type whose every byte is `fill` (two fills differ in every byte)."""
    if leaf.base == "bool":
        value = np.full(leaf.count, fill == 0x22)
    else:
        value = np.frombuffer(bytes([fill]) * (leaf.dtype.itemsize * leaf.count), dtype=leaf.dtype).copy()
    if leaf.is_array:
        return value
    return bool(value[0]) if leaf.base == "bool" else value[0].item()


def numeric_spans(type_name: str, data: bytes) -> Dict[str, _Leaf]:
    """{path: _Leaf with start, end} of every numeric field of the message in `data`."""
    return _find_layout(message_types.full_name(type_name), data, bool(data[1] & 1)).leaves


def _find_layout(type_name: str, data: bytes, little_endian: bool) -> _Layout:
    message = message_types.deserialize(data, type_name)
    leaves = {}
    for leaf in _leaves(type_name, message):
        original = _get(message, leaf.path)
        probes = []
        for fill in (0x11, 0x22):
            _set(message, leaf.path, _sentinel(leaf, fill))
            probes.append(
                np.frombuffer(
                    message_types.STORE.serialize_cdr(message, type_name, little_endian=little_endian),
                    np.uint8,
                )
            )
        _set(message, leaf.path, original)
        differ = np.flatnonzero(probes[0] != probes[1])
        width = leaf.dtype.itemsize * leaf.count
        if leaf.base == "bool":
            width = leaf.count
        if len(differ) == 0 or differ[-1] - differ[0] + 1 != width:
            raise ValueError(f"{type_name}.{leaf.path}: serialiser probes gave no {width}-byte span")
        leaf.start, leaf.end = int(differ[0]), int(differ[-1]) + 1
        leaves[leaf.path] = leaf
    reference = np.frombuffer(data, np.uint8)
    canonical = np.frombuffer(
        message_types.STORE.serialize_cdr(message, type_name, little_endian=little_endian), np.uint8
    )
    variable = np.zeros(len(reference), bool)
    for leaf in leaves.values():
        variable[leaf.start : leaf.end] = True
    # Bytes the serialiser writes as zero padding but the file holds otherwise are padding
    # an rmw left uninitialised: not part of the shape.
    span = min(len(canonical), len(reference))
    variable[:span] |= canonical[:span] != reference[:span]
    variable[span:] = True
    return _Layout(reference, np.flatnonzero(~variable), leaves, {"__message__": message})


class _TopicReader:
    def __init__(self, topic: str, type_name: str, paths: List[str]):
        self.topic, self.type_name, self.paths = topic, type_name, list(paths)
        for path in self.paths:
            _check_path(self.type_name, path, topic)
        self.data: List[bytes] = []
        self.log_time: List[int] = []
        self.publish_time: List[int] = []

    def add(self, messages) -> None:
        self.data += [m.data for m in messages]
        self.log_time += [m.log_time for m in messages]
        self.publish_time += [m.publish_time for m in messages]

    def clear(self) -> None:
        self.data, self.log_time, self.publish_time = [], [], []

    def add_lists(self, data: List[bytes], log_time: List[int], publish_time: List[int]) -> None:
        self.data += data
        self.log_time += log_time
        self.publish_time += publish_time

    def result(self) -> Dict[str, np.ndarray]:
        n = len(self.data)
        out = {
            "log_time": np.asarray(self.log_time, dtype=np.uint64).astype(np.int64),
            "publish_time": np.asarray(self.publish_time, dtype=np.uint64).astype(np.int64),
        }
        if n == 0:
            return {**out, **{path: np.zeros(0) for path in self.paths}}
        columns = self._columns(n) if self.paths else {}
        order = np.argsort(out["log_time"], kind="stable")
        return {name: values[order] for name, values in {**out, **columns}.items()}

    def _columns(self, n: int) -> Dict[str, np.ndarray]:
        lengths = np.fromiter(map(len, self.data), dtype=np.int64, count=n)
        starts = np.zeros(n, dtype=np.int64)
        np.cumsum(lengths[:-1], out=starts[1:])
        raw = np.frombuffer(b"".join(self.data), dtype=np.uint8)
        parts: Dict[str, list] = {path: [] for path in self.paths}
        rows_of_parts: list = []
        for length in np.unique(lengths):
            remaining = np.flatnonzero(lengths == length)
            layouts = 0
            while len(remaining):
                first = remaining[0]
                data = self.data[first]
                if layouts >= _MAX_LAYOUTS:
                    # Too many shapes (sequences of messages, varying padding): decode the rest.
                    self._add_decoded(remaining, parts, rows_of_parts)
                    break
                layouts += 1
                try:
                    layout = _find_layout(self.type_name, data, bool(data[1] & 1)) if len(data) >= 4 else None
                except (ValueError, message_types.DecodeError):
                    layout = None
                if layout is None:  # this message alone: rosbags says what it holds, or None
                    self._add_decoded(remaining[:1], parts, rows_of_parts)
                    remaining = remaining[1:]
                    continue
                cells = raw[starts[remaining, None] + layout.structure[None, :]]
                same = np.all(cells == layout.reference[layout.structure][None, :], axis=1)
                same[0] = True
                rows = remaining[same]
                remaining = remaining[~same]
                for path in self.paths:
                    parts[path].append(self._field(raw, starts[rows], layout, path, rows))
                rows_of_parts.append(rows)
        order = np.argsort(np.concatenate(rows_of_parts), kind="stable")
        return {path: _concatenate(values)[order] for path, values in parts.items()}

    def _field(self, raw, starts, layout: _Layout, path: str, rows) -> np.ndarray:
        leaves = layout.leaves
        if path in leaves:
            return _numbers(raw, starts, leaves[path], layout)
        inside = [leaf for name, leaf in leaves.items() if name.startswith(path + ".")]
        type_name = _type_at(self.type_name, path)
        if type_name in message_types.TIME_TYPES and f"{path}.sec" in leaves:
            sec = _numbers(raw, starts, leaves[f"{path}.sec"], layout).astype(np.int64)
            return sec * 1_000_000_000 + _numbers(raw, starts, leaves[f"{path}.nanosec"], layout).astype(
                np.int64
            )
        if (
            type_name is not None
            and inside
            and all(not leaf.is_array for leaf in inside)
            and len(inside) == _scalar_count(type_name)
        ):
            return np.column_stack(
                [_numbers(raw, starts, leaf, layout).astype(np.float64) for leaf in inside]
            )
        if not inside and _is_number_array(self.type_name, path):
            dtype = np.dtype(message_types.NUMPY_TYPES[_base_at(self.type_name, path)])
            return np.zeros((len(starts), 0), dtype=dtype)  # empty in every message of this layout
        if not inside:
            # Nothing in it varies among the messages of this layout: decode it once.
            value = _pick(layout.constant["__message__"], path)
            column = np.empty(len(starts), dtype=object)
            for k in range(len(starts)):
                column[k] = value
            return column
        return self._decoded(rows, [path])[path]

    def _add_decoded(self, rows, parts, rows_of_parts) -> None:
        for path, column in self._decoded(rows, self.paths).items():
            parts[path].append(column)
        rows_of_parts.append(rows)

    def _decoded(self, rows, paths: List[str]) -> Dict[str, np.ndarray]:
        """Columns of `paths` for `rows`, each message decoded once by rosbags, in the shapes
        the layout path gives (Time as int ns, numbers as arrays); None for a message that
        does not decode."""
        values: Dict[str, list] = {path: [] for path in paths}
        for row in rows:
            try:
                message = message_types.deserialize(self.data[row], self.type_name)
            except message_types.DecodeError:
                message = None
            for path in paths:
                values[path].append(None if message is None else _pick(message, path))
        return {path: _shaped(self.type_name, path, column) for path, column in values.items()}


def _shaped(type_name: str, path: str, values: list) -> np.ndarray:
    """Decoded plain values of one path as the layout path shapes them."""
    if all(v is not None for v in values):
        kind, detail = _field_def(type_name, path)
        inner = _type_at(type_name, path)
        if kind == Nodetype.BASE and detail[0] in message_types.NUMPY_TYPES:
            return np.asarray(values, dtype=message_types.NUMPY_TYPES[detail[0]])
        if inner in message_types.TIME_TYPES:
            return np.asarray([v["sec"] * 1_000_000_000 + v["nanosec"] for v in values], dtype=np.int64)
        if inner is not None and _scalar_count(inner) > 0:
            return np.asarray([_flat_numbers(v) for v in values], dtype=np.float64)
        if _is_number_array(type_name, path) and len({len(v) for v in values}) == 1:
            dtype = message_types.NUMPY_TYPES[_base_at(type_name, path)]
            return np.asarray(values, dtype=dtype).reshape(len(values), -1)
    column = np.empty(len(values), dtype=object)
    for k, value in enumerate(values):
        column[k] = value
    return column


def _flat_numbers(value) -> list:
    if isinstance(value, dict):
        return [x for v in value.values() for x in _flat_numbers(v)]
    return [value]


def _numbers(raw, starts, leaf: _Leaf, layout: _Layout) -> np.ndarray:
    order = "<" if layout.reference[1] & 1 else ">"
    width = leaf.end - leaf.start
    cells = raw[starts[:, None] + np.arange(leaf.start, leaf.end)]
    dtype = np.dtype(np.uint8) if leaf.base == "bool" else leaf.dtype.newbyteorder(order)
    values = cells.view(dtype).reshape(len(starts), -1) if width else np.zeros((len(starts), 0), dtype)
    values = values.astype(bool if leaf.base == "bool" else leaf.dtype)
    return values if leaf.is_array else values[:, 0]


def _pick(message, path):
    return message_types.to_plain(_get(message, path))


def _type_at(type_name: str, path: str):
    """The message type of `path` (None for a primitive or an array)."""
    current = type_name
    for name in path.split("."):
        fields = dict(message_types.STORE.fielddefs[current][1])
        kind, detail = fields[name]
        if kind != Nodetype.NAME:
            return None
        current = detail
    return current


def _field_def(type_name: str, path: str):
    *parents, leaf = path.split(".")
    current = type_name
    for name in parents:
        current = dict(message_types.STORE.fielddefs[current][1])[name][1]
    return dict(message_types.STORE.fielddefs[current][1])[leaf]


def _is_number_array(type_name: str, path: str) -> bool:
    kind, detail = _field_def(type_name, path)
    return (
        kind in (Nodetype.ARRAY, Nodetype.SEQUENCE)
        and detail[0][0] == Nodetype.BASE
        and detail[0][1][0] in message_types.NUMPY_TYPES
    )


def _base_at(type_name: str, path: str) -> str:
    return _field_def(type_name, path)[1][0][1][0]


def _scalar_count(type_name: str) -> int:
    """Numeric scalars in a message type, or -1 when it holds anything else."""
    count = 0
    for _, (kind, detail) in message_types.STORE.fielddefs[type_name][1]:
        if kind == Nodetype.BASE and detail[0] in message_types.NUMPY_TYPES:
            count += 1
        elif kind == Nodetype.NAME:
            inner = _scalar_count(detail)
            if inner < 0:
                return -1
            count += inner
        else:
            return -1
    return count


def _check_path(type_name: str, path: str, topic: str) -> None:
    current = type_name
    names = path.split(".")
    for depth, name in enumerate(names):
        fields = dict(message_types.STORE.fielddefs[current][1]) if current else {}
        if name not in fields:
            raise KeyError(f"{topic}: type {type_name} has no field '{path}'")
        kind, detail = fields[name]
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and depth < len(names) - 1:
            raise KeyError(f"{topic}: '{path}' goes into the array '{name}'; request '{name}' instead")
        current = detail if kind == Nodetype.NAME else None


def _concatenate(parts):
    if all(p.dtype != object for p in parts) and len({p.shape[1:] for p in parts}) == 1:
        return np.concatenate(parts)
    rows = np.empty(sum(len(p) for p in parts), dtype=object)
    position = 0
    for part in parts:
        for row in part:
            rows[position] = row.tolist() if isinstance(row, np.ndarray) else row
            position += 1
    return rows


_PARALLEL_CHUNKS = 64  # a file of fewer chunks is read in this process


def _workers(run: RunFile) -> int:
    """Processes to read `run` with: one per core (up to 4; SHIPSIM_READ_WORKERS sets it), for
    a complete file of many chunks, and only where forking is safe (no other thread)."""
    wanted = os.environ.get("SHIPSIM_READ_WORKERS")
    count = int(wanted) if wanted and wanted.isdigit() else min(4, os.cpu_count() or 1)
    if count < 2 or not run.complete or len(run.chunks) < _PARALLEL_CHUNKS or threading.active_count() > 1:
        return 1
    if "fork" not in multiprocessing.get_all_start_methods():
        return 1
    return count


def _read_slice(path: str, first: int, last: int, channel_ids: List[int]):
    """({channel: (data, log times, publish times)}, damage notes) of chunks [first, last)."""
    run = open_run(path)
    run.chunks = run.chunks[first:last]
    found: Dict[int, tuple] = {}
    for by_channel in run.chunk_messages(channel_ids):
        for channel_id, group in by_channel.items():
            data, log_time, publish_time = found.setdefault(channel_id, ([], [], []))
            data += [m.data for m in group]
            log_time += [m.log_time for m in group]
            publish_time += [m.publish_time for m in group]
    run.close()
    return found, run._damage


def _read_in_parallel(run: RunFile, readers: Dict[int, "_TopicReader"], workers: int) -> None:
    """The chunks in `workers` contiguous slices, each read by the library in a process of
    its own (the per-message parse is Python: one core reads about as fast as another)."""
    bounds = np.linspace(0, len(run.chunks), workers + 1).astype(int)
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork")) as pool:
        slices = [
            pool.submit(_read_slice, run.path, int(a), int(b), list(readers))
            for a, b in zip(bounds[:-1], bounds[1:])
            if b > a
        ]
        for future in slices:  # in file order
            found, damage = future.result()
            for channel_id, lists in found.items():
                readers[channel_id].add_lists(*lists)
            for kind, chunks in damage.items():
                for offset, detail in chunks.items():
                    run._note(kind, offset, detail)


def load_topics(run, request: Dict[str, List[str]]) -> Dict[str, Dict[str, np.ndarray]]:
    """{topic: {"log_time", "publish_time", path: array}} for `request` {topic: [paths]}.

    `run` is a path or an open RunFile (see the module docstring for the array shapes).
    """
    if not isinstance(run, RunFile):
        with open_run(run) as opened:
            return load_topics(opened, request)
    readers: Dict[int, _TopicReader] = {}
    by_topic: Dict[str, List[_TopicReader]] = {}
    for channel in run.channels.values():
        schema = run.schemas.get(channel.schema_id)
        if channel.topic in request and schema is not None:
            type_name = message_types.register_schema(schema.name, schema.data.decode("utf-8"))
            reader = _TopicReader(channel.topic, type_name, request[channel.topic] or [])
            readers[channel.id] = reader
            by_topic.setdefault(channel.topic, []).append(reader)
    workers = _workers(run) if readers else 1
    if workers > 1:
        _read_in_parallel(run, readers, workers)
    else:
        for by_channel in run.chunk_messages(list(readers)):
            for channel_id, group in by_channel.items():
                readers[channel_id].add(group)
    # An index that leaves messages out passes every check of its entries: hold the totals
    # to the summary's statistics, and walk the chunks for a channel that falls short.
    short = run.check_index_totals({c: len(r.data) for c, r in readers.items()})
    if short:
        for channel_id in short:
            readers[channel_id].clear()
        for messages in run.walked_messages(short):
            for channel_id in short:
                readers[channel_id].add([m for m in messages if m.channel_id == channel_id])
    result = {}
    for topic, topic_readers in by_topic.items():
        parts = [r.result() for r in topic_readers]
        if len(parts) == 1:
            result[topic] = parts[0]
        else:
            order = np.argsort(np.concatenate([p["log_time"] for p in parts]), kind="stable")
            result[topic] = {k: _concatenate([p[k] for p in parts])[order] for k in parts[0]}
    return result

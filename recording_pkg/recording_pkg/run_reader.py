"""Read a run's MCAP file, complete or cut short (a crash, a full disk, a copy in progress).

`open_run(path)` scans the top-level records from the start, so it needs no summary:
a file that ends early yields every complete chunk (and says so in `RunFile.truncated`);
an empty or non-MCAP file raises RunFileError with one line naming the file.
Messages come in blocks (one per chunk) with numpy arrays of record offsets per
channel, which `topic_arrays` turns into arrays of fields without a Python loop per
message; `iter_messages` gives them one by one in log-time order (for replay).
"""
import mmap
import os
import struct
import zlib
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from recording_pkg import mcap_records as rec

_LOG_TIME_AT = 1 + 8 + 2 + 4   # opcode, length, channel id, sequence
_UNREADABLE = "unreadable ({detail}); skipped"
_BAD_INDEX = "with a damaged message index ({detail}); read by walking its records"
_BROKEN_INDEX = -1   # channel key marking a chunk whose message index record could not be parsed
_LISTED = 5   # chunk offsets named in a note of damage; the rest are counted


class RunFileError(ValueError):
    """A file that is not a readable run; the message is one line naming the file."""


@dataclass
class ChunkRef:
    offset: int                       # of the chunk record in the file
    content: memoryview               # the chunk record's content
    indexes: Dict[int, memoryview] = field(default_factory=dict)   # channel -> (log_time, offset) u64 pairs


@dataclass
class Block:
    """Message records of one chunk (or of the file's top level) by channel."""

    data: memoryview                  # bytes the offsets point into
    offsets: Dict[int, np.ndarray]    # channel id -> record offsets (int64), in log-time order


@dataclass
class RunFile:
    """What `open_run` found; `truncated` is a one-line note when the file ends early, or
    (once its blocks have been read) when chunks in it are damaged: a chunk that cannot
    be read is skipped, a chunk whose message index does not match its records is read
    by walking the records; each kind is counted in the note."""

    path: str
    profile: str
    library: str
    schemas: Dict[int, rec.SchemaRecord]
    channels: Dict[int, rec.ChannelRecord]
    metadata: Dict[str, Dict[str, str]]
    chunks: List[ChunkRef]
    top_level: Dict[int, List[int]]
    truncated: Optional[str]
    _view: memoryview = None
    _scan_note: Optional[str] = None
    _damage: Dict[str, Dict[int, str]] = field(default_factory=dict)   # kind -> {chunk offset: detail}

    def topics(self):
        """{topic: type name} of every channel."""
        return {c.topic: self.schemas[c.schema_id].name if c.schema_id in self.schemas else ""
                for c in self.channels.values()}

    def channel_ids(self, topics=None):
        """Ids of the channels on `topics` (all when None)."""
        wanted = None if topics is None else set(topics)
        return [c.id for c in self.channels.values() if wanted is None or c.topic in wanted]

    def time_range(self):
        """(first, last) log time in ns of the messages, (None, None) when there are none."""
        bounds = []
        for chunk in self.chunks:
            start, end = struct.unpack_from("<QQ", chunk.content, 0)
            if start <= end:
                bounds += [start, end]
        for offsets in self.top_level.values():
            times = log_times(self._view, np.asarray(offsets, dtype=np.int64))
            bounds += [int(times.min()), int(times.max())]
        return (min(bounds), max(bounds)) if bounds else (None, None)

    def blocks(self, channel_ids=None):
        """Yield a Block per chunk (decompressed one at a time) and one for top-level messages."""
        wanted = None if channel_ids is None else set(channel_ids)
        for chunk in self.chunks:
            block = self._chunk_block(chunk, wanted)
            if block is not None and block.offsets:
                yield block
        if self.top_level:
            offsets = {c: np.asarray(o, dtype=np.int64) for c, o in self.top_level.items()
                       if wanted is None or c in wanted}
            if offsets:
                yield Block(self._view, offsets)

    def _chunk_block(self, chunk, wanted):
        try:
            parsed = rec.parse_chunk(chunk.content)
            data = _decompress(parsed)
        except (rec.McapFormatError, ValueError, struct.error, RuntimeError) as error:
            self._note(_UNREADABLE, chunk.offset, str(error))
            return None
        if _BROKEN_INDEX in chunk.indexes:
            self._note(_BAD_INDEX, chunk.offset, "malformed message index record")
        elif chunk.indexes and all(c in self.channels for c in chunk.indexes):
            indexed = _indexed_offsets(data, {c: pairs for c, pairs in chunk.indexes.items()
                                              if wanted is None or c in wanted})
            if isinstance(indexed, dict):
                return Block(memoryview(data), indexed)
            self._note(_BAD_INDEX, chunk.offset, indexed)
        return Block(memoryview(data), self._walk_chunk(data, wanted))

    def _walk_chunk(self, data, wanted):
        """Message offsets by channel from the records themselves (no message index)."""
        found, position, size = {}, 0, len(data)
        while position + 9 <= size:
            opcode, length = rec.RECORD_PREFIX.unpack_from(data, position)
            content_start = position + 9
            if content_start + length > size:
                break
            if opcode == rec.MESSAGE:
                (channel_id,) = struct.unpack_from("<H", data, content_start)
                if wanted is None or channel_id in wanted:
                    found.setdefault(channel_id, []).append(position)
            elif opcode == rec.SCHEMA:
                schema = rec.parse_schema(data[content_start:content_start + length])
                self.schemas.setdefault(schema.id, schema)
            elif opcode == rec.CHANNEL:
                channel = rec.parse_channel(data[content_start:content_start + length])
                self.channels.setdefault(channel.id, channel)
            position = content_start + length
        return {c: _time_sorted(data, np.asarray(o, dtype=np.int64)) for c, o in found.items()}

    def _note(self, kind, offset, detail):
        """Count damage of `kind` (a phrase with {detail}) in the chunk at byte `offset`; say it in `truncated`."""
        self._damage.setdefault(kind, {}).setdefault(offset, detail)
        parts = "; ".join(_damage_phrase(kind, chunks) for kind, chunks in self._damage.items())
        self.truncated = f"{self._scan_note}; {parts}" if self._scan_note else f"{self.path}: {parts}"

    def discover_channels(self):
        """Walk chunks without usable indexes, so channels defined only inside chunks are known."""
        for chunk in self.chunks:
            if not chunk.indexes or not all(c in self.channels for c in chunk.indexes):
                self._chunk_block(chunk, set())


def _damage_phrase(kind, chunks):
    (first, detail), *rest = chunks.items()
    if not rest:
        return f"chunk at byte {first} {kind.format(detail=detail)}"
    shown = ", ".join(str(offset) for offset in list(chunks)[:_LISTED]) + (", ..." if len(chunks) > _LISTED else "")
    return f"{len(chunks)} chunks at bytes {shown} {kind.format(detail=f'first: {detail}')}"


def _indexed_offsets(data, indexes):
    """{channel: record offsets in log-time order} from message indexes of a chunk, or a
    short phrase saying why they cannot be trusted: an entry must point inside the
    chunk at a message record of its channel, with its log time, that fits in the chunk
    (damaged index bytes point anywhere, also at other records)."""
    size = len(data)
    found = {}
    for channel_id, pairs in indexes.items():
        if len(pairs) % 16:
            return f"channel {channel_id}: {len(pairs)} bytes of index entries, not whole (log time, offset) pairs"
        table = np.frombuffer(pairs, dtype="<u8").reshape(-1, 2)
        last_start = size - rec.MESSAGE_PREFIX.size   # the last offset a message record fits at
        beyond = table[:, 1] > last_start if last_start >= 0 else np.ones(len(table), bool)
        if beyond.any():
            return f"channel {channel_id}: offset {int(table[beyond][0, 1])} outside the chunk's {size} bytes"
        offsets = table[:, 1].astype(np.int64)
        head = gather(data, offsets, rec.MESSAGE_PREFIX.size)
        length = head[:, 1:9].copy().view("<u8").ravel()
        matches = ((head[:, 0] == rec.MESSAGE) & (head[:, 9:11].copy().view("<u2").ravel() == channel_id)
                   & (head[:, _LOG_TIME_AT:_LOG_TIME_AT + 8].copy().view("<u8").ravel() == table[:, 0])
                   & (length >= rec.MESSAGE_FIXED) & (length <= (size - 9 - offsets).astype(np.uint64)))
        if not matches.all():
            return f"channel {channel_id}: entry at offset {int(offsets[~matches][0])} is not its message record"
        found[channel_id] = offsets[np.argsort(table[:, 0], kind="stable")]
    return found


def gather(data, offsets, width):
    """(n, width) uint8 rows of `data` starting at each of `offsets`."""
    raw = np.frombuffer(data, dtype=np.uint8)
    return raw[offsets[:, None] + np.arange(width)]


def log_times(data, offsets):
    """log_time (uint64) of the message records at `offsets`."""
    return gather(data, offsets + _LOG_TIME_AT, 8).view("<u8").ravel()


def _time_sorted(data, offsets):
    return offsets[np.argsort(log_times(data, offsets), kind="stable")] if len(offsets) > 1 else offsets


def _decompress(chunk):
    if chunk.compression == "":
        data = bytes(chunk.compressed)
    elif chunk.compression == "zstd":
        import zstandard
        try:
            data = zstandard.ZstdDecompressor().decompress(chunk.compressed, max_output_size=chunk.uncompressed_size)
        except zstandard.ZstdError as error:
            raise ValueError(f"zstd: {error}") from None
    elif chunk.compression == "lz4":
        import lz4.frame
        data = lz4.frame.decompress(chunk.compressed)
    else:
        raise ValueError(f"unsupported chunk compression {chunk.compression!r}")
    if len(data) != chunk.uncompressed_size:
        raise ValueError(f"decompressed to {len(data)} bytes, expected {chunk.uncompressed_size}")
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise ValueError("CRC mismatch")
    return data


def open_run(path):
    """Scan `path` and return a RunFile; RunFileError (one line, naming the file) if unusable."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size == 0:
                raise RunFileError(f"{path}: empty file, not an MCAP run")
            view = memoryview(mmap.mmap(handle.fileno(), 0, access=mmap.ACCESS_READ))
    except FileNotFoundError:
        raise RunFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise RunFileError(f"{path}: is a directory, not an MCAP file") from None
    except PermissionError:
        raise RunFileError(f"{path}: permission denied") from None
    if bytes(view[:len(rec.MAGIC)]) != rec.MAGIC:
        raise RunFileError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
    return _scan(path, view)


def _scan(path, view):
    size = len(view)
    position = len(rec.MAGIC)
    profile = library = None
    run = RunFile(path, "", "", {}, {}, {}, [], {}, None, view)
    complete = False
    while position + 9 <= size:
        opcode, length = rec.RECORD_PREFIX.unpack_from(view, position)
        start, end = position + 9, position + 9 + length
        if end > size:
            break
        content = view[start:end]
        try:
            if opcode == rec.HEADER:
                profile, library = rec.parse_header(content)
            elif opcode == rec.SCHEMA:
                schema = rec.parse_schema(content)
                run.schemas[schema.id] = schema
            elif opcode == rec.CHANNEL:
                channel = rec.parse_channel(content)
                run.channels[channel.id] = channel
            elif opcode == rec.CHUNK:
                run.chunks.append(ChunkRef(position, content))
            elif opcode == rec.MESSAGE_INDEX and run.chunks:
                try:
                    channel_id, pairs = rec.parse_message_index(content)
                    run.chunks[-1].indexes[channel_id] = pairs
                except (rec.McapFormatError, struct.error):
                    # Only the index is lost: the chunk is read by walking its records.
                    run.chunks[-1].indexes[_BROKEN_INDEX] = memoryview(b"")
            elif opcode == rec.MESSAGE:
                (channel_id,) = struct.unpack_from("<H", content, 0)
                run.top_level.setdefault(channel_id, []).append(position)
            elif opcode == rec.METADATA:
                name, entries = rec.parse_metadata(content)
                run.metadata[name] = entries
            elif opcode in (rec.DATA_END, rec.FOOTER):
                complete = True
                break
        except (rec.McapFormatError, struct.error, UnicodeDecodeError) as error:
            raise RunFileError(f"{path}: malformed record at byte {position} ({error})") from None
        position = end
    if profile is None:
        raise RunFileError(f"{path}: truncated before the MCAP header record")
    run.profile, run.library = profile, library
    if complete and bytes(view[-len(rec.MAGIC):]) != rec.MAGIC:
        run.truncated = f"{path}: truncated in its summary (every message is there; seeking readers need recover())"
    if not complete:
        run.truncated = (f"{path}: truncated at byte {position} of {size} (no summary); "
                         f"reading the {len(run.chunks)} complete chunks")
        if run.chunks:
            # The cut may have fallen among the last chunk's message indexes: walk that chunk.
            run.chunks[-1].indexes = {}
    run._scan_note = run.truncated
    return run


def iter_messages(run, topics=None, start_ns=None, end_ns=None):
    """Yield (channel, log_time_ns, publish_time_ns, data bytes) in log-time order per block
    (equal log times in file order)."""
    channels = run.channel_ids(topics)
    low = -1 if start_ns is None else start_ns
    high = 2**64 if end_ns is None else end_ns
    for block in run.blocks(channels):
        merged = np.concatenate(list(block.offsets.values()))
        data = block.data
        # Equal log times keep the order they were written in, with or without an index.
        for index in np.lexsort((merged, log_times(data, merged))):
            offset = int(merged[index])
            _, length, channel_id, _, log_time, publish_time = rec.MESSAGE_PREFIX.unpack_from(data, offset)
            if low <= log_time < high:
                body = offset + rec.MESSAGE_PREFIX.size
                yield run.channels[channel_id], log_time, publish_time, bytes(data[body:offset + 9 + length])

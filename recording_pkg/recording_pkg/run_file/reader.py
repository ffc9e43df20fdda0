"""Read a run's MCAP file through the `mcap` library, complete or cut short.

A complete file is opened with `mcap.reader.make_reader`: header, schemas, channels,
metadata and chunk indexes come from its summary, and `iter_messages` is the library's
(topic selection, time window, log-time order). A file without a usable summary (a
crash, a full disk, a copy in progress) is scanned with the library's StreamReader up
to the first record it cannot read; every complete chunk is then read, and
`RunFile.truncated` says what was cut. Damage inside a chunk is counted in that note:
a chunk that cannot be read is skipped, a chunk whose message index does not match its
records is read by the library's record walk (`breakup_chunk`).

`chunk_messages` serves the columnar reader (columns): per chunk, only the
messages of the wanted channels, located by the chunk's message index and parsed by the
library's Message record reader.
"""

from __future__ import annotations

import io
import os
import struct
from dataclasses import dataclass, field
from typing import Dict, Iterable, Iterator, List, Optional, Tuple

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, MessageIndex, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE, StreamReader, breakup_chunk, get_chunk_data_stream

MAGIC = b"\x89MCAP0\r\n"
_UNREADABLE = "unreadable ({detail}); skipped"
_BAD_INDEX = "with a damaged message index ({detail}); read by walking its records"
_SHORT_INDEX = (
    "message indexes of {topic} list {listed} of its {counted} messages; read by walking the chunks"
)
_LISTED = 5  # chunk offsets named in a note of damage; the rest are counted
# What the library raises on bytes that break the format (it has no one error type for it).
_FORMAT_ERRORS = (
    McapError,
    struct.error,
    ValueError,
    KeyError,
    IndexError,
    UnicodeDecodeError,
    RuntimeError,
    MemoryError,
    OverflowError,
    EOFError,
    zstandard.ZstdError,
)


_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_RECORD_PREFIX = struct.Struct("<BQ")


class _ByteSource:
    """The stream interface the library's record readers take (read1 ... read8, read,
    count), over bytes in memory: the library's ReadDataStream wraps a file object and
    costs several times more per field, which dominates reading a million messages."""

    __slots__ = ("data", "count", "size")

    def __init__(self, data, position: int = 0) -> None:
        self.data, self.count, self.size = data, position, len(data)

    def read1(self) -> int:
        start = self.count
        self.count = start + 1
        if start >= self.size:
            raise EndOfFile()
        return self.data[start]

    def read2(self) -> int:
        start = self.count
        self.count = start + 2
        if self.count > self.size:
            raise EndOfFile()
        return _U16.unpack_from(self.data, start)[0]

    def read4(self) -> int:
        start = self.count
        self.count = start + 4
        if self.count > self.size:
            raise EndOfFile()
        return _U32.unpack_from(self.data, start)[0]

    def read8(self) -> int:
        start = self.count
        self.count = start + 8
        if self.count > self.size:
            raise EndOfFile()
        return _U64.unpack_from(self.data, start)[0]

    def read(self, length: int) -> bytes:
        start = self.count
        self.count = start + length
        if self.count > self.size:
            raise EndOfFile()
        return self.data[start : self.count]

    def read_prefixed_string(self) -> str:
        return str(self.read(self.read4()), "utf-8")


class RunFileError(ValueError):
    """A file that is not a readable run; the message is one line naming the file."""


@dataclass
class ChunkRef:
    offset: int  # of the chunk record in the file
    start_time: int
    end_time: int
    index_offsets: Dict[int, int] = field(default_factory=dict)  # channel -> MessageIndex offset (summary)
    indexes: Optional[Dict[int, MessageIndex]] = None  # found by a scan; None: walk the chunk
    record: Optional[Chunk] = None  # kept by a scan


@dataclass
class RunFile:
    """What `open_run` found (see the module docstring)."""

    path: str
    profile: str
    library: str
    schemas: Dict[int, Schema]
    channels: Dict[int, Channel]
    metadata: Dict[str, Dict[str, str]]
    chunks: List[ChunkRef]
    truncated: Optional[str]
    complete: bool
    _file: io.BufferedReader = None
    _scan_note: Optional[str] = None
    _discovered: bool = False
    _reader: Optional[SeekingReader] = None  # the library's reader of a complete file, summary read
    message_counts: Dict[int, int] = field(default_factory=dict)  # per channel, from the summary
    _damage: Dict[str, Dict[int, str]] = field(default_factory=dict)  # kind -> {chunk offset: detail}

    def topics(self) -> Dict[str, str]:
        """{topic: type name} of every channel."""
        return {
            c.topic: self.schemas[c.schema_id].name if c.schema_id in self.schemas else ""
            for c in self.channels.values()
        }

    def channel_ids(self, topics: Optional[Iterable[str]] = None) -> List[int]:
        wanted = None if topics is None else set(topics)
        return [c.id for c in self.channels.values() if wanted is None or c.topic in wanted]

    def time_range(self) -> Tuple[Optional[int], Optional[int]]:
        """(first, last) log time in ns of the messages, (None, None) when there are none."""
        bounds = [t for c in self.chunks for t in (c.start_time, c.end_time)]
        return (min(bounds), max(bounds)) if bounds else (None, None)

    def __enter__(self) -> "RunFile":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()

    # ---- chunks -------------------------------------------------------------------------

    def _chunk_record(self, chunk: ChunkRef) -> Chunk:
        if chunk.record is not None:
            return chunk.record
        self._file.seek(chunk.offset + 1 + 8)
        return Chunk.read(ReadDataStream(self._file))

    def _chunk_data(self, chunk: ChunkRef) -> Optional[bytes]:
        try:
            record = self._chunk_record(chunk)
            stream, size = get_chunk_data_stream(record, validate_crc=True)
            data = stream.read(size)
        except _FORMAT_ERRORS as error:
            self._note(_UNREADABLE, chunk.offset, str(error) or type(error).__name__)
            return None
        if len(data) != record.uncompressed_size:
            self._note(
                _UNREADABLE,
                chunk.offset,
                f"decompressed to {len(data)} bytes, expected {record.uncompressed_size}",
            )
            return None
        return data

    def _indexes(self, chunk: ChunkRef, wanted: Optional[set]) -> Optional[Dict[int, MessageIndex]]:
        """The chunk's message indexes of the wanted channels, None when they cannot be used."""
        if chunk.indexes is not None:
            return {c: i for c, i in chunk.indexes.items() if wanted is None or c in wanted}
        if not chunk.index_offsets:
            return None
        found = {}
        for channel_id, offset in chunk.index_offsets.items():
            if wanted is not None and channel_id not in wanted:
                continue
            try:
                self._file.seek(offset)
                prefix = self._file.read(9)
                opcode, length = prefix[0], _U64.unpack_from(prefix, 1)[0]
                record = (
                    MessageIndex.read(_ByteSource(self._file.read(length)))
                    if opcode == Opcode.MESSAGE_INDEX
                    else None
                )
            except (IndexError, *_FORMAT_ERRORS):
                record = None
            if not isinstance(record, MessageIndex) or record.channel_id != channel_id:
                self._note(
                    _BAD_INDEX,
                    chunk.offset,
                    f"no message index record of channel {channel_id} at byte {offset}",
                )
                return None
            found[channel_id] = record
        return found

    def chunk_messages(
        self, channel_ids: Optional[Iterable[int]] = None
    ) -> Iterator[Dict[int, List[Message]]]:
        """Per readable chunk, {channel id: its messages in file order} of `channel_ids` (all when None)."""
        wanted = None if channel_ids is None else set(channel_ids)
        for chunk in self.chunks:
            if wanted is not None and chunk.index_offsets and not wanted & chunk.index_offsets.keys():
                continue  # the summary says the chunk holds none of them
            data = self._chunk_data(chunk)
            if data is None:
                continue
            indexes = self._indexes(chunk, wanted)
            messages = _indexed(data, indexes) if indexes is not None else None
            if isinstance(messages, str):
                self._note(_BAD_INDEX, chunk.offset, messages)
                messages = None
            if messages is None:
                messages = self._walk(chunk, data, wanted)
            if messages:
                yield messages

    def walked_messages(self, channel_ids: Optional[Iterable[int]] = None) -> Iterator[List[Message]]:
        """Per readable chunk, its messages of `channel_ids` in file order, by the library's
        record walk (no index used)."""
        wanted = None if channel_ids is None else set(channel_ids)
        for chunk in self.chunks:
            data = self._chunk_data(chunk)
            if data is not None:
                messages = self._walk_records(chunk, data, wanted)
                if messages:
                    yield messages

    def check_index_totals(self, found: Dict[int, int]) -> List[int]:
        """Channels whose messages found through the indexes (`found`: channel -> count, for
        every channel read) differ from the summary's statistics; each is noted."""
        short = []
        for channel_id, listed in found.items():
            counted = self.message_counts.get(channel_id)
            if counted is not None and counted != listed:
                short.append(channel_id)
                topic = self.channels[channel_id].topic
                note = _SHORT_INDEX.format(topic=topic, listed=listed, counted=counted)
                self.truncated = f"{self.truncated}; {note}" if self.truncated else f"{self.path}: {note}"
        return short

    def _walk(self, chunk: ChunkRef, data: bytes, wanted: Optional[set]) -> Dict[int, List[Message]]:
        messages: Dict[int, List[Message]] = {}
        for message in self._walk_records(chunk, data, wanted):
            messages.setdefault(message.channel_id, []).append(message)
        return messages

    def _walk_records(self, chunk: ChunkRef, data: bytes, wanted: Optional[set]) -> List[Message]:
        record = Chunk(
            compression="",
            data=data,
            message_start_time=chunk.start_time,
            message_end_time=chunk.end_time,
            uncompressed_crc=0,
            uncompressed_size=len(data),
        )
        try:
            records = breakup_chunk(record)
        except _FORMAT_ERRORS as error:
            self._note(_UNREADABLE, chunk.offset, f"records: {error or type(error).__name__}")
            return []
        messages = []
        for item in records:
            if isinstance(item, Schema):
                self.schemas.setdefault(item.id, item)
            elif isinstance(item, Channel):
                self.channels.setdefault(item.id, item)
            elif isinstance(item, Message) and (wanted is None or item.channel_id in wanted):
                messages.append(item)
        return messages

    def discover_channels(self) -> None:
        if self._discovered:
            return
        self._discovered = True
        """Walk the chunks of a scanned file, so channels defined only inside chunks are known."""
        if self.complete:
            return
        for chunk in self.chunks:
            data = self._chunk_data(chunk)
            if data is not None:
                self._walk_records(chunk, data, set())

    def _note(self, kind: str, offset: int, detail: str) -> None:
        self._damage.setdefault(kind, {}).setdefault(offset, detail)
        parts = "; ".join(_damage_phrase(k, chunks) for k, chunks in self._damage.items())
        self.truncated = f"{self._scan_note}; {parts}" if self._scan_note else f"{self.path}: {parts}"


def _damage_phrase(kind: str, chunks: Dict[int, str]) -> str:
    (first, detail), *rest = chunks.items()
    if not rest:
        return f"chunk at byte {first} {kind.format(detail=detail)}"
    shown = ", ".join(str(offset) for offset in list(chunks)[:_LISTED]) + (
        ", ..." if len(chunks) > _LISTED else ""
    )
    return f"{len(chunks)} chunks at bytes {shown} {kind.format(detail=f'first: {detail}')}"


def _indexed(data: bytes, indexes: Dict[int, MessageIndex]):
    """{channel: messages} at the index entries (the library's Message reader at each
    offset, in file order), or a phrase saying why the index cannot be trusted: every
    entry must point at a message record of its channel with its log time."""
    reader = _ByteSource(data)
    size = len(data)
    found = {}
    read, prefix, message_opcode = Message.read, _RECORD_PREFIX.unpack_from, Opcode.MESSAGE
    for channel_id, index in indexes.items():
        messages = []
        # Writers append entries as they write the records, so the index is in file order.
        for log_time, offset in index.records:
            if offset + 31 > size:
                return f"channel {channel_id}: offset {offset} outside the chunk's {size} bytes"
            opcode, length = prefix(data, offset)
            if opcode != message_opcode or length < 22 or offset + 9 + length > size:
                return f"channel {channel_id}: entry at offset {offset} is not a message record"
            reader.count = offset + 9
            message = read(reader, length)
            if message.channel_id != channel_id or message.log_time != log_time:
                return f"channel {channel_id}: entry at offset {offset} is not its message record"
            messages.append(message)
        found[channel_id] = messages
    return found


def open_run(path) -> RunFile:
    """Open `path` as a RunFile; RunFileError (one line, naming the file) if unusable."""
    path = os.fspath(path)
    try:
        handle = open(path, "rb")
    except FileNotFoundError:
        raise RunFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise RunFileError(f"{path}: is a directory, not an MCAP file") from None
    except PermissionError:
        raise RunFileError(f"{path}: permission denied") from None
    except OSError as error:
        raise RunFileError(f"{path}: cannot open ({error.strerror})") from None
    size = os.fstat(handle.fileno()).st_size
    if size == 0:
        handle.close()
        raise RunFileError(f"{path}: empty file, not an MCAP run")
    if handle.read(MAGIC_SIZE) != MAGIC:
        handle.close()
        raise RunFileError(f"{path}: not an MCAP file (it does not start with the MCAP magic)")
    handle.seek(0)
    try:
        run = _from_summary(path, handle, size)
        if run is None:
            run = _scan(path, handle, size)
    except BaseException:
        handle.close()
        raise
    return run


def _from_summary(path: str, handle, size: int) -> Optional[RunFile]:
    """The run from its summary, or None when the file has no usable one."""
    if handle.seek(-MAGIC_SIZE, io.SEEK_END) < MAGIC_SIZE or handle.read(MAGIC_SIZE) != MAGIC:
        return None
    try:
        handle.seek(0)
        reader = SeekingReader(handle, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None or (
            summary.statistics is not None and summary.statistics.chunk_count and not summary.chunk_indexes
        ):
            return None
        header = reader.get_header()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except (StopIteration, *_FORMAT_ERRORS):
        return None
    chunks = [
        ChunkRef(
            i.chunk_start_offset, i.message_start_time, i.message_end_time, dict(i.message_index_offsets)
        )
        for i in summary.chunk_indexes
    ]
    if any(c.offset + 9 > size for c in chunks):
        return None
    counts = dict(summary.statistics.channel_message_counts) if summary.statistics is not None else {}
    return RunFile(
        path,
        header.profile,
        header.library,
        dict(summary.schemas),
        dict(summary.channels),
        metadata,
        chunks,
        None,
        True,
        handle,
        message_counts=counts,
        _reader=reader,
    )


def _scan(path: str, handle, size: int) -> RunFile:
    """Read the records from the start with the library's StreamReader, up to the damage."""
    run = RunFile(path, "", "", {}, {}, {}, [], None, False, handle)
    handle.seek(0)
    header = None
    position = MAGIC_SIZE
    reason, ended = None, False
    records = StreamReader(handle, emit_chunks=True, record_size_limit=size).records
    try:
        for record in records:
            start, position = position, handle.tell()
            if isinstance(record, Header):
                header = record
            elif isinstance(record, Schema):
                run.schemas[record.id] = record
            elif isinstance(record, Channel):
                run.channels[record.id] = record
            elif isinstance(record, Chunk):
                run.chunks.append(
                    ChunkRef(start, record.message_start_time, record.message_end_time, indexes={})
                )
            elif isinstance(record, MessageIndex) and run.chunks:
                run.chunks[-1].indexes[record.channel_id] = record
            elif isinstance(record, Metadata):
                run.metadata[record.name] = dict(record.metadata)
            elif isinstance(record, (DataEnd, Footer)):
                ended = True
                break
    except (EndOfFile, struct.error):
        reason = "cut"
    except _FORMAT_ERRORS as error:
        reason = str(error) or type(error).__name__
    if header is None:
        raise RunFileError(f"{path}: truncated before the MCAP header record")
    run.profile, run.library = header.profile, header.library
    cut = (
        f"truncated at byte {position} of {size}"
        if reason in (None, "cut")
        else f"unreadable at byte {position} of {size} ({reason})"
    )
    if not ended:
        run.truncated = f"{path}: {cut} (no summary); reading the {len(run.chunks)} complete chunks"
        if run.chunks:
            # The cut may have fallen among the last chunk's message indexes: walk that chunk.
            run.chunks[-1].indexes = None
    else:
        run.truncated = (
            f"{path}: truncated in its summary (every message is there; seeking readers need recover)"
        )
    run._scan_note = run.truncated
    run.discover_channels()
    return run


def iter_messages(
    run: RunFile,
    topics: Optional[Iterable[str]] = None,
    start_ns: Optional[int] = None,
    end_ns: Optional[int] = None,
) -> Iterator[Tuple[Channel, int, int, bytes]]:
    """Yield (channel, log_time_ns, publish_time_ns, data) in log-time order, `start_ns <=
    log time < end_ns`. A complete file is read by the library's `iter_messages`; a
    scanned one chunk by chunk (log-time order within each chunk)."""
    topics = None if topics is None else list(topics)
    if start_ns is not None and end_ns is not None and start_ns > end_ns:
        raise ValueError(f"the window ends ({end_ns} ns) before it starts ({start_ns} ns)")
    low = -1 if start_ns is None else start_ns
    high = 2**64 if end_ns is None else end_ns
    given = set()  # (channel, sequence) of the messages given at the last log time
    if run.complete:
        reader = run._reader
        last = None
        try:
            for _, channel, message in reader.iter_messages(
                topics=topics, starting_at=start_ns, ending_before=end_ns, log_time_order=True
            ):
                yield channel, message.log_time, message.publish_time, message.data
                if message.log_time != last:
                    last, given = message.log_time, set()
                given.add((message.channel_id, message.sequence))
            return
        except _FORMAT_ERRORS:
            # A damaged chunk: go on chunk by chunk past what was given (the chunk reader
            # names the damage in `run.truncated`).
            if last is not None:
                low = last
    for messages in run.walked_messages(run.channel_ids(topics)):
        # Log-time order within the chunk; equal log times in file order (a stable sort).
        for message in sorted(messages, key=lambda m: m.log_time):
            if low <= message.log_time < high and (message.channel_id, message.sequence) not in given:
                yield run.channels[message.channel_id], message.log_time, message.publish_time, message.data

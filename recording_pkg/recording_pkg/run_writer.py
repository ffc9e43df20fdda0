"""RunWriter: one run into one MCAP file laid out like rosbag2's MCAP storage (no rclpy needed).

Messages collect in an in-memory chunk; a full chunk (`chunk_size` bytes of message
records) is compressed and written with its message indexes in one write to the file
descriptor, so after a crash (SIGKILL) every closed chunk is on disk and readable:
what can be lost is the open chunk, at most `chunk_size` bytes of messages (and, when
the owner calls `close_chunk` on a timer, at most that period of data). `close` writes
the rosbag2 metadata record and the summary (schemas, channels, statistics, chunk and
metadata indexes, summary offsets) that seeking readers need.

A write that fails (disk full, file too large) raises RunWriteError once; the writer
then stops, and the chunks written before stay in the file.

The output is one bare `.mcap` file, not a bag directory: `rosbags` (rosbag2.Reader and
highlevel.AnyReader), the `mcap` readers and Foxglove open it as it is, and the
`rosbag2` metadata record inside carries what rosbag2's metadata.yaml would.
"""
import os
import struct
import sys
import time
import zlib
from array import array

from recording_pkg import mcap_layout, mcap_records as rec
from recording_pkg.message_definitions import full_name, schema_text, type_hash as installed_type_hash

LIBRARY = "shipsim recording_pkg RunWriter"
COMPRESSIONS = ("zstd", "lz4", "none")


class RunWriteError(OSError):
    """The run file cannot be created or written; the message names the file and the cause."""


def _compressor(name):
    if name == "zstd":
        import zstandard
        return zstandard.ZstdCompressor(level=1).compress
    if name == "lz4":
        import lz4.frame
        return lz4.frame.compress
    if name == "none":
        return None
    raise ValueError(f"compression {name!r} is not one of {', '.join(COMPRESSIONS)}")


class _Topic:
    __slots__ = ("name", "type_name", "qos_yaml", "type_hash", "channel_id", "count")

    def __init__(self, name, type_name, qos_yaml, type_hash, channel_id):
        self.name, self.type_name, self.qos_yaml, self.type_hash = name, type_name, qos_yaml, type_hash
        self.channel_id = channel_id
        self.count = 0


class RunWriter:
    """Write a run: `add_topic` each topic once, `write` its CDR messages, `close` at the end.

    `metadata` is {record name: {key: value}} written as MCAP metadata records at once
    (e.g. the run's parameters, versions, git commit); `tf` an optional TfSynthesizer
    whose /tf messages are derived from the messages written (see tf_synthesis).
    Times are integer nanoseconds; `log_time_ns` is when the message was received (sim
    time), `publish_time_ns` the header stamp where there is one.
    """

    def __init__(self, path, overwrite=False, metadata=None, chunk_size=1 << 20, compression="zstd", tf=None):
        self.path = os.fspath(path)
        if chunk_size <= 0:
            raise ValueError(f"chunk_size {chunk_size} must be a positive number of bytes")
        self._compress = _compressor(compression)
        self.compression = "" if compression == "none" else compression
        self.chunk_size = int(chunk_size)
        self._fd = self._open(overwrite)
        self._offset = 0
        self._failed = None
        self._closed = False
        self._schemas = {}            # type name -> (schema id, schema record)
        self._topics = {}             # topic -> _Topic
        self._chunk_indexes = []
        self._metadata_indexes = []
        self._metadata_count = 0
        self._start_time = None
        self._end_time = 0
        self._message_count = 0
        self._written_messages = 0    # in chunks already on disk
        self._chunk_counts = {}       # channel id -> (log_time, offset) pairs of the open chunk
        self._new_chunk()
        self._tf = tf
        self._emit(rec.MAGIC + rec.header(mcap_layout.PROFILE, LIBRARY))
        for name, entries in (metadata or {}).items():
            self.add_metadata(name, entries)

    # ---- file ---------------------------------------------------------------------

    def _open(self, overwrite):
        folder = os.path.dirname(os.path.abspath(self.path))
        if os.path.exists(self.path) and not overwrite:
            raise RunWriteError(f"{self.path} exists; give --overwrite (overwrite=True from Python) to replace it")
        try:
            if not os.path.isdir(folder):
                os.makedirs(folder)
            flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0)
            return os.open(self.path, flags, 0o644)
        except (FileExistsError, NotADirectoryError):
            raise RunWriteError(f"cannot create {self.path}: {folder} is not a directory") from None
        except OSError as error:
            raise RunWriteError(f"cannot create {self.path}: {error.strerror}") from None

    def _emit(self, data):
        if self._failed:
            raise RunWriteError(self._failed)
        view = memoryview(data)
        try:
            while view:
                written = os.write(self._fd, view)
                self._offset += written
                view = view[written:]
        except OSError as error:
            self._failed = (f"cannot write {self.path}: {error.strerror}; the file keeps the "
                            f"{len(self._chunk_indexes)} chunks ({self._written_messages} messages) written before")
            raise RunWriteError(self._failed) from None

    # ---- topics and messages --------------------------------------------------------

    def add_topic(self, name, type_name, qos_yaml="", type_hash=None, definition=None):
        """Register a topic (once; again with the same type is a no-op) and return its channel id.

        `qos_yaml` is the offered_qos_profiles YAML (mcap_layout.qos_profiles_yaml);
        `type_hash` defaults to the installed type's RIHS01 hash, `definition` to its
        rosbag2 schema text.
        """
        type_name = full_name(type_name)
        known = self._topics.get(name)
        if known is not None:
            if known.type_name != type_name:
                raise ValueError(f"topic {name} is already recorded as {known.type_name}, not {type_name}")
            return known.channel_id
        if type_name not in self._schemas:
            text = schema_text(type_name) if definition is None else definition
            schema_id = len(self._schemas) + 1
            record = rec.schema(schema_id, type_name, mcap_layout.SCHEMA_ENCODING, text.encode("utf-8"))
            self._schemas[type_name] = (schema_id, record)
            self._emit(record)
        schema_id = self._schemas[type_name][0]
        digest = installed_type_hash(type_name) if type_hash is None else type_hash
        channel_id = len(self._topics) + 1
        self._emit(rec.channel(channel_id, schema_id, name, mcap_layout.MESSAGE_ENCODING,
                               mcap_layout.channel_metadata(qos_yaml, digest)))
        self._topics[name] = _Topic(name, type_name, qos_yaml or "", digest, channel_id)
        self._chunk_counts.setdefault(channel_id, array("Q"))
        return channel_id

    def topics(self):
        """{topic: (type name, message count)} written so far."""
        return {t.name: (t.type_name, t.count) for t in self._topics.values()}

    def write(self, topic, data, log_time_ns, publish_time_ns=None):
        """Append one CDR message of an added topic (raises KeyError for an unknown topic)."""
        entry = self._topics[topic]
        log_time = int(log_time_ns)
        self._append(entry, data, log_time, log_time if publish_time_ns is None else int(publish_time_ns))
        if self._tf is not None and topic in self._tf.source_topics:
            self.offer_tf_source(topic, data, log_time)

    def offer_tf_source(self, topic, data, log_time_ns):
        """Write the /tf messages a source message gives, without writing the message itself."""
        for tf_data, tf_stamp in self._tf.offer(topic, data):
            self._append(self._tf_topic(), tf_data, int(log_time_ns), tf_stamp)

    def _tf_topic(self):
        entry = self._topics.get(self._tf.topic)
        if entry is None:
            self.add_topic(self._tf.topic, self._tf.type_name, self._tf.qos_yaml, self._tf.type_hash, self._tf.definition)
            entry = self._topics[self._tf.topic]
        return entry

    def _append(self, entry, data, log_time, publish_time):
        if self._failed:
            raise RunWriteError(self._failed)
        buffer = self._chunk
        if not buffer:
            self._chunk_opened = time.monotonic()
        record = rec.MESSAGE_PREFIX.pack(rec.MESSAGE, rec.MESSAGE_FIXED + len(data), entry.channel_id,
                                         entry.count & 0xFFFFFFFF, log_time, publish_time) + data
        # The record goes in whole, then its index entry, each in one step: a Ctrl-C raised
        # in between (Python checks signals between bytecodes) leaves at worst an unindexed
        # message, never an index entry pointing past the chunk.
        offset = len(buffer)
        buffer += record
        self._chunk_counts[entry.channel_id].extend((log_time, offset))
        entry.count += 1
        self._message_count += 1
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        if len(buffer) >= self.chunk_size:
            self.close_chunk()

    def add_metadata(self, name, entries):
        """Write an MCAP metadata record {str: str} now (and index it in the summary)."""
        if self._failed:
            raise RunWriteError(self._failed)
        self.close_chunk()
        offset = self._offset
        record = rec.metadata(name, {str(k): str(v) for k, v in entries.items()})
        self._emit(record)
        self._metadata_indexes.append(rec.metadata_index(offset, len(record), name))
        self._metadata_count += 1

    # ---- chunks -----------------------------------------------------------------------

    def _new_chunk(self):
        self._chunk = bytearray()
        self._chunk_counts = {c: array("Q") for c in self._chunk_counts}
        self._chunk_start = 2**64 - 1
        self._chunk_end = 0
        self._chunk_opened = 0.0

    @property
    def chunk_age(self):
        """Seconds (monotonic) since the open chunk got its first message; 0 when empty."""
        return time.monotonic() - self._chunk_opened if self._chunk else 0.0

    def close_chunk(self):
        """Compress and write the open chunk with its message indexes (nothing if empty)."""
        if not self._chunk or self._failed:
            return
        raw = bytes(self._chunk)
        compressed = raw if self._compress is None else self._compress(raw)
        chunk_offset = self._offset
        chunk = rec.chunk(self._chunk_start, self._chunk_end, len(raw), zlib.crc32(raw), self.compression, compressed)
        indexes, offsets, position = [], {}, chunk_offset + len(chunk)
        for channel_id, entries in self._chunk_counts.items():
            if not entries:
                continue
            if sys.byteorder != "little":
                entries.byteswap()
            record = rec.message_index(channel_id, entries.tobytes())
            offsets[channel_id] = position
            position += len(record)
            indexes.append(record)
        index_bytes = b"".join(indexes)
        messages = sum(len(e) // 2 for e in self._chunk_counts.values())
        self._emit(chunk + index_bytes)
        self._chunk_indexes.append(rec.chunk_index(
            self._chunk_start, self._chunk_end, chunk_offset, len(chunk), offsets, len(index_bytes),
            self.compression, len(compressed), len(raw)))
        self._start_time = self._chunk_start if self._start_time is None else min(self._start_time, self._chunk_start)
        self._end_time = max(self._end_time, self._chunk_end)
        self._written_messages += messages
        self._new_chunk()

    # ---- end ----------------------------------------------------------------------------

    @property
    def failed(self):
        """The error message after a failed write, else None."""
        return self._failed

    def close(self):
        """Write the last chunk, the rosbag2 metadata and the summary; close the file.

        After a failed write (already raised) only the file descriptor is closed: the
        chunks written stay. RunWriteError if writing the end fails. Closing twice is a no-op.
        """
        if self._closed:
            return
        self._closed = True
        try:
            if not self._failed:
                self.close_chunk()
                self._write_summary()
        finally:
            os.close(self._fd)

    def _write_summary(self):
        start = self._start_time or 0
        topics = [(t.name, t.type_name, t.qos_yaml, t.type_hash, t.count) for t in self._topics.values()]
        self.add_metadata(mcap_layout.ROSBAG2_METADATA_NAME, {
            "serialized_metadata": mcap_layout.rosbag2_metadata(
                os.path.basename(self.path), topics, start, self._end_time, self.compression or "none"),
            "ROS_DISTRO": mcap_layout.ROS_DISTRO})
        self._emit(rec.data_end(0))
        summary_start = self._offset
        groups, offsets = [], []
        position = summary_start
        channels = [rec.channel(t.channel_id, self._schemas[t.type_name][0], t.name, mcap_layout.MESSAGE_ENCODING,
                                mcap_layout.channel_metadata(t.qos_yaml, t.type_hash)) for t in self._topics.values()]
        stats = rec.statistics(self._message_count, len(self._schemas), len(self._topics), self._metadata_count,
                               len(self._chunk_indexes), start, self._end_time,
                               {t.channel_id: t.count for t in self._topics.values()})
        for opcode, records in ((rec.SCHEMA, [r for _, r in self._schemas.values()]), (rec.CHANNEL, channels),
                                (rec.STATISTICS, [stats]), (rec.CHUNK_INDEX, self._chunk_indexes),
                                (rec.METADATA_INDEX, self._metadata_indexes)):
            if not records:
                continue
            group = b"".join(records)
            offsets.append(rec.summary_offset(opcode, position, len(group)))
            groups.append(group)
            position += len(group)
        summary_offset_start = position
        summary = b"".join(groups) + b"".join(offsets)
        footer = rec.footer_without_crc(summary_start, summary_offset_start)
        crc = zlib.crc32(footer, zlib.crc32(summary))
        self._emit(summary + footer + struct.pack("<I", crc) + rec.MAGIC)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

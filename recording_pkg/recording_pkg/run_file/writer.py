"""RunWriter: one run into one MCAP file through `mcap.writer.Writer`, laid out like rosbag2.

The library builds the records, chunks, message indexes and summary; this module adds
what rosbag2's MCAP storage puts on top (rosbag2_layout) and crash safety: the library
writes to a file object that hands each write straight to the operating system, so a
chunk is on disk as soon as the library closes it (after SIGKILL every closed chunk
reads with the library's non-seeking reader; at most `chunk_size` bytes of messages, or
one `close_chunk` period when the owner closes chunks on a timer, are lost).

A write that fails (disk full, file too large) raises RunWriteError, and so does every
call after it: the writer stops, and the chunks written before stay in the file
(`recover` finalises it).
"""

from __future__ import annotations

import os
import time
from typing import IO, TYPE_CHECKING, Any, Callable, cast

from mcap.opcode import Opcode
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from recording_pkg.run_file import message_types, rosbag2_layout

if TYPE_CHECKING:
    from recording_pkg.run_file.tf_synthesis import TfSynthesizer

LIBRARY = f"shipsim recording_pkg RunWriter ({LIBRARY_IDENTIFIER})"
COMPRESSIONS = ("zstd", "lz4", "none")
_LIBRARY_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}
_CHUNK_OPCODE = Opcode.CHUNK


class RunWriteError(OSError):
    """The run file cannot be created or written; the message names the file and the cause."""


class _DirectFile:
    """The file object the library writes to: every write goes to the OS at once."""

    def __init__(self, fd: int, path: str, on_chunk: Callable[[], None]) -> None:
        self.fd, self.path, self.on_chunk = fd, path, on_chunk
        self.failure: str | None = None

    def write(self, data: bytes | bytearray | memoryview) -> int:
        if self.failure:
            raise RunWriteError(self.failure)
        view = memoryview(data)
        chunk = len(view) > 0 and view[0] == _CHUNK_OPCODE
        try:
            while view:
                written = os.write(self.fd, view)
                view = view[written:]
        except OSError as error:
            self.failure = f"cannot write {self.path}: {error.strerror}"
            raise RunWriteError(self.failure) from None
        except BaseException:
            # A Ctrl-C between a partial write and the rest: what follows would not line up
            # with the records before it, so nothing more is written (recover keeps the chunks).
            self.failure = f"cannot write {self.path}: interrupted in the middle of a record"
            raise
        if chunk:
            self.on_chunk()
        return len(data)

    def tell(self) -> int:
        # The file's own offset: right even after an interrupted write.
        return os.lseek(self.fd, 0, os.SEEK_CUR)

    def flush(self) -> None:
        pass


class _Topic:
    __slots__ = ("name", "type_name", "qos_yaml", "type_hash", "channel_id", "count")

    def __init__(self, name, type_name, qos_yaml, type_hash, channel_id):
        self.name, self.type_name, self.qos_yaml, self.type_hash = name, type_name, qos_yaml, type_hash
        self.channel_id = channel_id
        self.count = 0


class RunWriter:
    """Write a run: `add_topic` each topic once, `write` its CDR messages, `close` at the end.

    `metadata` is {record name: {key: value}} written as MCAP metadata records at once
    (the run's parameters, versions, git commit); `tf` an optional TfSynthesizer whose
    /tf messages are derived from the messages written (see tf_synthesis). Times are
    integer nanoseconds; `log_time_ns` is when the message was received (sim time),
    `publish_time_ns` the header stamp where there is one. `chunk_size` bounds a chunk's
    uncompressed bytes; `close_chunk` (on the owner's timer) bounds its age.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        overwrite: bool = False,
        metadata: dict[str, dict[str, Any]] | None = None,
        chunk_size: int = 1 << 20,
        compression: str = "zstd",
        tf: TfSynthesizer | None = None,
    ) -> None:
        self.path = os.fspath(path)
        if chunk_size <= 0:
            raise ValueError(f"chunk_size {chunk_size} must be a positive number of bytes")
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression {compression!r} is not one of {', '.join(COMPRESSIONS)}")
        self.compression = "" if compression == "none" else compression
        self.chunk_size = int(chunk_size)
        self._file = _DirectFile(self._open(overwrite), self.path, self._chunk_written)
        # The library takes any object with write, tell and flush as its output.
        output = cast(IO[Any], self._file)
        self._writer = Writer(
            output, chunk_size=self.chunk_size, compression=_LIBRARY_COMPRESSION[compression]
        )
        self._closed = False
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._chunks = 0
        self._pending = 0  # messages in the open chunk
        self._written_messages = 0  # in chunks already on disk
        self._chunk_opened = 0.0
        self._start_time: int | None = None
        self._end_time = 0
        self._tf = tf
        self._guard(self._writer.start, rosbag2_layout.PROFILE, LIBRARY)
        for name, entries in (metadata or {}).items():
            self.add_metadata(name, entries)

    def _open(self, overwrite: bool) -> int:
        folder = os.path.dirname(os.path.abspath(self.path))
        if os.path.exists(self.path) and not overwrite:
            raise RunWriteError(
                f"{self.path} exists; give --overwrite (overwrite=True from Python) to replace it"
            )
        try:
            if not os.path.isdir(folder):
                os.makedirs(folder)
            flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0)
            if not overwrite:
                flags |= os.O_EXCL  # no race between the check above and the creation
            return os.open(self.path, flags, 0o644)
        except FileExistsError:
            if os.path.isdir(folder):
                raise RunWriteError(
                    f"{self.path} exists; give --overwrite (overwrite=True from Python) to replace it"
                ) from None
            raise RunWriteError(f"cannot create {self.path}: {folder} is not a directory") from None
        except NotADirectoryError:
            raise RunWriteError(f"cannot create {self.path}: {folder} is not a directory") from None
        except OSError as error:
            raise RunWriteError(f"cannot create {self.path}: {error.strerror}") from None

    def _chunk_written(self) -> None:
        self._chunks += 1
        self._written_messages += self._pending
        self._pending = 0

    def _guard(self, call, *args, **kwargs):
        """Call the library; a failed write raises RunWriteError naming what is kept."""
        if self._file.failure:
            raise RunWriteError(self.failed)
        try:
            return call(*args, **kwargs)
        except RunWriteError:
            raise RunWriteError(self.failed) from None

    # ---- topics and messages --------------------------------------------------------

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_yaml: str = "",
        type_hash: str | None = None,
        definition: str | None = None,
    ) -> int:
        """Register a topic (again with the same type is a no-op) and return its channel id.

        `qos_yaml` is the offered_qos_profiles YAML (rosbag2_layout.qos_profiles_yaml);
        `type_hash` defaults to the type's RIHS01 hash, `definition` to its schema text.
        """
        type_name = message_types.full_name(type_name)
        rosbag2_layout.parse_qos_profiles(qos_yaml)  # ValueError now, not when the file is finalised
        known = self._topics.get(name)
        if known is not None:
            if known.type_name != type_name:
                raise ValueError(f"topic {name} is already recorded as {known.type_name}, not {type_name}")
            return known.channel_id
        if type_name not in self._schemas:
            text = message_types.schema_text(type_name) if definition is None else definition
            self._schemas[type_name] = self._guard(
                self._writer.register_schema, type_name, rosbag2_layout.SCHEMA_ENCODING, text.encode("utf-8")
            )
        digest = message_types.type_hash(type_name) if type_hash is None else type_hash
        channel_id = self._guard(
            self._writer.register_channel,
            name,
            rosbag2_layout.MESSAGE_ENCODING,
            self._schemas[type_name],
            rosbag2_layout.channel_metadata(qos_yaml, digest),
        )
        self._topics[name] = _Topic(name, type_name, qos_yaml or "", digest, channel_id)
        return channel_id

    def topics(self) -> dict[str, tuple[str, int]]:
        """{topic: (type name, message count)} written so far."""
        counts = self._library_counts()
        return {t.name: (t.type_name, counts.get(t.channel_id, t.count)) for t in self._topics.values()}

    def _library_counts(self) -> dict[int, int]:
        """{channel id: messages} as the library counts them for the file's statistics record
        (mcap 1.6 keeps them in its private statistics; our own counts where it does not)."""
        statistics = getattr(self._writer, "_Writer__statistics", None)
        counts = getattr(statistics, "channel_message_counts", None)
        return dict(counts) if counts is not None else {}

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Append one CDR message of an added topic (KeyError for an unknown topic)."""
        entry = self._topics[topic]
        log_time = int(log_time_ns)
        self._append(entry, data, log_time, log_time if publish_time_ns is None else int(publish_time_ns))
        if self._tf is not None and topic in self._tf.source_topics:
            self.offer_tf_source(topic, data, log_time)

    def offer_tf_source(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Write the /tf messages a source message gives, without writing the message itself."""
        tf = self._tf
        if tf is None:
            raise ValueError("this RunWriter has no TfSynthesizer (tf=...)")
        for tf_data, tf_stamp in tf.offer(topic, data):
            entry = self._topics.get(tf.topic)
            if entry is None:
                self.add_topic(tf.topic, tf.type_name, tf.qos_yaml, tf.type_hash)
                entry = self._topics[tf.topic]
            self._append(entry, tf_data, int(log_time_ns), tf_stamp)

    def _append(self, entry: _Topic, data: bytes, log_time: int, publish_time: int) -> None:
        if self._file.failure:
            raise RunWriteError(self.failed)
        if not self._pending:
            self._chunk_opened = time.monotonic()
        # Counted before the library call (a chunk it closes includes this message). A Ctrl-C
        # inside the call may come before or after the library took the message: the counts
        # in the file's metadata are the library's own (_library_counts), whichever it was.
        self._pending += 1
        try:
            self._writer.add_message(entry.channel_id, log_time, data, publish_time, entry.count & 0xFFFFFFFF)
        except RunWriteError:
            raise RunWriteError(self.failed) from None
        except BaseException:
            self._pending = max(0, self._pending - 1)
            entry.count = self._library_counts().get(entry.channel_id, entry.count)
            raise
        entry.count += 1
        if self._start_time is None or log_time < self._start_time:
            self._start_time = log_time
        if log_time > self._end_time:
            self._end_time = log_time

    def add_metadata(self, name: str, entries: dict[str, Any]) -> None:
        """Write an MCAP metadata record {str: str} now (indexed in the summary)."""
        self._guard(self._writer.add_metadata, name, {str(k): str(v) for k, v in entries.items()})

    # ---- chunks -----------------------------------------------------------------------

    @property
    def chunk_age(self) -> float:
        """Seconds (monotonic) since the open chunk got its first message; 0 when empty."""
        return time.monotonic() - self._chunk_opened if self._pending else 0.0

    def close_chunk(self) -> None:
        """Write the open chunk (compressed, with its message indexes) now; nothing if empty."""
        if self._pending and not self._file.failure:
            self._guard(self._writer.flush)

    # ---- end ----------------------------------------------------------------------------

    @property
    def failed(self) -> str | None:
        """The error message after a failed write, else None."""
        if not self._file.failure:
            return None
        return (
            f"{self._file.failure}; the file keeps the {self._chunks} chunks "
            f"({self._written_messages} messages) written before"
        )

    def close(self) -> None:
        """Write the last chunk, the rosbag2 metadata and the summary; close the file.

        After a failed write (already raised) only the file is closed: the chunks written
        stay. RunWriteError if writing the end fails. Closing twice is a no-op.
        """
        if self._closed:
            return
        self._closed = True
        try:
            if not self._file.failure:
                self.close_chunk()
                topics = [
                    (t.name, t.type_name, t.qos_yaml, t.type_hash, t.count) for t in self._topics.values()
                ]
                self.add_metadata(
                    rosbag2_layout.ROSBAG2_METADATA_NAME,
                    {
                        "serialized_metadata": rosbag2_layout.rosbag2_metadata(
                            os.path.basename(self.path),
                            topics,
                            self._start_time or 0,
                            self._end_time,
                            self.compression or "none",
                        ),
                        "ROS_DISTRO": rosbag2_layout.ROS_DISTRO,
                    },
                )
                self._guard(self._writer.finish)
        finally:
            os.close(self._file.fd)

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""The MCAP binary format (https://mcap.dev/spec), version 0: record encoders and decoders.

Every record is an opcode byte, a uint64 content length and the content, little endian;
strings and byte arrays carry a uint32 length, maps and arrays a uint32 byte length.
Writer and reader of this package share this one description of the layout.
"""
import struct
from dataclasses import dataclass
from typing import Dict

MAGIC = b"\x89MCAP0\r\n"

HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08
ATTACHMENT, ATTACHMENT_INDEX, STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET, DATA_END = (
    0x09, 0x0A, 0x0B, 0x0C, 0x0D, 0x0E, 0x0F)

RECORD_PREFIX = struct.Struct("<BQ")
# Message record: prefix, channel_id u16, sequence u32, log_time u64, publish_time u64, then data.
MESSAGE_PREFIX = struct.Struct("<BQHIQQ")
MESSAGE_FIXED = 2 + 4 + 8 + 8
FOOTER_SIZE = 1 + 8 + 8 + 8 + 4


class McapFormatError(ValueError):
    """Bytes that break the MCAP layout (the reader names the file and the offset)."""


def _string(text):
    encoded = text.encode("utf-8")
    return struct.pack("<I", len(encoded)) + encoded


def _map(entries):
    body = b"".join(_string(k) + _string(v) for k, v in entries.items())
    return struct.pack("<I", len(body)) + body


def record(opcode, content):
    return RECORD_PREFIX.pack(opcode, len(content)) + content


def header(profile, library):
    return record(HEADER, _string(profile) + _string(library))


def schema(schema_id, name, encoding, data):
    return record(SCHEMA, struct.pack("<H", schema_id) + _string(name) + _string(encoding)
                  + struct.pack("<I", len(data)) + data)


def channel(channel_id, schema_id, topic, message_encoding, metadata):
    return record(CHANNEL, struct.pack("<HH", channel_id, schema_id) + _string(topic)
                  + _string(message_encoding) + _map(metadata))


def chunk(start_time, end_time, uncompressed_size, uncompressed_crc, compression, compressed):
    return record(CHUNK, struct.pack("<QQQI", start_time, end_time, uncompressed_size, uncompressed_crc)
                  + _string(compression) + struct.pack("<Q", len(compressed)) + compressed)


def message_index(channel_id, entries):
    """`entries`: bytes of (log_time u64, offset u64) pairs."""
    return record(MESSAGE_INDEX, struct.pack("<HI", channel_id, len(entries)) + entries)


def chunk_index(start_time, end_time, chunk_offset, chunk_length, index_offsets, index_length,
                compression, compressed_size, uncompressed_size):
    offsets = b"".join(struct.pack("<HQ", c, o) for c, o in index_offsets.items())
    return record(CHUNK_INDEX, struct.pack("<QQQQ", start_time, end_time, chunk_offset, chunk_length)
                  + struct.pack("<I", len(offsets)) + offsets + struct.pack("<Q", index_length)
                  + _string(compression) + struct.pack("<QQ", compressed_size, uncompressed_size))


def statistics(message_count, schema_count, channel_count, metadata_count, chunk_count,
               start_time, end_time, channel_counts):
    counts = b"".join(struct.pack("<HQ", c, n) for c, n in channel_counts.items())
    return record(STATISTICS, struct.pack("<QHIIIIQQ", message_count, schema_count, channel_count, 0,
                                          metadata_count, chunk_count, start_time, end_time)
                  + struct.pack("<I", len(counts)) + counts)


def metadata(name, entries):
    return record(METADATA, _string(name) + _map(entries))


def metadata_index(offset, length, name):
    return record(METADATA_INDEX, struct.pack("<QQ", offset, length) + _string(name))


def summary_offset(group_opcode, group_start, group_length):
    return record(SUMMARY_OFFSET, struct.pack("<BQQ", group_opcode, group_start, group_length))


def data_end(crc=0):
    return record(DATA_END, struct.pack("<I", crc))


def footer_without_crc(summary_start, summary_offset_start):
    """The footer up to its summary_crc field (the CRC covers these bytes too)."""
    return RECORD_PREFIX.pack(FOOTER, 20) + struct.pack("<QQ", summary_start, summary_offset_start)


# ---- decoding -------------------------------------------------------------------------


class _Cursor:
    __slots__ = ("data", "pos")

    def __init__(self, data, pos=0):
        self.data = data
        self.pos = pos

    def take(self, fmt):
        values = struct.unpack_from(fmt, self.data, self.pos)
        self.pos += struct.calcsize(fmt)
        return values

    def string(self):
        (length,) = self.take("<I")
        end = self.pos + length
        if end > len(self.data):
            raise McapFormatError("string runs past its record")
        text = bytes(self.data[self.pos:end]).decode("utf-8")
        self.pos = end
        return text

    def blob(self, length_format="<I"):
        (length,) = self.take(length_format)
        end = self.pos + length
        if end > len(self.data):
            raise McapFormatError("byte array runs past its record")
        value = self.data[self.pos:end]
        self.pos = end
        return value

    def string_map(self):
        body = _Cursor(self.blob())
        entries = {}
        while body.pos < len(body.data):
            key = body.string()
            entries[key] = body.string()
        return entries


@dataclass(frozen=True)
class SchemaRecord:
    id: int
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True)
class ChannelRecord:
    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: Dict[str, str]


@dataclass(frozen=True)
class ChunkRecord:
    start_time: int
    end_time: int
    uncompressed_size: int
    uncompressed_crc: int
    compression: str
    compressed: memoryview


def parse_header(content):
    cursor = _Cursor(content)
    return cursor.string(), cursor.string()


def parse_schema(content):
    cursor = _Cursor(content)
    (schema_id,) = cursor.take("<H")
    return SchemaRecord(schema_id, cursor.string(), cursor.string(), bytes(cursor.blob()))


def parse_channel(content):
    cursor = _Cursor(content)
    channel_id, schema_id = cursor.take("<HH")
    return ChannelRecord(channel_id, schema_id, cursor.string(), cursor.string(), cursor.string_map())


def parse_chunk(content):
    cursor = _Cursor(content)
    start, end, size, crc = cursor.take("<QQQI")
    compression = cursor.string()
    return ChunkRecord(start, end, size, crc, compression, cursor.blob("<Q"))


def parse_message_index(content):
    """(channel_id, memoryview of the (log_time, offset) u64 pairs)."""
    cursor = _Cursor(content)
    (channel_id,) = cursor.take("<H")
    return channel_id, cursor.blob()


def parse_metadata(content):
    cursor = _Cursor(content)
    return cursor.string(), cursor.string_map()

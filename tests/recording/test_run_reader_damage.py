"""Damaged message indexes: the reader checks them against the chunk's records and walks
the chunk instead; analyze and load_topics then give what the undamaged file gives."""

import io
import json
import struct

import numpy as np
import pytest

from mcap.records import Footer, MessageIndex
from mcap.stream_reader import StreamReader

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.analysis.command import main as analyze_main
from recording_pkg.run_file.reader import iter_messages, open_run
from recording_pkg.run_file.writer import RunWriter
from recording_pkg.run_file.synthetic_run import SyntheticRun, write_synthetic_run
from recording_pkg.run_file.columns import load_topics

_PAIR = struct.Struct("<QQ")  # (log time, offset) of one message index entry
_PAIRS_AT = 9 + 2 + 4  # record prefix, channel id, byte length of the pairs


def message_indexes(data):
    """[(record position, channel id, number of entries)] of every message index record,
    found by the mcap library's record reader."""
    stream = io.BytesIO(bytes(data))
    found, position = [], 8
    for record in StreamReader(stream, emit_chunks=True).records:
        if isinstance(record, MessageIndex):
            found.append((position, record.channel_id, len(record.records)))
        if isinstance(record, Footer):
            break
        position = stream.tell()
    return found


def counter_run(path, chunks=8, per_chunk=40):
    """Two topics, uncompressed chunks of `per_chunk` messages each: (topic, log ns, bytes) written."""
    profile = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile()])
    written = []
    with RunWriter(path, chunk_size=per_chunk * 60, compression="none") as writer:
        writer.add_topic("/a", "std_msgs/msg/UInt32", profile)
        writer.add_topic("/b", "std_msgs/msg/UInt32", profile)
        for k in range(chunks * per_chunk):
            topic = "/a" if k % 3 else "/b"
            data = b"\x00\x01\x00\x00" + k.to_bytes(4, "little")
            writer.write(topic, data, (k // 2) * 1000)  # pairs share a log time: file order must hold
            written.append((topic, (k // 2) * 1000, data))
    return written


def read_all(path):
    """What the library's iterator gives (it walks every chunk, so a damaged index does not
    touch it), after checking that the columnar reader (which follows the message indexes)
    gives the same; the run's note is the columnar reader's."""
    run = open_run(path)
    messages = [(c.topic, log, d) for c, log, _, d in iter_messages(run)]
    columns = load_topics(run, {"/a": ["data"], "/b": ["data"]})
    for topic in ("/a", "/b"):
        expected = [(log, int.from_bytes(d[4:8], "little")) for t, log, d in messages if t == topic]
        assert list(zip(columns[topic]["log_time"], columns[topic]["data"])) == expected
    return messages, run


def set_entry(data, index_position, entry, offset=None, log_time=None):
    at = index_position + _PAIRS_AT + entry * _PAIR.size
    old_time, old_offset = _PAIR.unpack_from(data, at)
    _PAIR.pack_into(
        data, at, old_time if log_time is None else log_time, old_offset if offset is None else offset
    )
    return old_offset


@pytest.mark.parametrize(
    "damage",
    [
        "offset past the chunk",
        "offset at another channel's record",
        "offset inside a record",
        "wrong log time",
        "index record cut short",
    ],
)
def test_a_damaged_message_index_is_read_by_walking_the_chunk(tmp_path, damage):
    path = tmp_path / "run.mcap"
    written = counter_run(path)
    data = bytearray(path.read_bytes())
    indexes = message_indexes(data)
    position, channel, count = indexes[2]  # first chunk, /a or /b
    other = next(p for p, c, _ in indexes if c != channel)
    if damage == "offset past the chunk":
        set_entry(data, position, 1, offset=0xB7F3_0000_0000_1234)  # what XORed bytes look like
    elif damage == "offset at another channel's record":
        set_entry(data, position, 1, offset=_PAIR.unpack_from(data, other + _PAIRS_AT)[1])
    elif damage == "offset inside a record":
        set_entry(data, position, 1, offset=set_entry(data, position, 1) + 5)
    elif damage == "wrong log time":
        set_entry(data, position, 1, log_time=10**12)
    else:  # the pairs' byte length claims more than the record holds: the record cannot be parsed
        struct.pack_into("<I", data, position + 9 + 2, count * _PAIR.size + 16)
    path.write_bytes(bytes(data))
    got, run = read_all(path)
    assert got == written
    assert f"{path}: chunk at byte " in run.truncated and "with a damaged message index" in run.truncated
    assert "read by walking its records" in run.truncated


def test_damaged_chunks_are_counted_in_one_note(tmp_path):
    path = tmp_path / "run.mcap"
    written = counter_run(path, chunks=8)
    starts = sorted(c.offset for c in open_run(path).chunks)
    data = bytearray(path.read_bytes())
    damaged = set()
    for position, _, _ in message_indexes(data):
        chunk = max(s for s in starts if s < position)  # the chunk an index record follows
        if chunk not in damaged:
            set_entry(data, position, 0, offset=2**40)
            damaged.add(chunk)
    path.write_bytes(bytes(data))
    got, run = read_all(path)
    assert got == written and len(damaged) == len(starts) > 5
    # One phrase for all of them: the count, the first five offsets, the first reason.
    assert (
        f"{path}: {len(starts)} chunks at bytes {', '.join(map(str, starts[:5]))}, ... with a damaged message "
        f"index (first: channel" in run.truncated
    )
    assert run.truncated.count("damaged message index") == 1


def test_xored_bytes_in_the_index_of_a_recorded_run(tmp_path, capsys):
    """The review's case: 400 bytes XORed among the first chunk's message indexes of a
    zstd run; analyze warns and reports what the intact file gives."""
    path, damaged = tmp_path / "run.mcap", tmp_path / "damaged.mcap"
    write_synthetic_run(path, SyntheticRun(duration=4.0, rate=1000.0))
    data = bytearray(path.read_bytes())
    first = message_indexes(data)[:12]
    start = first[4][0] + _PAIRS_AT + 8  # inside the entries of the fifth index
    for k in range(start, start + 400):
        data[k] ^= 0xFF
    damaged.write_bytes(bytes(data))
    request = {
        "/arm/tip_pose": ["pose.position"],
        "/joint_states": ["effort"],
        "/ship/odom": ["pose.pose.position"],
    }
    intact, broken = load_topics(path, request), load_topics(damaged, request)
    for topic in request:
        for key, values in intact[topic].items():
            assert np.array_equal(values, broken[topic][key]), (topic, key)
    results = []
    for name, source in (("intact", path), ("damaged", damaged)):
        assert analyze_main([str(source), "-o", str(tmp_path / name)]) == 0
        results.append(json.loads((tmp_path / name / "metrics.json").read_text())["runs"][0])
    assert "with a damaged message index" in capsys.readouterr().err
    assert results[1]["tip_error"] == results[0]["tip_error"] and results[1]["torque"] == results[0]["torque"]
    assert results[1]["truncated"] and not results[0]["truncated"]


def test_an_index_that_leaves_a_message_out_is_caught_by_the_statistics(tmp_path):
    """Every entry of a shortened index checks out; the summary's per-channel count does not."""
    path = tmp_path / "run.mcap"
    written = counter_run(path)
    data = bytearray(path.read_bytes())
    position, channel, count = message_indexes(data)[2]
    # One entry fewer: the byte length of the pairs says so, the last pair is left unread.
    struct.pack_into("<I", data, position + 9 + 2, (count - 1) * _PAIR.size)
    path.write_bytes(bytes(data))
    got, run = read_all(path)
    assert got == written
    assert "read by walking the chunks" in run.truncated

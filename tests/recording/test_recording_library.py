"""The recording on the mcap library: old files, crash safety, recovery, selection.

References: the `mcap` library's own readers (seeking and non-seeking), rosbags'
rosbag2 Reader and AnyReader, and the in-process runner, which is deterministic, so a
run recorded by the earlier hand-written writer (tests/recording/fixtures) must hold exactly what
the runner computes today.
"""

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario
from conftest import python_module, streamed_counts, wait_for
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from recording_pkg.analysis.command import main as analyze_main
from recording_pkg.run_file.columns import load_topics
from recording_pkg.run_file.reader import iter_messages, open_run
from recording_pkg.run_file.recovery import main as recover_main
from recording_pkg.run_file.writer import RunWriter
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as RosbagsReader

LEGACY = Path(__file__).parent / "fixtures" / "legacy_writer_run.mcap"
# How the fixture was made (with the hand-written writer the library replaced):
# run_inprocess sea_state_5_regular --duration 3 --switch 0:pd --switch 1.5:rlc -o legacy_writer_run.mcap
LEGACY_RUN = dict(scenario="sea_state_5_regular", duration=3.0, schedule=[(0.0, "pd"), (1.5, "rlc")])


def counter(k):
    return b"\x00\x01\x00\x00" + int(k).to_bytes(4, "little")


# ---- files written by the earlier writer -----------------------------------------------------


def test_a_legacy_run_reads_as_what_was_written_and_what_the_runner_computes():
    assert LEGACY.stat().st_size < 1 << 20
    run = open_run(LEGACY)
    assert (
        run.complete and run.truncated is None and run.library.startswith("shipsim recording_pkg RunWriter")
    )
    data = load_topics(
        run,
        {
            "/joint_states": ["position", "name"],
            "/arm/tip_pose": ["pose.position"],
            "/arm/active_controller_state": ["data"],
        },
    )
    # What was written, bit for bit, as the mcap + mcap_ros2 readers (independent of ours) decode it.
    with open(LEGACY, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        decoded = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/joint_states"])]
    states = data["/joint_states"]
    assert np.array_equal(states["position"], np.array([list(m.position) for m in decoded]))
    # And what the runner computes today from the same scenario: to the last bits where the
    # dynamics build is the one that wrote the file (Python 3.11 here), within 1e-9 rad
    # elsewhere (another Pinocchio wheel rounds differently).
    # It was recorded before the simulator applied a computation delay (the design assumed
    # one step): the same run is the simulator's delay 0 with the design's 1.
    scenario = load_scenario(LEGACY_RUN["scenario"])
    scenario["simulator"]["command_delay_steps"] = 0
    result = run_scenario(scenario, LEGACY_RUN["duration"], schedule=LEGACY_RUN["schedule"])
    assert list(states["name"][0]) == result.joint_names
    assert np.array_equal(states["publish_time"], np.round(result.t * 1e9).astype(np.int64))
    assert np.allclose(states["position"], result.q, rtol=0, atol=1e-9)
    assert np.allclose(data["/arm/tip_pose"]["pose.position"], result.tip_deck, rtol=0, atol=1e-9)
    assert list(data["/arm/active_controller_state"]["data"]) == ["pd", "pd", "rlc"]


def test_a_legacy_run_replays_recovers_and_analyses(tmp_path):
    messages = list(iter_messages(open_run(LEGACY)))
    with open(LEGACY, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        assert sum(reader.get_summary().statistics.channel_message_counts.values()) == len(messages)
        for _, _channel, _, decoded in reader.iter_decoded_messages(topics=["/tf"]):
            assert decoded.transforms
    fixed = tmp_path / "fixed.mcap"
    assert recover_main([str(LEGACY), "-o", str(fixed)]) == 0
    assert [(c.topic, log, data) for c, log, _, data in iter_messages(open_run(fixed))] == [
        (c.topic, log, data) for c, log, _, data in messages
    ]
    assert analyze_main([str(LEGACY), "-o", str(tmp_path / "report")]) == 0
    assert (tmp_path / "report" / "metrics.json").stat().st_size > 0


# ---- crash safety --------------------------------------------------------------------------------

WRITER = r"""
import sys, time
from recording_pkg.run_file.writer import RunWriter
writer = RunWriter(sys.argv[1], chunk_size=1 << 30)
writer.add_topic("/counter", "std_msgs/msg/UInt32")
k = 0
while True:
    writer.write("/counter", b"\x00\x01\x00\x00" + k.to_bytes(4, "little"), k)
    k += 1
    if k % 500 == 0:
        writer.close_chunk()   # as the recorder's chunk_period timer does
        print(k, flush=True)
    if k % 50 == 0:
        time.sleep(0.001)
"""


def test_after_sigkill_every_closed_chunk_reads_with_the_library(spawn, tmp_path):
    path = tmp_path / "killed.mcap"
    process = spawn([sys.executable, "-c", WRITER, path], name="writer")
    assert wait_for(lambda: process.output().count("\n") >= 6, 30), process.output()
    os.killpg(process.popen.pid, signal.SIGKILL)
    process.popen.wait()
    closed = int(process.output().split()[-1])  # chunks closed before the last line printed
    streamed = streamed_counts(path)
    assert len(streamed) >= closed and len(streamed) % 500 == 0
    assert streamed == list(range(len(streamed)))
    run = open_run(path)
    assert not run.complete and "no summary" in run.truncated
    assert [int.from_bytes(d[4:8], "little") for _, _, _, d in iter_messages(run)] == streamed
    fixed = tmp_path / "fixed.mcap"
    result = subprocess.run(
        python_module("recording_pkg.run_file.recovery", str(path), "-o", str(fixed)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert f"wrote {fixed}: {len(streamed)} messages" in result.stdout and "no summary" in result.stderr
    with RosbagsReader(fixed) as bag:
        assert bag.message_count == len(streamed)
    with AnyReader([fixed]) as reader:
        values = [int(reader.deserialize(raw, c.msgtype).data) for c, _, raw in reader.messages()]
    assert values == streamed


# ---- the recover command ---------------------------------------------------------------------------


def test_recover_help_and_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit) as done:
        recover_main(["--help"])
    assert done.value.code == 0 and "complete MCAP file with a summary" in capsys.readouterr().out
    assert recover_main([str(tmp_path / "none.mcap"), "-o", str(tmp_path / "out.mcap")]) == 2
    assert capsys.readouterr().err.strip() == f"recover: {tmp_path / 'none.mcap'}: no such file"
    existing = tmp_path / "out.mcap"
    existing.write_bytes(b"keep")
    assert recover_main([str(LEGACY), "-o", str(existing)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"recover: {existing} exists") and "\n" not in error
    assert existing.read_bytes() == b"keep"
    with pytest.raises(SystemExit) as done:
        recover_main([str(LEGACY)])  # -o is required
    assert done.value.code == 2


# ---- reading through the library: selection and windows -----------------------------------------


def test_topic_selection_and_time_window(tmp_path):
    path = tmp_path / "run.mcap"
    with RunWriter(path, chunk_size=512) as writer:
        for topic in ("/a", "/b"):
            writer.add_topic(topic, "std_msgs/msg/UInt32")
        for k in range(400):
            writer.write("/a" if k % 2 else "/b", counter(k), k * 1000)
    run = open_run(path)
    assert len(run.chunks) > 10
    got = [(c.topic, log) for c, log, _, _ in iter_messages(run, ["/a"], 100_000, 200_000)]
    assert got == [("/a", k * 1000) for k in range(101, 200, 2)]
    columns = load_topics(run, {"/b": ["data"]})["/b"]
    assert list(columns["data"]) == list(range(0, 400, 2))
    # Chunks holding no /b message are not even decompressed (the summary's index says so).
    assert all(set(c.index_offsets) for c in run.chunks)


def test_reading_in_several_processes_gives_what_one_gives(tmp_path, monkeypatch):
    from recording_pkg.run_file.synthetic_run import SyntheticRun, write_synthetic_run

    path = tmp_path / "run.mcap"
    write_synthetic_run(path, SyntheticRun(duration=2.0, rate=500.0), chunk_size=4096)
    run = open_run(path)
    assert len(run.chunks) >= 64  # enough for the parallel reader to take it
    request = {
        "/joint_states": ["position", "effort", "name"],
        "/ship/odom": ["pose.pose.position"],
        "/diagnostics": ["status"],
    }
    from recording_pkg.run_file import columns

    parallel = []
    monkeypatch.setattr(
        columns,
        "_read_in_parallel",
        lambda *a, _read=columns._read_in_parallel: (parallel.append(a[2]), _read(*a)),
    )
    results = []
    for workers in ("1", "3"):
        monkeypatch.setenv("SHIPSIM_READ_WORKERS", workers)
        results.append(load_topics(path, request))
    assert parallel == [3]
    for topic, table in results[0].items():
        for key, values in table.items():
            other = results[1][topic][key]
            assert len(values) == len(other) > 0, (topic, key)
            assert all(
                np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b for a, b in zip(values, other)
            ), (topic, key)


def test_recover_refuses_to_write_onto_the_file_it_reads(tmp_path, capsys):
    copy = tmp_path / "run.mcap"
    copy.write_bytes(LEGACY.read_bytes())
    assert recover_main([str(copy), "-o", str(copy), "--overwrite"]) == 2
    assert "is the file being recovered" in capsys.readouterr().err
    assert copy.read_bytes() == LEGACY.read_bytes()


def test_columns_take_the_same_shapes_when_messages_are_decoded_one_by_one(tmp_path, monkeypatch):
    """Past the layout limit messages are decoded by rosbags: the columns keep the layout
    path's shapes (Time as int ns, numbers as arrays) and values."""
    from recording_pkg.run_file import columns, message_types

    path = tmp_path / "run.mcap"
    expected = []
    with RunWriter(path) as writer:
        writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
        for k in range(60):
            names = [f"j{i}" * (1 + (k + i) % 4) for i in range(3)]  # many shapes of one length class
            message = {
                "header": {"stamp": {"sec": k, "nanosec": 7 * k}, "frame_id": "deck" * (1 + k % 3)},
                "name": names,
                "position": [0.5 * k, -1.0, 2.0],
                "effort": [float(k)] * 3,
            }
            writer.write(
                "/joint_states",
                message_types.serialize(message_types.build("sensor_msgs/msg/JointState", message)),
                k,
            )
            expected.append(message)
    request = {"/joint_states": ["header.stamp", "position", "name", "header.frame_id"]}
    fast = load_topics(path, request)["/joint_states"]
    monkeypatch.setattr(columns, "_MAX_LAYOUTS", 1)
    decoded = load_topics(path, request)["/joint_states"]
    for result in (fast, decoded):
        assert result["header.stamp"].dtype == np.int64 and result["position"].shape == (60, 3)
        assert list(result["header.stamp"]) == [k * 1_000_000_000 + 7 * k for k in range(60)]
        assert np.array_equal(result["position"], np.array([m["position"] for m in expected]))
        assert [list(n) for n in result["name"]] == [m["name"] for m in expected]
        assert list(result["header.frame_id"]) == [m["header"]["frame_id"] for m in expected]

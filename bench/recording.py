"""Recording benchmarks: write throughput (writer alone and through the recorder node),
drops when recording the demo's topics at a 1 kHz control rate, and the analysis time of
a 120 s, 1 kHz run. `run()` returns rows {name, value, unit, target, note}.

The writer row also times, in the same run, the hand-written MCAP writer the project
had before it moved onto the mcap library (taken from the git history when the clone
has it), so the cost of the library is a ratio measured on one machine at one time.

Publishers and the recorder run as separate processes on a DDS domain of their own,
on loopback; every process started here is killed (by its process group) at the end.
"""

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = [str(ROOT / p) for p in ("shipsim_common", "recording_pkg")]
sys.path[:0] = [p for p in SOURCES if p not in sys.path]

from mcap.reader import make_reader  # noqa: E402

from recording_pkg.run_file.reader import open_run  # noqa: E402
from recording_pkg.run_file.synthetic_run import SyntheticRun, write_synthetic_run  # noqa: E402
from recording_pkg.run_file.columns import load_topics  # noqa: E402

# A publisher process: `topics` is [(name, module, class, rate_hz)], the QoS reliable with a
# deep history so that the publisher side never discards; prints what it sent per topic.
PUBLISHER = r"""
import sys, time, json, importlib, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy
spec = json.loads(sys.argv[1]); duration = float(sys.argv[2]); burst = sys.argv[3] == "burst"
rclpy.init()
node = rclpy.create_node("bench_publisher")
qos = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
streams = []
for name, module, cls, rate in spec:
    message_type = getattr(importlib.import_module(module), cls)
    streams.append((name, node.create_publisher(message_type, name, qos), message_type(), rate))
deadline = time.monotonic() + 20
while time.monotonic() < deadline and not all(p.get_subscription_count() for _, p, _, _ in streams):
    time.sleep(0.05)
time.sleep(1.0)
sent = {name: 0 for name, _, _, _ in streams}
start = time.monotonic(); base = min(r for *_, r in streams); k = 0
while time.monotonic() - start < duration:
    for name, publisher, message, rate in streams:
        for _ in range(int(round(rate / base))):
            if hasattr(message, "header"):
                message.header.stamp.sec, message.header.stamp.nanosec = divmod(sent[name] * 1000, 10**9)
            publisher.publish(message)
            sent[name] += 1
    k += 1
    if not burst:
        delay = start + k / base - time.monotonic()
        if delay > 0:
            time.sleep(delay)
elapsed = time.monotonic() - start
time.sleep(1.5)
print(json.dumps({"sent": sent, "elapsed": elapsed}), flush=True)
"""

DEMO_TOPICS = [
    ("/clock", "rosgraph_msgs.msg", "Clock", 1000.0),
    ("/joint_states", "sensor_msgs.msg", "JointState", 1000.0),
    ("/arm/tip_pose", "geometry_msgs.msg", "PoseStamped", 1000.0),
    ("/arm/tip_pose_world", "geometry_msgs.msg", "PoseStamped", 1000.0),
    ("/controllers/pd/joint_torque", "sensor_msgs.msg", "JointState", 1000.0),
    ("/controllers/rlc/joint_torque", "sensor_msgs.msg", "JointState", 1000.0),
    ("/ship/odom", "nav_msgs.msg", "Odometry", 2000.0),
    ("/ship/accel", "geometry_msgs.msg", "AccelStamped", 2000.0),
    ("/ship/imu", "sensor_msgs.msg", "Imu", 1000.0),
]


def _environment():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        SOURCES + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    env["ROS_DOMAIN_ID"] = str(201 + os.getpid() % 29)  # clear of the test domains (1-200)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    return env


def _start(argv, env):
    return subprocess.Popen(
        argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True
    )


def _stop(process, sig=signal.SIGINT, timeout=30):
    if process.poll() is None:
        os.killpg(process.pid, sig)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    return process.stdout.read()


# The last commit with the hand-written writer (recording_pkg/run_writer.py, before the mcap library).
HAND_WRITTEN_WRITER_COMMIT = "d3f9a3b"
WRITER_LOOP = r"""
import os, sys, time
try:
    from recording_pkg.run_file.writer import RunWriter
except ImportError:   # the hand-written writer's tree
    from recording_pkg.run_writer import RunWriter
messages = [os.urandom(120) for _ in range(1000)]
count, best = int(sys.argv[2]), 0.0
for _ in range(3):
    start = time.perf_counter()
    with RunWriter(sys.argv[1], overwrite=True) as writer:
        writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
        for k in range(count):
            writer.write("/joint_states", messages[k % 1000], k * 1000, k * 1000)
    best = max(best, count / (time.perf_counter() - start))
print(best)
"""


def writer_throughput(folder, sources=None, count=200_000):
    """Messages per second into RunWriter (zstd chunks of 1 MiB), JointState-sized messages
    of random bytes (incompressible: the slow case for the compressor); best of 3, in a
    new process whose recording_pkg comes from `sources` (default: this tree)."""
    env = _environment()
    if sources:
        env["PYTHONPATH"] = os.pathsep.join(
            [os.path.join(sources, p) for p in ("shipsim_common", "recording_pkg")]
        )
    result = subprocess.run(
        [sys.executable, "-c", WRITER_LOOP, os.path.join(folder, "writer.mcap"), str(count)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(result.stdout.split()[-1])


def hand_written_sources(folder):
    """The tree of HAND_WRITTEN_WRITER_COMMIT's packages in `folder`, or None without that history."""
    target = os.path.join(folder, "hand_written")
    try:
        archive = subprocess.run(
            [
                "git",
                "-C",
                str(ROOT),
                "archive",
                HAND_WRITTEN_WRITER_COMMIT,
                "shipsim_common",
                "recording_pkg",
            ],
            capture_output=True,
            check=True,
        ).stdout
        os.makedirs(target)
        subprocess.run(["tar", "-x", "-C", target], input=archive, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return target


def record_publishers(folder, name, topics, duration, burst):
    """Publish `topics` from another process while the recorder records; (sent, recorded, rate)."""
    import json

    env = _environment()
    path = os.path.join(folder, f"{name}.mcap")
    recorder = _start(
        [
            sys.executable,
            "-m",
            "recording_pkg.recorder.recorder_node",
            "-o",
            path,
            "--overwrite",
            "--no-tf",
            "--queue-depth",
            "20000",
            "--topics",
            *[t[0] for t in topics],
        ],
        env,
    )
    try:
        time.sleep(1.5)
        publisher = _start(
            [
                sys.executable,
                "-c",
                PUBLISHER,
                json.dumps(topics),
                str(duration),
                "burst" if burst else "paced",
            ],
            env,
        )
        output, _ = publisher.communicate(timeout=duration + 60)
        report = json.loads(output.strip().splitlines()[-1])
    finally:
        if "publisher" in locals() and publisher.poll() is None:
            _stop(publisher, signal.SIGKILL)
        log = _stop(recorder)
    run = open_run(path)
    recorded = {t: len(v["log_time"]) for t, v in load_topics(run, {t[0]: [] for t in topics}).items()}
    # Log time is wall time here (no use_sim_time): the span the recorder took to take them in.
    times = sorted(t for v in load_topics(run, {t[0]: [] for t in topics}).values() for t in v["log_time"])
    span = (times[-1] - times[0]) / 1e9 if len(times) > 1 else float("nan")
    return report["sent"], recorded, sum(recorded.values()) / span, log


def analysis_time(folder, sources=None):
    """(wall time of `analyze`, messages in the file): a new process, imports included, on a
    synthetic 120 s, 1 kHz run, with the recording_pkg of `sources` (default: this tree)."""
    path = os.path.join(folder, "run120.mcap")
    if not os.path.exists(path):
        write_synthetic_run(path, SyntheticRun(duration=120.0, rate=1000.0))
    env = _environment()
    if sources:
        env["PYTHONPATH"] = os.pathsep.join(
            [os.path.join(sources, p) for p in ("shipsim_common", "recording_pkg")]
        )
    start = time.perf_counter()
    module = "recording_pkg.analyze_command" if sources else "recording_pkg.analysis.command"
    subprocess.run(
        [
            sys.executable,
            "-m",
            module,
            path,
            "-o",
            os.path.join(folder, "report-old" if sources else "report"),
        ],
        env=env,
        check=True,
        capture_output=True,
    )
    seconds = time.perf_counter() - start
    with open(path, "rb") as handle:
        messages = make_reader(handle).get_summary().statistics.message_count
    return seconds, messages


def deck_cdr_against_rosbags():
    """Per /ship/odom + /ship/accel pair: ship_motion_pkg.deck_cdr's fixed-layout bytes
    against rosbags' typestore serialising and reading the same messages (the cost the
    graph's hot path would pay without it)."""
    from ship_motion_pkg.deck_cdr import cdr_fields, odom_accel_cdr
    from ship_motion_pkg.deck_messages import fields_to_messages

    from bench._timing import best_per_call
    from recording_pkg.run_file.message_types import STORE, deserialize, from_rclpy

    row = [0.1 * k for k in range(19)]
    odom, accel = (from_rclpy(m) for m in fields_to_messages(0, row))
    ours = best_per_call(lambda k: cdr_fields(*odom_accel_cdr(k, row)), 2000)

    def through_rosbags(k):
        odom.header.stamp.nanosec = accel.header.stamp.nanosec = k
        data = (
            STORE.serialize_cdr(odom, "nav_msgs/msg/Odometry"),
            STORE.serialize_cdr(accel, "geometry_msgs/msg/AccelStamped"),
        )
        deserialize(data[0], "nav_msgs/msg/Odometry"), deserialize(data[1], "geometry_msgs/msg/AccelStamped")

    theirs = best_per_call(through_rosbags, 2000)
    return {
        "name": "recording: deck_cdr pair encode+decode vs rosbags",
        "value": round(theirs / ours, 1),
        "unit": "x",
        "target": "> 1 (keeps deck_cdr)",
        "note": f"deck_cdr {ours * 1e6:.1f} us, rosbags {theirs * 1e6:.1f} us "
        "per odom+accel pair written and read back",
    }


def run():
    rows = [deck_cdr_against_rosbags()]
    with tempfile.TemporaryDirectory(prefix="bench-recording-") as folder:
        library = writer_throughput(folder)
        old_sources = hand_written_sources(folder)
        hand_written = writer_throughput(folder, old_sources) if old_sources else None
        rows.append(
            {
                "name": "recording: RunWriter sustained write (mcap library)",
                "value": round(library),
                "unit": "msg/s",
                "target": ">= 100000",
                "note": "120 random bytes each, zstd 1 MiB chunks, best of 3; "
                + (
                    f"hand-written writer of {HAND_WRITTEN_WRITER_COMMIT} in this run: {hand_written:.0f} msg/s, "
                    f"ratio library / hand-written {library / hand_written:.2f}"
                    if hand_written
                    else f"no git history of {HAND_WRITTEN_WRITER_COMMIT} to time the hand-written writer"
                ),
            }
        )
        topics = [(f"/bench/t{i}", "sensor_msgs.msg", "JointState", 1000.0) for i in range(4)]
        sent, recorded, rate, _ = record_publishers(folder, "burst", topics, 5.0, burst=True)
        rows.append(
            {
                "name": "recording: recorder node sustained write",
                "value": round(rate),
                "unit": "msg/s",
                "target": ">= 20000",
                "note": f"4 topics published as fast as one Python process can; "
                f"{sum(sent.values())} sent, {sum(recorded.values())} recorded; 2 cores shared with the publisher",
            }
        )
        sent, recorded, _, _ = record_publishers(folder, "demo", DEMO_TOPICS, 10.0, burst=False)
        drops = {t: sent[t] - recorded.get(t, 0) for t in sent}
        rows.append(
            {
                "name": "recording: drops, demo topics at 1 kHz control rate",
                "value": sum(drops.values()),
                "unit": "messages",
                "target": "0",
                "note": f"{sum(sent.values())} published in 10 s; dropped per topic: "
                + (", ".join(f"{t} {d}" for t, d in drops.items() if d) or "none"),
            }
        )
        seconds, messages = analysis_time(folder)
        try:
            old = analysis_time(folder, old_sources)[0] if old_sources else None
        except subprocess.CalledProcessError:
            old = None
        rows.append(
            {
                "name": "recording: analyze a 120 s, 1 kHz run",
                "value": round(seconds, 2),
                "unit": "s",
                "target": "< 10",
                "note": f"{messages} messages; metrics.json, report.md, figures, "
                "new process (imports included); "
                + (
                    f"the hand-written reader of {HAND_WRITTEN_WRITER_COMMIT} in this run: {old:.2f} s, "
                    f"ratio {seconds / old:.2f}"
                    if old
                    else "no git history to time the hand-written reader"
                ),
            }
        )
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)

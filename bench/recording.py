"""Recording benchmarks: write throughput (writer alone and through the recorder node),
drops when recording the demo's topics at a 1 kHz control rate, and the analysis time of
a 120 s, 1 kHz run. `run()` returns rows {name, value, unit, target, note}.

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

from recording_pkg.run_reader import open_run  # noqa: E402
from recording_pkg.run_writer import RunWriter  # noqa: E402
from recording_pkg.synthetic_run import SyntheticRun, write_synthetic_run  # noqa: E402
from recording_pkg.topic_arrays import load_topics  # noqa: E402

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


def writer_throughput(folder, count=200_000):
    """Messages per second into RunWriter (zstd chunks of 1 MiB), JointState-sized messages
    of random bytes (incompressible: the slow case for the compressor)."""
    messages = [os.urandom(120) for _ in range(1000)]
    path = os.path.join(folder, "writer.mcap")
    start = time.perf_counter()
    with RunWriter(path, overwrite=True) as writer:
        writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
        for k in range(count):
            writer.write("/joint_states", messages[k % 1000], k * 1000, k * 1000)
    return count / (time.perf_counter() - start)


def record_publishers(folder, name, topics, duration, burst):
    """Publish `topics` from another process while the recorder records; (sent, recorded, rate)."""
    import json

    env = _environment()
    path = os.path.join(folder, f"{name}.mcap")
    recorder = _start(
        [
            sys.executable,
            "-m",
            "recording_pkg.recorder_node",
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


def analysis_time(folder):
    """Wall time of `analyze` (a new process, imports included) on a synthetic 120 s, 1 kHz run."""
    path = os.path.join(folder, "run120.mcap")
    counts = write_synthetic_run(path, SyntheticRun(duration=120.0, rate=1000.0))
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "recording_pkg.analyze_command", path, "-o", os.path.join(folder, "report")],
        env=_environment(),
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - start, sum(counts.values())


def run():
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-recording-") as folder:
        rows.append(
            {
                "name": "recording: RunWriter sustained write",
                "value": round(writer_throughput(folder)),
                "unit": "msg/s",
                "target": ">= 20000",
                "note": "120 random bytes each, zstd 1 MiB chunks",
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
        rows.append(
            {
                "name": "recording: analyze a 120 s, 1 kHz run",
                "value": round(seconds, 2),
                "unit": "s",
                "target": "< 5",
                "note": f"{messages} messages; metrics.json, report.md, 3 figures, "
                "new process (imports included)",
            }
        )
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)

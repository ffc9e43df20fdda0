"""The real-time graph measured from outside: the bringup in the foreground, a probe node.

Shared by bench/realtime.py (`make bench`) and bench/soak.py (`make soak`). The probe
takes the wall time at which each /clock, /joint_states and controller command arrives;
the simulator steps on a wall timer every dt, so against that schedule:

- lateness of step k: (w_k - w_0) - k·dt, less its smallest value (the delivery delay
  common to all), in ms: p50, p99, max;
- owed steps: the periods the simulator is behind the wall clock at the end of the
  window, round((w_end - w_0)/dt) - (k_end - k_0) (its catch-up makes up short delays,
  so this grows only when the graph cannot keep up);
- the simulator's own schedule counters over the window, from its /diagnostics (once a
  second): missed deadlines (steps that ended after their period), skipped periods
  (beyond the catch-up) and catch-up steps (arm_dynamics_pkg.real_time_schedule);
- answer latency: the arrival of the active controller's command for a state minus the
  arrival of that state (what the controller adds, as a subscriber sees it).
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SCHEDULE_COUNTERS = ("missed_deadlines", "skipped_periods", "catch_up_steps")


def bringup_argv(rate, controllers, record, log_dir, scenario="calm", duration=None, extra=()):
    """argv of the bringup in real-time mode at `rate` steps per wall second: `scenario`
    with dt = 1/rate for every node and sea_state sampling at 2/dt (written to log_dir)."""
    from bringup_scripts.scenario import write_scenario_with

    dt = 1.0 / rate
    log_dir = Path(log_dir)
    scenario_file = write_scenario_with(
        scenario,
        {"/**": {"dt": dt}, "sea_state": {"publish_rate": 2.0 * rate}},
        log_dir.parent / f"{log_dir.name}-scenario.yaml",
    )
    argv = [
        sys.executable,
        "-m",
        "bringup_scripts.bringup_command",
        str(scenario_file),
        "--real-time",
        "--controllers",
        *controllers,
        "--log-dir",
        str(log_dir),
        "--status-period",
        "10",
        *extra,
    ]
    if record is not None:
        argv += ["--record", str(record)]
    if duration is not None:
        argv += ["--duration", str(duration)]
    return argv


class TimingProbe:
    """A node in this process, spun in a thread: arrival times, and a controller selector."""

    def __init__(self, controllers):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from shipsim_common import qos
        from std_msgs.msg import String

        self.rclpy = rclpy
        self.String = String
        from rclpy.signals import SignalHandlerOptions

        self.context = rclpy.Context()
        # Python's own Ctrl-C (KeyboardInterrupt): the command stops the bringup it started.
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("timing_probe", context=self.context)
        self.lock = threading.Lock()
        self.clocks = []  # (wall, sim ns)
        self.states = {}  # stamp ns -> wall
        self.commands = {name: {} for name in controllers}  # name -> {stamp ns: wall}
        self.watchdog_events = 0
        self.schedule = {}  # the simulator's real-time counters, newest /diagnostics
        self.active = None
        self.node.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.node.create_subscription(JointState, "/joint_states", self._on_state, qos.STATE)
        for name in controllers:
            self.node.create_subscription(
                JointState,
                f"/controllers/{name}/joint_torque",
                lambda m, name=name: self._on_command(name, m),
                qos.STATE,
            )
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, qos.STATE)
        self.node.create_subscription(String, "/arm/active_controller_state", self._on_active, qos.LATCHED)
        self.selector = self.node.create_publisher(String, "/arm/active_controller", qos.LATCHED)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.1)
            except Exception:
                if self.context.ok():
                    raise

    @staticmethod
    def _ns(stamp):
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    def _on_clock(self, message):
        now = time.monotonic()
        with self.lock:
            self.clocks.append((now, self._ns(message.clock)))

    def _on_state(self, message):
        now = time.monotonic()
        with self.lock:
            self.states.setdefault(self._ns(message.header.stamp), now)

    def _on_command(self, name, message):
        now = time.monotonic()
        with self.lock:
            self.commands[name].setdefault(self._ns(message.header.stamp), now)

    def _on_diagnostics(self, message):
        for status in message.status:
            if status.name == "simulator":
                for kv in status.values:
                    if kv.key == "watchdog_events":
                        self.watchdog_events = max(self.watchdog_events, int(kv.value))
                    elif kv.key in SCHEDULE_COUNTERS:
                        with self.lock:
                            self.schedule[kv.key] = int(kv.value)

    def _on_active(self, message):
        self.active = message.data

    def select(self, name):
        self.selector.publish(self.String(data=name))

    def sim_time(self):
        with self.lock:
            return self.clocks[-1][1] * 1e-9 if self.clocks else None

    def mark(self):
        """A point in the record to measure from (`stats(since=...)`)."""
        with self.lock:
            return len(self.clocks), dict(self.schedule)

    def stats(self, dt, since=(0, {}), active=None):
        """The figures of the module doc over the /clock messages from the mark `since` on."""
        index, schedule_at_start = since
        with self.lock:
            clocks = np.array(self.clocks[index:], dtype=float)
            states = dict(self.states)
            commands = {name: dict(c) for name, c in self.commands.items()}
            schedule = {
                key: self.schedule[key] - schedule_at_start.get(key, 0) if key in self.schedule else None
                for key in SCHEDULE_COUNTERS
            }
        if len(clocks) < 3:
            return {"steps": 0}
        wall, sim = clocks[:, 0], clocks[:, 1] * 1e-9
        steps = np.rint((sim - sim[0]) / dt)
        lateness = (wall - wall[0]) - steps * dt
        lateness -= lateness.min()
        owed = int(round((wall[-1] - wall[0]) / dt - steps[-1]))
        latencies = []
        for name, answered in commands.items():
            if active is not None and name != active:
                continue
            for stamp, arrival in answered.items():
                if stamp in states and sim[0] <= stamp * 1e-9 <= sim[-1]:
                    latencies.append(arrival - states[stamp])
        latencies = np.array(latencies) * 1e3
        return {
            "steps": int(steps[-1]),
            "wall_s": float(wall[-1] - wall[0]),
            "real_time_factor": float((sim[-1] - sim[0]) / max(wall[-1] - wall[0], 1e-9)),
            "lateness_ms_p50": float(np.percentile(lateness, 50) * 1e3),
            "lateness_ms_p99": float(np.percentile(lateness, 99) * 1e3),
            "lateness_ms_max": float(lateness.max() * 1e3),
            "owed_steps": max(owed, 0),
            **schedule,
            "answer_latency_ms_p50": float(np.percentile(latencies, 50)) if len(latencies) else float("nan"),
            "answer_latency_ms_p99": float(np.percentile(latencies, 99)) if len(latencies) else float("nan"),
            "watchdog_events": self.watchdog_events,
        }

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


def node_processes(bringup_pid):
    """{node name: pid} of the bringup's children (each node's process: its --ros-args name)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            parent = int(stat.rsplit(")", 1)[1].split()[1])
            if parent != bringup_pid:
                continue
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue
        names = [a.decode()[len("__node:=") :] for a in argv if a.startswith(b"__node:=")]
        if names:
            found[names[0]] = int(entry.name)
    return found


def resident_mb(pid):
    """VmRSS of `pid` in MB, or None when it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def start_bringup(argv, log_path):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONPATH"] = os.pathsep.join(
        [
            str(ROOT / p)
            for p in (
                "shipsim_common",
                "ship_motion_pkg",
                "arm_dynamics_pkg",
                "controllers_pkg",
                "recording_pkg",
                "bringup_scripts",
            )
        ]
        + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    log = open(log_path, "wb")
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)


def wait_running(probe, bringup, timeout=180.0):
    """True once /clock has advanced (the graph is up and resumed)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and bringup.poll() is None:
        t = probe.sim_time()
        if t is not None and t > 0.2:
            return True
        time.sleep(0.2)
    return False


def stop_bringup(bringup, timeout=120.0):
    """Ctrl-C the bringup (it stops the nodes in order, the recorder last); its status."""
    if bringup.poll() is None:
        os.kill(bringup.pid, signal.SIGINT)
        try:
            return bringup.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(bringup.pid, signal.SIGKILL)
    return bringup.wait()

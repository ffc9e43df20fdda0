"""The bringup's node graph started node by node, so a test can kill and restart any node.

The plan and the merged params file are the bringup's own (bringup_command.make_plan,
write_params); the processes start through lib/<pkg>/<exe> as `ros2 run` starts them
(graph_bringup.GraphProcesses). A probe node in the test process follows /clock, every
/diagnostics status and the tip pose in `deck`, and calls the simulator's services.
"""

import re
import signal
import subprocess
import threading
import time

import rclpy
from bringup_scripts.bringup_command import _recorder, build_parser, make_plan, write_params
from bringup_scripts.resume_readiness import ResumeReadiness
from bringup_scripts.graph_bringup import GraphProcesses, wait_until_unchanged
from conftest import wait_for
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from shipsim_common import qos
from std_srvs.srv import Trigger

# What a clean stop never prints: the executor's report of a raising callback, a Python
# traceback, rclpy's complaint about publishing after shutdown.
UNCLEAN = re.compile(r"Traceback|\[FATAL\]|context is invalid|Error occurred at")


class Probe:
    """A node of the test process, spun in a thread of its own."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("fault_probe", context=self.context)
        self.lock = threading.Lock()
        self.clock = None
        self.clocks = []  # (wall, sim s)
        self.statuses = []  # (wall, status name, level, message, {key: value})
        self.tips = []  # (stamp s, (x, y, z)) in `deck`
        self.node.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, qos.STATE)
        self.node.create_subscription(PoseStamped, "/arm/tip_pose", self._on_tip, qos.STATE)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.1)
            except Exception:  # the context shut down under it at close()
                if self.context.ok():
                    raise

    def _on_clock(self, message):
        t = message.clock.sec + message.clock.nanosec * 1e-9
        with self.lock:
            self.clock = t
            self.clocks.append((time.monotonic(), t))

    def _on_diagnostics(self, message):
        now = time.monotonic()
        with self.lock:
            for status in message.status:
                values = {kv.key: kv.value for kv in status.values}
                level = status.level if isinstance(status.level, int) else ord(status.level)  # a byte
                self.statuses.append((now, status.name, level, status.message, values))

    def _on_tip(self, message):
        p = message.pose.position
        with self.lock:
            self.tips.append(
                (message.header.stamp.sec + message.header.stamp.nanosec * 1e-9, (p.x, p.y, p.z))
            )

    def simulator_statuses(self, since=0.0):
        with self.lock:
            return [s for s in self.statuses if s[1] == "simulator" and s[0] >= since]

    def wait_clock(self, seconds, timeout):
        return wait_for(lambda: self.clock is not None and self.clock >= seconds, timeout, interval=0.1)

    def trigger(self, service, timeout=20.0):
        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                return f"service {service} not available"
            future = client.call_async(Trigger.Request())
            wait_for(future.done, timeout)
            result = future.result() if future.done() else None
            return "" if result is not None and result.success else f"{service}: no success"
        finally:
            self.node.destroy_client(client)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


class FaultGraph:
    """The graph of `bringup SCENARIO --controllers ... [--record] [--real-time] [--set ...]`,
    each node a process the test can kill (`kill`) and start again (`start`)."""

    def __init__(self, folder, scenario="calm", controllers=("pd",), record=True, real_time=False, sets=()):
        argv = [scenario, "--controllers", *controllers]
        self.recording = folder / "run.mcap" if record else None
        if record:
            argv += ["--record", str(self.recording)]
        if real_time:
            argv.append("--real-time")
        for setting in sets:
            argv += ["--set", setting]
        self.plan = make_plan(build_parser().parse_args(argv))
        self.folder = folder
        self.params = write_params(self.plan, folder / "params.yaml", start_paused=True)
        # A node started again after a fault joins a run under way: nobody resumes it.
        self.running_params = write_params(self.plan, folder / "params_running.yaml", start_paused=False)
        self.generations = []  # one GraphProcesses (a log folder) per start of a node
        self.current = {}  # node name -> its live NodeProcess
        self.probe = Probe()

    def start(self, name, running=False):
        """Start node `name` (again): its log is logs-<n>/<name>.log, n counting starts."""
        spec = self.plan.node(name)
        processes = GraphProcesses(self.folder / f"logs-{len(self.generations)}")
        self.generations.append(processes)
        self.current[name] = processes.start(
            spec.package,
            spec.executable,
            spec.name,
            self.running_params if running else self.params,
            arguments=spec.arguments,
        )
        return self.current[name]

    def up(self, timeout=120.0):
        """Every node, the recorder first; the simulator resumed once all subscribe."""
        for spec in self.plan.nodes:
            self.start(spec.name)
            if spec.name == "recorder":
                assert wait_for(lambda: "recorder" in self.node_names() or self.dead(), timeout), self.logs()
        readiness = ResumeReadiness(self.probe.node, self.plan.controllers, _recorder(self.plan))
        ready = wait_for(lambda: readiness.ready() or self.dead(), timeout, 0.2)
        readiness.close()
        assert ready, readiness.why_not
        assert not self.dead(), self.logs()
        failure = self.probe.trigger("/simulator/resume")
        assert not failure, failure + self.logs()

    def node_names(self):
        return {n for n, _ in self.probe.node.get_node_names_and_namespaces()}

    def dead(self):
        return [name for name, proc in self.current.items() if proc.popen.poll() is not None]

    def kill(self, name, sig=signal.SIGKILL):
        proc = self.current[name]
        _signal(proc.popen, sig)
        return proc.popen.wait(timeout=30)

    def stop(self, order, grace=20.0):
        """SIGINT the live nodes one by one in `order` (each waited for; the recorder once its
        file stopped growing); {name: exit status}."""
        statuses = {}
        for name in order:
            proc = self.current.get(name)
            if proc is None or proc.popen.poll() is not None:
                continue
            if name == "recorder" and self.recording is not None:
                wait_until_unchanged(self.recording)
            _signal(proc.popen, signal.SIGINT)
            try:
                statuses[name] = proc.popen.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                _signal(proc.popen, signal.SIGKILL)
                statuses[name] = f"did not stop in {grace} s: killed ({proc.popen.wait()})"
        return statuses

    def log(self, name, generation=None):
        """The log of node `name`'s latest start (or of the start given)."""
        procs = [n for g in self.generations for n in g.nodes if n.name == name]
        proc = procs[-1] if generation is None else procs[generation]
        return proc.log_path.read_text(errors="replace")

    def logs(self):
        return "\n".join(
            f"--- {n.name} ({n.log_path.parent.name}) ---\n" + n.log_path.read_text(errors="replace")[-1500:]
            for g in self.generations
            for n in g.nodes
        )

    def unclean_logs(self):
        """{log: the first unclean line} of every start of every node."""
        found = {}
        for g in self.generations:
            for n in g.nodes:
                for line in n.log_path.read_text(errors="replace").splitlines():
                    if UNCLEAN.search(line):
                        found[f"{n.log_path.parent.name}/{n.name}"] = line
                        break
        return found

    def close(self):
        for g in self.generations:
            for n in g.nodes:
                _signal(n.popen, signal.SIGKILL)
                n.popen.wait()
        self.probe.close()


def _signal(popen, sig):
    import os

    if popen.poll() is None:
        try:
            os.killpg(popen.pid, sig)
        except ProcessLookupError:
            pass


def log_line_times(text, pattern):
    """Wall times (s since the epoch) of the rcutils log lines of `text` matching `pattern`."""
    return [
        float(m.group(1))
        for m in re.finditer(r"^\[\w+\] \[(\d+\.\d+)\] \[[^\]]*\]: (.*)$", text, re.M)
        if re.search(pattern, m.group(2))
    ]

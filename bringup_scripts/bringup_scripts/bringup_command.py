"""`bringup SCENARIO`: the whole node graph from one command, in the foreground or in tmux.

Foreground (the default): every node is its own process and process group, started
through lib/<pkg>/<exe> as `ros2 run` starts it, with `--params-file` a params file
merged from the scenario and the options; each line a node prints is echoed prefixed
with its name (as `ros2 launch` prints) and written to its own log file under
runs/bringup/<time>/; a status line every few seconds gives the sim time, the real-time
factor, the active controller and the watchdog events (from the simulator's
/diagnostics). Ctrl-C or SIGTERM stops the simulator first (no new state, so no watchdog
fires while the others stop), then the controllers and sea_state, and the recorder last,
once its file has stopped growing (it finalises the file on SIGINT); then exits 0.

`--tmux` opens a tmux session with one window per node, each running the command a user
would type (`ros2 run ...` where `ros2` is on PATH, else `shipsim-run ...`), and a
control window with the swap, setpoint, wrench and pause commands typed out;
`--tmux-stop` ends it in the same order.

Bad input (an unknown scenario, controller or parameter, a recording that exists, no
tmux for --tmux, a `ros2` on PATH that is not Jazzy) is one line and exit status 2,
before anything starts.
"""

import argparse
import difflib
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from shipsim_common.argument_types import positive_number
from bringup_scripts.graph_bringup import wait_until_unchanged
from bringup_scripts.run_command import ament_environment, find_executable
from bringup_scripts.scenario import load_scenario, scenario_path, write_scenario_with

USAGE_ERROR = 2
STATUS_PERIOD = 5.0  # [s] wall between status lines
TMUX_SESSION = "shipsim"
JAZZY_ROS2CLI = "0.32."  # ros2cli's version series on the jazzy branch
# The nodes of the graph besides the controllers: (package, executable, node name).
SEA_STATE = ("ship_motion_pkg", "sea_state", "sea_state")
SIMULATOR = ("arm_dynamics_pkg", "simulator", "simulator")
RECORDER = ("recording_pkg", "recorder", "recorder")


class UsageError(Exception):
    """Bad input: one line, exit status 2, nothing started."""


def controller_names():
    from controllers_pkg.laws import CONTROLLER_NAMES

    return tuple(CONTROLLER_NAMES)


# --- the plan: what runs, with which parameters --------------------------------------------


@dataclass
class NodeSpec:
    package: str
    executable: str
    name: str
    arguments: list = field(default_factory=list)  # before --ros-args (the recorder's --output)

    def argv(self, params_file):
        return [
            *self.arguments,
            "--ros-args",
            "-r",
            f"__node:={self.name}",
            "--params-file",
            str(params_file),
        ]


@dataclass
class Plan:
    scenario: Path
    controllers: list
    active: str
    record: Path = None
    nodes: list = field(default_factory=list)  # start order: recorder, sea_state, controllers, simulator
    changes: dict = field(default_factory=dict)  # {section: {parameter: value}} over the scenario

    def node(self, name):
        return next((n for n in self.nodes if n.name == name), None)


def parse_setting(text):
    """'NODE.PARAM=VALUE' -> (node, param, value); VALUE read as YAML (3, 0.5, true, [1, 2], pd)."""
    left, equals, value = text.partition("=")
    node, dot, param = left.partition(".")
    if not (equals and dot and node and param):
        raise UsageError(
            f"--set {text!r}: expected NODE.PARAM=VALUE, e.g. sea_state.significant_wave_height=3.0"
        )
    try:
        parsed = yaml.safe_load(value) if value.strip() else ""
    except yaml.YAMLError:
        parsed = value
    return node.strip(), param.strip(), parsed


def _parameter_table(node, controllers):
    """The ParameterSpec table of `node`, or None for a node without one here (it checks itself)."""
    if node == "sea_state":
        from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

        return SEA_STATE_PARAMETERS
    if node == "simulator":
        from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS

        return SIMULATOR_PARAMETERS
    if node == "recorder":
        from recording_pkg.recorder.settings import RECORDER_PARAMETERS

        return RECORDER_PARAMETERS
    if node in controllers:
        from controllers_pkg.controller_core import controller_parameters

        return controller_parameters(node)
    return None


def check_setting(node, param, value, controllers):
    """UsageError unless `param` is a parameter of `node` and `value` is allowed for it."""
    table = _parameter_table(node, controllers)
    if table is None or param == "use_sim_time":
        return
    from shipsim_common.parameter_spec import ParameterError, resolve

    names = [spec.name for spec in table]
    if param not in names:
        near = difflib.get_close_matches(param, names, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        raise UsageError(f"--set {node}.{param}: {node} has no parameter {param!r}{hint}")
    try:
        resolve([spec for spec in table if spec.name == param], {param: value})
    except (ParameterError, ValueError, TypeError) as error:
        raise UsageError(f"--set {node}.{param}={value!r}: {error}") from None


def make_plan(args):
    """The Plan of the command line; UsageError for bad input."""
    from shipsim_common.node_main import ConfigurationError

    try:
        path = scenario_path(args.scenario)
        scenario = load_scenario(path)
    except ConfigurationError as error:
        raise UsageError(str(error)) from None
    known = controller_names()
    simulator_section = scenario.get("simulator", {})
    controllers = list(
        dict.fromkeys(args.controllers or [args.active or simulator_section.get("active_controller", "pd")])
    )
    unknown = [name for name in controllers if name not in known]
    if unknown:
        raise UsageError(f"unknown controller {unknown[0]!r}; known: {', '.join(known)}")
    active = args.active or (
        simulator_section.get("active_controller")
        if simulator_section.get("active_controller") in controllers
        else controllers[0]
    )
    if active not in known:
        raise UsageError(f"unknown controller {active!r} for --active; known: {', '.join(known)}")
    if active not in controllers:
        raise UsageError(f"--active {active} is not among --controllers {' '.join(controllers)}")
    record = None
    if args.record:
        record = Path(args.record)
        if record.exists():
            raise UsageError(f"recording {record} exists: choose another name or remove it")
        if record.parent != Path("") and not record.parent.is_dir():
            raise UsageError(f"recording {record}: folder {record.parent} does not exist")
    plan = Plan(path, controllers, active, record)
    simulator = {"active_controller": active, "start_paused": True}
    if args.real_time:
        simulator["mode"] = "real_time"
    if args.duration is not None:
        simulator["duration"] = args.duration
    plan.changes = {"simulator": simulator}
    try:
        from bringup_scripts.scenario import check_scenario

        check_scenario(
            scenario,
            {node: _parameter_table(node, known) for node in ("sea_state", "simulator", "recorder", *known)},
            path,
        )
    except ConfigurationError as error:
        raise UsageError(str(error)) from None
    nodes = {"sea_state", "simulator", "recorder", *controllers}
    for text in args.set or []:
        node, param, value = parse_setting(text)
        if node not in nodes:
            raise UsageError(
                f"--set {text}: no node {node!r} in this graph (nodes: {', '.join(sorted(nodes))})"
            )
        check_setting(node, param, value, controllers)
        plan.changes.setdefault(node, {})[param] = value
    if record is not None:
        plan.nodes.append(NodeSpec(*RECORDER, ["--output", str(record)]))
    plan.nodes.append(NodeSpec(*SEA_STATE))
    plan.nodes += [NodeSpec("controllers_pkg", name, name) for name in controllers]
    plan.nodes.append(NodeSpec(*SIMULATOR))
    return plan


def write_params(plan, path, start_paused=True):
    """The merged params file: the scenario with the plan's changes in the nodes' own
    sections (a node's own section outranks `-p`, so they go into the file)."""
    changes = {section: dict(values) for section, values in plan.changes.items()}
    changes["simulator"]["start_paused"] = start_paused
    return write_scenario_with(plan.scenario, changes, path)


def ros2_problem(environ=None):
    """Why the `ros2` on PATH cannot drive this graph (not Jazzy), or None (also when none)."""
    environ = os.environ if environ is None else environ
    ros2 = shutil.which("ros2", path=environ.get("PATH"))
    if ros2 is None:
        return None
    distro = environ.get("ROS_DISTRO", "")
    if distro and distro != "jazzy":
        return f"the ros2 on PATH ({ros2}) is ROS 2 {distro} (ROS_DISTRO); this project needs Jazzy"
    if distro == "jazzy":
        return None
    # No ROS_DISTRO (a ros2 not from a sourced setup.bash): ask its ros2cli's version.
    try:
        result = subprocess.run(
            [ros2, "pkg", "xml", "ros2cli", "--tag", "version"],
            capture_output=True,
            text=True,
            timeout=30,
            env=dict(environ),
        )
    except (OSError, subprocess.TimeoutExpired) as error:
        return f"the ros2 on PATH ({ros2}) does not run ({error}); this project needs ROS 2 Jazzy's"
    version = result.stdout.strip()
    if result.returncode != 0 or not version.startswith(JAZZY_ROS2CLI):
        return (
            f"the ros2 on PATH ({ros2}) has ros2cli {version or 'of unknown version'}, not Jazzy's "
            f"{JAZZY_ROS2CLI}x; source Jazzy's setup.bash or take that ros2 off PATH"
        )
    return None


# --- foreground -------------------------------------------------------------------------------


class Printer:
    """Lines to stdout from several threads, each whole."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stdout
        self.lock = threading.Lock()
        self.closed = False

    def line(self, text):
        with self.lock:
            if self.closed:
                return
            try:
                self.stream.write(text + "\n")
                self.stream.flush()
            except (BrokenPipeError, ValueError, OSError):
                # `bringup | tee` and Ctrl-C: tee is gone, the nodes must still be stopped in order.
                self.closed = True


@dataclass
class Running:
    spec: NodeSpec
    popen: subprocess.Popen
    log_path: Path
    thread: threading.Thread = None

    @property
    def name(self):
        return self.spec.name


def start_node(spec, params_file, log_dir, printer):
    env = ament_environment(os.environ)
    env["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), env.get("PATH", "")])
    env["PYTHONUNBUFFERED"] = "1"
    path = find_executable(spec.package, spec.executable, env)
    log_path = log_dir / f"{spec.name}.log"
    popen = subprocess.Popen(
        [path, *spec.argv(params_file)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        env=env,
        start_new_session=True,
        preexec_fn=_die_with_parent,
    )
    running = Running(spec, popen, log_path)
    running.thread = threading.Thread(
        target=_echo, args=(popen.stdout, log_path, f"[{spec.name}] ", printer), daemon=True
    )
    running.thread.start()
    return running


def _die_with_parent():
    """In the child: SIGINT when the bringup dies (even by SIGKILL), so no node outlives it.

    The nodes have process groups of their own (a terminal's Ctrl-C reaches only the
    bringup, which stops them in order), so nothing else would end them."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGINT)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # not Linux: a killed bringup leaves its nodes running


def _echo(stream, log_path, prefix, printer):
    with open(log_path, "wb") as log:
        for raw in iter(stream.readline, b""):
            log.write(raw)
            log.flush()
            printer.line(prefix + raw.decode(errors="replace").rstrip("\n"))


class Monitor:
    """The bringup's own rclpy node: /clock, the simulator's /diagnostics, the graph."""

    def __init__(self):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock
        from shipsim_common import qos
        from std_msgs.msg import String

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("bringup", context=self.context)
        self.clock = None
        self.values = {}
        self.active = None
        self.node.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, qos.STATE)
        self.node.create_subscription(String, "/arm/active_controller_state", self._on_active, qos.LATCHED)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_clock(self, message):
        self.clock = message.clock.sec + message.clock.nanosec * 1e-9

    def _on_diagnostics(self, message):
        for status in message.status:
            if status.name == "simulator":
                self.values = {kv.key: kv.value for kv in status.values}
                self.values["summary"] = status.message

    def _on_active(self, message):
        self.active = message.data

    def spin(self, seconds):
        self.executor.spin_once(timeout_sec=seconds)

    def has_node(self, name):
        return any(n == name for n, _ in self.node.get_node_names_and_namespaces())

    def trigger(self, service, timeout=10.0):
        from std_srvs.srv import Trigger

        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                return f"service {service} not available"
            future = client.call_async(Trigger.Request())
            self.executor.spin_until_future_complete(future, timeout_sec=timeout)
            result = future.result()
            return (
                ""
                if result is not None and result.success
                else f"{service}: {getattr(result, 'message', 'no answer')}"
            )
        finally:
            self.node.destroy_client(client)

    def status_line(self):
        v = self.values
        t = self.clock if self.clock is not None else float(v.get("t", "nan"))
        rtf = v.get("real_time_factor", "n/a")
        rtf_text = f"{float(rtf):.2f}x real time" if rtf not in ("n/a", "") else "real time n/a"
        active = self.active or v.get("active_controller", "?")
        events = v.get("watchdog_events", "0")
        state = v.get("summary", "starting")
        t_text = "n/a" if not math.isfinite(t) else f"{t:.2f} s"
        return f"[bringup] sim t = {t_text}, {rtf_text}, active {active}, watchdog events {events}, {state}"

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def _recorder(plan):
    """The recorder's node name, or None without a recording."""
    return "recorder" if plan.record is not None else None


class Stop(Exception):
    pass


def run_foreground(plan, log_dir, status_period, paused, out=None):
    printer = Printer(out)
    log_dir.mkdir(parents=True, exist_ok=True)
    params = write_params(plan, log_dir / "params.yaml")
    printer.line(
        f"[bringup] scenario {plan.scenario}, controllers {' '.join(plan.controllers)} (active {plan.active}), "
        f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}"
    )
    printer.line(
        f"[bringup] params {params}; logs in {log_dir}/"
        + (f"; recording {plan.record}" if plan.record else "")
    )
    stopping = {"signal": None}

    def on_signal(number, _frame):
        if stopping["signal"] is not None:  # a second Ctrl-C: no more patience
            for proc in running:
                _signal_group(proc.popen, signal.SIGKILL)
        stopping["signal"] = number

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    running = []
    monitor = Monitor()
    failure = ""
    try:
        for spec in plan.nodes:
            running.append(start_node(spec, params, log_dir, printer))
            if spec.name == "recorder":
                failure = _wait(
                    monitor,
                    lambda: monitor.has_node("recorder"),
                    30.0,
                    running,
                    stopping,
                    "the recorder did not come up in 30 s",
                )
                if failure:
                    break
        if not failure:
            # Resumed once the recorder has written the paused state and every controller's
            # answer to it (resume_readiness): the run is whole from t = 0.
            from bringup_scripts.resume_readiness import ResumeReadiness

            readiness = ResumeReadiness(monitor.node, plan.controllers, _recorder(plan))
            try:
                failure = _wait(monitor, readiness.ready, 60.0, running, stopping, "")
            finally:
                readiness.close()
            if readiness.why_not and not failure:
                printer.line(f"[bringup] not ready after 60 s ({readiness.why_not}); going on")
        if not failure and stopping["signal"] is None:
            if paused:
                printer.line("[bringup] paused: resume with `shipsim-ctl resume`")
            else:
                failure = monitor.trigger("/simulator/resume")
        if not failure:
            failure = _supervise(monitor, running, stopping, status_period, printer)
    except Stop:
        pass
    finally:
        monitor_line = monitor.status_line()
        monitor.close()
        statuses = stop_nodes(running, plan.record, printer)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    printer.line(monitor_line)
    bad = {name: status for name, status in statuses.items() if status not in (0, -signal.SIGINT)}
    if failure or bad:
        printer.line(f"[bringup] {failure or 'nodes exited with ' + str(bad)}; logs in {log_dir}/")
        return 1
    if plan.record is not None:
        printer.line(
            f"[bringup] recording {plan.record} finalised ({plan.record.stat().st_size} bytes)"
            if plan.record.exists()
            else f"[bringup] no recording at {plan.record}"
        )
    printer.line(
        f"[bringup] stopped ({'signal ' + signal.Signals(stopping['signal']).name if stopping['signal'] else 'simulator finished'})"
    )
    return 0


def _wait(monitor, predicate, timeout, running, stopping, message):
    deadline = time.monotonic() + timeout
    while not predicate():
        if stopping["signal"] is not None:
            raise Stop()
        dead = [proc for proc in running if proc.popen.poll() is not None]
        if dead:
            return _died(dead)
        if time.monotonic() > deadline:
            return message
        monitor.spin(0.1)
    return ""


def _died(dead):
    proc = dead[0]
    proc.thread.join(timeout=2.0)
    tail = (
        " / ".join(proc.log_path.read_text(errors="replace").strip().splitlines()[-2:])
        if proc.log_path.exists()
        else ""
    )
    return f"{proc.name} exited with status {proc.popen.returncode}: {tail}"


def _supervise(monitor, running, stopping, status_period, printer):
    """Until a signal, the simulator's exit (its duration) or a node's death: '' or why."""
    last_status = time.monotonic()
    simulator = next(proc for proc in running if proc.name == "simulator")
    while stopping["signal"] is None:
        monitor.spin(0.1)
        if simulator.popen.poll() is not None:
            return "" if simulator.popen.returncode == 0 else _died([simulator])
        dead = [proc for proc in running if proc.popen.poll() is not None]
        if dead:
            return _died(dead)
        if time.monotonic() - last_status >= status_period:
            last_status = time.monotonic()
            printer.line(monitor.status_line())
    return ""


def stop_nodes(running, record, printer, grace=10.0):
    """The simulator first, then controllers and sea_state, the recorder last once its file
    stopped growing; {name: status}."""
    order = [
        [p for p in running if p.name == "simulator"],
        [p for p in running if p.name not in ("simulator", "recorder")],
        [p for p in running if p.name == "recorder"],
    ]
    for group in order:
        if not group:
            continue
        if group[0].name == "recorder" and record is not None:
            wait_until_unchanged(record)
        if any(p.popen.poll() is None for p in group):
            printer.line(f"[bringup] stopping {', '.join(p.name for p in group)}")
        for proc in group:
            _signal_group(proc.popen, signal.SIGINT)
        deadline = time.monotonic() + (2 * grace if group[0].name == "recorder" else grace)
        for proc in group:
            try:
                proc.popen.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                printer.line(f"[bringup] {proc.name} did not stop in time: killed")
                _signal_group(proc.popen, signal.SIGKILL)
                proc.popen.wait()
    for proc in running:
        if proc.thread is not None:
            proc.thread.join(timeout=2.0)
    return {proc.name: proc.popen.returncode for proc in running}


def _signal_group(popen, sig):
    if popen.poll() is None:
        try:
            os.killpg(popen.pid, sig)
        except ProcessLookupError:
            pass


# --- command line -----------------------------------------------------------------------------


def build_parser():
    try:
        names = ", ".join(controller_names())
    except ImportError:
        names = "pd, rlc, adaptive_rlc, ship_ff, gravity_hold"
    parser = argparse.ArgumentParser(
        prog="bringup",
        description="Start the whole node graph (sea_state, the controllers, the simulator, and a recorder with "
        "--record) from a packaged scenario or a scenario file. In the foreground each node's output "
        "is prefixed with its name and logged to runs/bringup/<time>/<node>.log; Ctrl-C stops the "
        "simulator, then the others, the recorder last, and finalises the recording.",
        epilog="Examples: bringup sea_state_5_irregular --controllers pd ship_ff --record runs/mine.mcap; "
        "bringup calm --real-time --set sea_state.sea_state=3; bringup sea_state_5_regular --tmux; "
        "bringup --tmux-stop. Control a running graph with shipsim-ctl.",
    )
    parser.add_argument(
        "scenario",
        nargs="?",
        help="a packaged scenario name (e.g. sea_state_5_irregular) or a scenario YAML file",
    )
    parser.add_argument(
        "--controllers",
        nargs="+",
        metavar="NAME",
        help=f"controller nodes to start (of: {names}; default: the scenario's active one)",
    )
    parser.add_argument(
        "--active",
        metavar="NAME",
        help="the controller active from t = 0 (default: the scenario's, "
        "if started, else the first of --controllers)",
    )
    parser.add_argument(
        "--record", metavar="FILE.mcap", help="record the run to this MCAP file (must not exist)"
    )
    parser.add_argument(
        "--real-time", action="store_true", help="the simulator in real_time mode instead of lockstep"
    )
    parser.add_argument(
        "--duration",
        type=positive_number("seconds"),
        metavar="S",
        help="stop after S simulated seconds (default: run until Ctrl-C)",
    )
    parser.add_argument(
        "--set",
        action="append",
        metavar="NODE.PARAM=VALUE",
        help="set a parameter in that node's section of the merged params file (repeatable; "
        "VALUE read as YAML), e.g. --set sea_state.significant_wave_height=3.0",
    )
    parser.add_argument(
        "--paused",
        action="store_true",
        help="leave the simulator paused at t = 0 (shipsim-ctl resume starts it)",
    )
    parser.add_argument(
        "--log-dir",
        metavar="DIR",
        help="where the logs and the params file go (default: runs/bringup/<time>/)",
    )
    parser.add_argument(
        "--status-period",
        type=positive_number("seconds"),
        default=STATUS_PERIOD,
        metavar="S",
        help=f"wall seconds between status lines (default {STATUS_PERIOD:g})",
    )
    parser.add_argument(
        "--tmux",
        action="store_true",
        help="open a tmux session, one window per node and a "
        "control window, instead of running in the foreground",
    )
    parser.add_argument(
        "--tmux-stop",
        action="store_true",
        help="stop the nodes of the tmux session (the recorder last) and end it",
    )
    parser.add_argument("--session", default=TMUX_SESSION, help=f"tmux session name (default {TMUX_SESSION})")
    parser.add_argument(
        "--socket",
        metavar="NAME",
        help="a tmux server of its own (tmux -L NAME); default: the user's tmux server",
    )
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.tmux_stop:
            from bringup_scripts.bringup_tmux import tmux_stop

            return tmux_stop(args.session, args.socket)
        if not args.scenario:
            raise UsageError(
                "a scenario is needed: a packaged name (e.g. sea_state_5_irregular) or a YAML file"
            )
        if args.tmux and shutil.which("tmux") is None:
            raise UsageError(
                "--tmux needs tmux, which is not on PATH (apt install tmux), or run without --tmux"
            )
        problem = ros2_problem()
        if problem:
            raise UsageError(problem)
        plan = make_plan(args)
        log_dir = (
            Path(args.log_dir) if args.log_dir else Path("runs") / "bringup" / time.strftime("%Y%m%d-%H%M%S")
        )
        if args.tmux:
            from bringup_scripts.bringup_tmux import tmux_start

            return tmux_start(plan, log_dir, args.session, paused=args.paused, socket=args.socket)
    except UsageError as error:
        print(f"bringup: {error}", file=sys.stderr)
        return USAGE_ERROR
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return run_foreground(plan, log_dir, args.status_period, args.paused)


if __name__ == "__main__":
    # The module's own copy, not __main__'s: bringup_tmux raises its UsageError.
    from bringup_scripts.bringup_command import main as package_main

    sys.exit(package_main())

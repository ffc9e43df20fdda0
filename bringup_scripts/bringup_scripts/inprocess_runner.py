"""`run_inprocess`: sea state, simulator, controllers and the recorder's file in one process.

The narrative (what it does and why) is in docs/design.md.
"""

import argparse
import math
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, List, NamedTuple, Optional

import numpy as np
from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.moving_base_dynamics import points_in_world
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS, controller_names
from arm_dynamics_pkg.simulation import ArmSimulation, SimulationStopped
from arm_dynamics_pkg.simulator_messages import (
    actuator_state_message,
    clock_message,
    joint_state_message,
    tip_pose_messages,
)
from controllers_pkg.controller_core import ControllerCore, controller_parameters
from controllers_pkg.controller_messages import torque_message
from controllers_pkg.laws import CONTROLLER_NAMES
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import AccelStamped, PointStamped, PoseStamped
from nav_msgs.msg import Odometry
from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file.message_types import serialize_rclpy, type_name_of
from recording_pkg.ros_bridge import offered_profile
from recording_pkg.run_file.run_metadata import RECORD_NAME, describe_run
from recording_pkg.run_file.writer import RunWriteError, RunWriter
from recording_pkg.run_file.tf_synthesis import TfSynthesizer
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from ship_motion_pkg.lookahead import check_lookahead, top_up_end
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.argument_types import positive_number
from shipsim_common import qos
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve
from shipsim_common.ros_parameters import near_miss_warnings
from shipsim_common.stamps import NS_PER_S, ns_to_time, seconds_to_ns
from std_msgs.msg import String

from bringup_scripts.scenario import SHARED, load_scenario, node_parameters, scenario_path
from bringup_scripts.sea_state_feed import SeaStateFeed

TF_RATE = 50.0  # [Hz] of sim time, the recorder's default tf_rate


class RunEvent(NamedTuple):
    """A line a node would have logged: sim time [s], node, level ('info', 'warning', 'error'), text."""

    t: float
    node: str
    level: str
    text: str


@dataclass
class RunResult:
    """One in-process run. States k = 0..N at t[k]; step k goes from t[k] to t[k + 1].

    t (N+1,) [s]; q, v (N+1, n) joint positions [rad] and velocities [rad/s] as on
    /joint_states; effort (N, n) [N·m], the torque applied over step k (after
    saturation), source (N,) whose it was (a controller's name or 'watchdog'),
    saturated (N,) whether it was clipped at the effort limits; tip_deck, tip_world
    (N+1, 3) [m] the tip point in `deck` and `world`; deck_pose (N+1, 7) the pose of
    `deck` in `world` the state was computed with (position [m], quaternion x, y, z, w,
    as on /ship/odom); switches [(t, name)], the times an
    accepted switch changed the active controller; events, what the nodes logged;
    stopped, why the simulator stopped early (None when it ran the whole duration);
    with hydraulic joints, actuator_joints their names and actuators (N+1, m, 8) their
    states as on /arm/actuators: cylinder length [m], its rate [m/s], force
    p_A A_A - p_B A_B [N], spool opening, its rate [1/s], valve current [mA], p_A, p_B [Pa].
    """

    joint_names: List[str]
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    effort: np.ndarray
    source: np.ndarray
    saturated: np.ndarray
    tip_deck: np.ndarray
    tip_world: np.ndarray
    deck_pose: np.ndarray
    switches: list = field(default_factory=list)
    events: list = field(default_factory=list)
    stopped: Optional[str] = None
    actuator_joints: list = field(default_factory=list)
    actuators: Optional[np.ndarray] = None


@contextmanager
def _section(node):
    """A node's start-up refusal as one ConfigurationError naming its scenario section."""
    try:
        yield
    except (ParameterError, ConfigurationError) as error:
        raise ConfigurationError(f"scenario section '{node}': {error}") from None


def node_values(scenario, node, specs):
    """The resolved parameters `node` reads from `scenario` (its table `specs`), as the
    node resolves them; ConfigurationError naming the section."""
    values = node_parameters(scenario, node, {spec.name for spec in specs})
    values.pop("use_sim_time", None)  # every ROS node's own parameter, not in the tables
    with _section(node):
        return resolve(specs, values)


def _positive_seconds(duration):
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        duration = float("nan")
    if not (math.isfinite(duration) and duration > 0):
        raise ConfigurationError(f"duration {duration!r} must be a positive number of seconds")
    return duration


class _Trajectory:
    """The RunResult arrays, filled state by state and step by step; the tip points at the
    end, for all states at once (the same kinematics as the simulator's tip poses)."""

    def __init__(self, steps, dof, hydraulics=None):
        self.hydraulics = hydraulics
        self.actuators = None if hydraulics is None else np.empty((steps + 1, len(hydraulics.joints), 8))
        self.t = np.empty(steps + 1)
        self.q, self.v = np.empty((steps + 1, dof)), np.empty((steps + 1, dof))
        self.deck_pose = np.empty((steps + 1, 7))  # position, quaternion x, y, z, w of `deck` in `world`
        self.effort, self.source = np.empty((steps, dof)), np.empty(steps, dtype=object)
        self.saturated = np.empty(steps, dtype=bool)
        self.states = 0

    def state(self, k, sim):
        self.t[k], self.q[k], self.v[k] = sim.t_ns / NS_PER_S, sim.q, sim.v
        self.deck_pose[k] = sim.current_base().configuration
        if self.hydraulics is not None:
            self.actuators[k] = [
                reading[1:] for reading in self.hydraulics.readings(sim.q.tolist(), sim.v.tolist())
            ]
        self.states = k + 1

    def step(self, k, record):
        self.effort[k], self.source[k], self.saturated[k] = record.effort, record.source, record.saturated

    def result(self, dynamics, switches, events, stopped):
        n, steps = self.states, self.states - 1
        tip_deck = dynamics.tip_positions_in_deck(self.q[:n])
        return RunResult(
            list(dynamics.joint_names),
            self.t[:n],
            self.q[:n],
            self.v[:n],
            self.effort[:steps],
            self.source[:steps].astype(str),
            self.saturated[:steps],
            tip_deck,
            points_in_world(self.deck_pose[:n], tip_deck),
            self.deck_pose[:n],
            list(switches),
            events,
            stopped,
            [] if self.hydraulics is None else [a.joint for a in self.hydraulics.actuators],
            None if self.actuators is None else self.actuators[:n],
        )


def _schedule(schedule):
    """[(stamp ns, name)] sorted by time; ConfigurationError for a bad entry."""
    entries = []
    for entry in schedule or ():
        try:
            when, name = entry
            when = float(when)
        except (TypeError, ValueError):
            raise ConfigurationError(
                f"schedule entry {entry!r} is not (time in s, controller name)"
            ) from None
        if not math.isfinite(when) or when < 0:
            raise ConfigurationError(
                f"schedule entry {entry!r}: the switch time must be a finite number >= 0 s"
            )
        _check_known(name)
        entries.append((seconds_to_ns(when), name))
    return sorted(entries, key=lambda e: e[0])


def _check_known(name):
    if name not in CONTROLLER_NAMES:
        raise ConfigurationError(f"unknown controller {name!r}; known: {', '.join(CONTROLLER_NAMES)}")


class InProcessGraph:
    """The composed nodes of `scenario` (dict from load_scenario, or a name or path).

    `schedule` [(t_switch [s], name), ...]: switch requests, each made at the first state
    at or after its time; `controllers`: the controllers that run (default: the ones the
    schedule names, plus the simulator's `active_controller` when the schedule does
    not switch at t = 0). `simulation` is the ArmSimulation, `controllers` the
    ControllerCores by name. `sea`: a SeaStateFeed of this scenario's sea_state
    parameters to draw from (one built with keep=True serves many runs); default: a
    streaming one of its own. Build once, `run` once.
    """

    def __init__(self, scenario, schedule=None, controllers=None, sea=None):
        self.scenario = load_scenario(scenario) if not isinstance(scenario, dict) else scenario
        self.schedule = _schedule(schedule)
        self.sea = sea_state_feed(self.scenario) if sea is None else sea
        if self.sea.parameters != node_values(self.scenario, "sea_state", SEA_STATE_PARAMETERS):
            raise ConfigurationError(
                "the sea state feed given was built for other sea_state parameters than the scenario's"
            )
        self.simulator_parameters = node_values(self.scenario, "simulator", SIMULATOR_PARAMETERS)
        with _section("simulator"):
            self.simulation = ArmSimulation(load_arm(self.simulator_parameters), self.simulator_parameters)
        self.events = []
        self.controllers = {name: self._controller(name) for name in self._running(controllers)}
        self._warn_shared_near_misses()
        for core in self.controllers.values():
            core.on_confirmed(self.simulation.commands.active)  # the latched /arm/active_controller_state
        self.switches = []
        cores = self.controllers.values()
        self._ship_listeners = (
            [c for c in cores if c.ship_source == "imu"],
            [c for c in cores if c.ship_source != "imu"],
        )
        self._pending = list(self.schedule)
        self._next_sample = 0
        self._lookahead_ns = seconds_to_ns(self.sea.parameters["lookahead"])
        self._ran = False

    def _warn_shared_near_misses(self):
        """What each node logs at start for a near miss of its names among the shared `/**`
        keys (the only ones it does not refuse: its own section is checked exactly)."""
        shared = list(self.scenario.get(SHARED, {}))
        nodes = [("sea_state", SEA_STATE_PARAMETERS), ("simulator", SIMULATOR_PARAMETERS)]
        nodes += [(name, controller_parameters(name)) for name in self.controllers]
        for node, specs in nodes:
            for warning in near_miss_warnings(shared, [spec.name for spec in specs]):
                self.events.append(RunEvent(0.0, node, "warning", warning))

    def _running(self, controllers):
        """The names of the controllers that run, checked against the schedule and the simulator."""
        scheduled = [name for _, name in self.schedule]
        # Until the first switch the simulator applies its active_controller: it must run then.
        needed = (
            scheduled
            if self.schedule and self.schedule[0][0] == 0
            else [self.simulation.commands.active] + scheduled
        )
        names = list(dict.fromkeys(needed if controllers is None else controllers))
        if not names:
            raise ConfigurationError("no controller runs: name at least one")
        listened = controller_names(self.simulator_parameters["controllers"])
        for name in names:
            _check_known(name)
            if name not in listened:
                raise ConfigurationError(
                    f"controller {name!r} is not in the simulator's parameter 'controllers' "
                    f"({', '.join(listened)}), so its commands would not be heard"
                )
        missing = [name for name in needed if name not in names]
        if missing:
            raise ConfigurationError(
                f"controller {missing[0]!r} is applied (simulator parameter 'active_controller' "
                f"or the schedule) but is not among the running ones ({', '.join(names)})"
            )
        return names

    def _controller(self, name):
        values = node_values(self.scenario, name, controller_parameters(name))

        def log(level, text):
            self.events.append(RunEvent(self.simulation.t_ns / NS_PER_S, name, level, text))

        last = [None]

        def report(level, text, stamp):
            if level == DiagnosticStatus.OK:  # the problem is over
                last[0] = None
            elif text != last[0]:  # a lasting problem once, as the node's rate limit would
                last[0] = text
                log("error" if level == DiagnosticStatus.ERROR else "warning", text)

        with _section(name):
            return ControllerCore(name, values, log, report)

    # --- the loop ------------------------------------------------------------------------

    def _feed_deck_motion(self, now, needed_ns, recorder):
        """Deliver, in stamp order, the grid samples sea_state publishes by the /clock `now`
        (its top-up rule: up to now + lookahead when half of it is used up), and in any
        case every one up to the first at or after `needed_ns`."""
        period = self.sea.period_ns
        end = top_up_end((self._next_sample - 1) * period, now, self._lookahead_ns, period)
        # the node publishes the grid up to `end`; a stage needs the first sample at or after it
        last = max(-(-needed_ns // period), -1 if end is None else end // period)
        if last < self._next_sample:
            return
        # Only to the cores that listen now, as a node subscribes only then (and a
        # DeckSample nobody takes is not worth converting).
        imu_cores, pose_cores = (
            [c for c in cores if c.listens_to_deck_motion] for cores in self._ship_listeners
        )
        deck = self.simulation.deck
        for sample in self.sea.samples(self._next_sample, last):
            deck.add_message_fields(sample.stamp_ns, sample.fields)
            for core in pose_cores:
                core.add_deck_sample(sample.stamp_ns, sample.deck)
            for core in imu_cores:
                core.add_imu_reading(sample.stamp_ns, *sample.imu_reading)
            if recorder is not None:
                recorder.ship(sample)
        self._next_sample = last + 1

    def run(self, duration, record=None, overwrite=False, argv=None):
        """Run `duration` s of sim time (rounded up to whole steps); RunResult.

        `record`: MCAP path to write (refused if it exists unless `overwrite`); `argv`:
        the command line stored in the file's metadata.
        """
        duration = _positive_seconds(duration)
        if self._ran:
            raise RuntimeError("an InProcessGraph runs once: build another for another run")
        self._ran = True
        sim = self.simulation
        steps = -(-seconds_to_ns(duration) // sim.dt_ns)
        trajectory = _Trajectory(steps, sim.arm.dof, sim.hydraulics)
        recorder = None if record is None else _Recorder(record, overwrite, self, argv)
        stopped = None
        self._drain_simulator_events()  # what it says at start (a hold the supply cannot give)
        try:
            if recorder is not None:
                recorder.start(sim)
            self._feed_deck_motion(sim.t_ns, sim.t_ns, recorder)  # sea_state's publish at its start
            for k in range(steps + 1):
                self._state(k == steps, recorder)
                trajectory.state(k, sim)
                if k == steps:
                    break
                try:
                    trajectory.step(k, sim.step())
                except SimulationStopped as stop:
                    stopped = str(stop)
                    self.events.append(RunEvent(sim.t_ns / NS_PER_S, "simulator", "error", stopped))
                    break
                self._drain_simulator_events()
        finally:
            if recorder is not None:
                recorder.close()
        return trajectory.result(sim.arm.dynamics, self.switches, list(self.events), stopped)

    def _state(self, last, recorder):
        """Lockstep at the present time: deck motion in, /joint_states out, every
        controller's answer in, the switches due; then the simulator may step."""
        sim = self.simulation
        now = sim.t_ns
        if recorder is not None:
            recorder.state(sim)
        # What sea_state publishes on this /clock, and in any case the deck motion the
        # step from here integrates over (after the last state: its own).
        self._feed_deck_motion(now, now if last else sim.stage_times()[-1], recorder)
        q, v = sim.q.copy(), sim.v.copy()
        for name, core in self.controllers.items():
            effort = core.answer_state(now, q, v)
            sim.offer_command(name, now, core.joint_names, effort)
            if recorder is not None:
                recorder.command(name, core.joint_names, effort, now)
        while self._pending and self._pending[0][0] <= now:
            self._switch(self._pending.pop(0)[1], now, recorder)

    def _switch(self, name, now, recorder):
        """A request on /arm/active_controller, by the simulator core's lockstep rule (the
        node's): every controller has answered this state, so a pending switch is made now."""
        sim = self.simulation
        commands = sim.commands
        before = commands.active
        decision = sim.request_switch(name)
        accepted, text = decision if decision is not None else sim.take_pending_switch()
        self.events.append(RunEvent(now / NS_PER_S, "simulator", "info" if accepted else "warning", text))
        if not accepted:
            return
        if commands.active != before:
            self.switches.append((now / NS_PER_S, commands.active))
        for core in self.controllers.values():
            core.on_confirmed(commands.active)
        if recorder is not None:
            recorder.active(commands.active)

    def _drain_simulator_events(self):
        sim = self.simulation
        for level, text in sim.events:
            self.events.append(RunEvent(sim.t_ns / NS_PER_S, "simulator", level, text))
        sim.events.clear()


def _qos_yaml(profile):
    return rosbag2_layout.qos_profiles_yaml([offered_profile(profile)])


class _Recorder:
    """The run file as the graph's recorder writes it: raw CDR per topic, log time = sim time."""

    def __init__(self, path, overwrite, graph, argv):
        try:
            self.writer = RunWriter(
                path,
                overwrite=overwrite,
                tf=TfSynthesizer(TF_RATE),
                metadata={RECORD_NAME: describe_run(graph.scenario, argv or [])},
            )
        except RunWriteError as error:
            raise ConfigurationError(str(error)) from None
        topics = [
            ("/robot_description", String, qos.LATCHED),
            ("/arm/active_controller_state", String, qos.LATCHED),
            ("/clock", Clock, qos.CLOCK),
            ("/joint_states", JointState, qos.STATE),
            ("/arm/tip_pose", PoseStamped, qos.STATE),
            ("/arm/tip_pose_world", PoseStamped, qos.STATE),
            ("/ship/odom", Odometry, qos.SHIP_MOTION),
            ("/ship/accel", AccelStamped, qos.SHIP_MOTION),
            ("/ship/wave_elevation", PointStamped, qos.SHIP_MOTION),
        ]
        topics += [(f"/controllers/{name}/joint_torque", JointState, qos.STATE) for name in graph.controllers]
        self.actuators = graph.simulation.hydraulics is not None
        if self.actuators:
            topics.append(("/arm/actuators", JointState, qos.STATE))
        for topic, message_type, profile in topics:
            self.writer.add_topic(topic, type_name_of(message_type), _qos_yaml(profile))
        self.now = 0

    def _write(self, topic, message, stamp_ns=None):
        self.writer.write(
            topic, serialize_rclpy(message), self.now, self.now if stamp_ns is None else stamp_ns
        )

    def start(self, sim):
        self.now = sim.t_ns
        self._write("/robot_description", String(data=sim.arm.urdf))
        self.active(sim.commands.active)

    def ship(self, sample):
        odom, accel = sample.odom_accel_cdr()  # the very bytes sea_state publishes
        self.writer.write("/ship/odom", odom, self.now, sample.stamp_ns)
        self.writer.write("/ship/accel", accel, self.now, sample.stamp_ns)
        self.writer.write("/ship/wave_elevation", sample.wave_elevation_cdr(), self.now, sample.stamp_ns)

    def state(self, sim):
        # In the order the simulator publishes: /joint_states just before /clock, so the
        # graph's recorder logs it at the previous clock (its publish time is exact).
        self._write("/joint_states", joint_state_message(sim), sim.t_ns)
        self.now = sim.t_ns
        self._write("/clock", clock_message(sim.t_ns))
        if self.actuators:
            self._write("/arm/actuators", actuator_state_message(sim), sim.t_ns)
        tip, tip_world = tip_pose_messages(sim)
        self._write("/arm/tip_pose", tip, sim.t_ns)
        self._write("/arm/tip_pose_world", tip_world, sim.t_ns)

    def command(self, name, joint_names, effort, stamp_ns):
        self._write(
            f"/controllers/{name}/joint_torque",
            torque_message(ns_to_time(stamp_ns), joint_names, effort),
            stamp_ns,
        )

    def active(self, name):
        self._write("/arm/active_controller_state", String(data=name))

    def close(self):
        self.writer.close()


def sea_state_feed(scenario, keep=False):
    """The SeaStateFeed of `scenario`'s sea_state section (dict from load_scenario, or a name or path)."""
    scenario = load_scenario(scenario) if not isinstance(scenario, dict) else scenario
    parameters = node_values(scenario, "sea_state", SEA_STATE_PARAMETERS)
    with _section("sea_state"):  # what the node refuses, though here no lockstep could stall
        check_lookahead(parameters, qos.SHIP_MOTION.depth)
    return SeaStateFeed(parameters, keep)


def run_scenario(
    scenario: Mapping[str, Any] | str | Path,
    duration: float,
    schedule: Sequence[tuple[float, str]] | None = None,
    record: str | Path | None = None,
    controllers: Sequence[str] | None = None,
    overwrite: bool = False,
    argv: Sequence[str] | None = None,
    sea: SeaStateFeed | None = None,
) -> RunResult:
    """Run `scenario` for `duration` s of sim time in one process; RunResult (see InProcessGraph, RunResult).

    `scenario`: dict from load_scenario, or a packaged name or YAML path; `schedule`
    [(t_switch [s], name), ...] (default: the simulator's active_controller throughout);
    `controllers`: the controllers that run (default: those the schedule needs);
    `record`: MCAP file to write; `sea`: a SeaStateFeed to share between runs
    (sea_state_feed(scenario, keep=True)). Raises ConfigurationError (one line, naming
    the parameter or controller) for bad input.
    """
    return InProcessGraph(scenario, schedule, controllers, sea).run(duration, record, overwrite, argv)


# --- command line -------------------------------------------------------------------------


def _switch_argument(text):
    when, sep, name = text.partition(":")
    try:
        seconds = float(when)
    except ValueError:
        seconds = float("nan")
    if not sep or not name or not math.isfinite(seconds) or seconds < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not TIME:NAME with TIME >= 0 s (e.g. 60:rlc)")
    return seconds, name


def parser():
    result = argparse.ArgumentParser(
        prog="run_inprocess",
        description="Run a scenario in one process without DDS: sea state, simulator, controllers and "
        "(with --output) the recorder's MCAP file, from the same scenario YAML the nodes read. "
        "Lockstep: the same joint trajectory as the node graph.",
        epilog="Examples: run_inprocess sea_state_5_irregular --duration 120 --output runs/pd.mcap; "
        "run_inprocess sea_state_5_regular --duration 120 --switch 0:pd --switch 60:rlc",
    )
    result.add_argument("scenario", help="packaged scenario name (e.g. sea_state_5_irregular) or a YAML file")
    result.add_argument(
        "--duration",
        type=positive_number("seconds"),
        default=None,
        help="sim seconds to run (default: the scenario's simulator 'duration', if set)",
    )
    choice = result.add_mutually_exclusive_group()
    choice.add_argument(
        "--controller",
        choices=CONTROLLER_NAMES,
        metavar="NAME",
        help=f"the controller active from t = 0 ({', '.join(CONTROLLER_NAMES)}; default: the "
        f"scenario's simulator 'active_controller')",
    )
    choice.add_argument(
        "--switch",
        type=_switch_argument,
        action="append",
        metavar="T:NAME",
        help="switch to controller NAME at sim time T s (repeat for a schedule; 0:NAME starts with it)",
    )
    result.add_argument("--output", "-o", default=None, help="MCAP file to write (default: none)")
    result.add_argument("--overwrite", action="store_true", help="replace --output if it exists")
    return result


def main(argv=None):
    args = parser().parse_args(argv)
    schedule = [(0.0, args.controller)] if args.controller else args.switch
    try:
        path = scenario_path(args.scenario)
        graph = InProcessGraph(load_scenario(path), schedule)
        duration = args.duration or graph.simulator_parameters["duration"]
        if not duration:
            raise ConfigurationError("--duration: needed (the scenario's simulator 'duration' is 0)")
        started = time.perf_counter()
        result = graph.run(
            duration,
            args.output,
            args.overwrite,
            ["run_inprocess", *(sys.argv[1:] if argv is None else argv), "--params-file", str(path)],
        )
        wall = time.perf_counter() - started
    except (ConfigurationError, ParameterError) as error:
        print(f"run_inprocess: {error}", file=sys.stderr)
        return 2
    for event in result.events:
        if event.level != "info":
            print(f"run_inprocess: t = {event.t:.3f} s {event.node}: {event.text}", file=sys.stderr)
    simulated = result.t[-1] - result.t[0]
    watchdog = int(np.sum(result.source == "watchdog"))
    print(
        f"{args.scenario}: {simulated:g} s simulated in {wall:.2f} s ({simulated / wall:.0f}x real time, "
        f"{graph.simulation.stepping_note()}), "
        f"{len(result.effort)} steps, controllers {', '.join(graph.controllers)}, switches "
        f"{', '.join(f'{name} at {when:g} s' for when, name in result.switches) or 'none'}, "
        f"{watchdog} watchdog and {int(result.saturated.sum())} saturated steps"
        + (f"; wrote {args.output}" if args.output else "")
    )
    if result.stopped:
        print(f"run_inprocess: simulator stopped: {result.stopped}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Arm dynamics benchmarks: the cost of one forward-dynamics call, and the paper's
scenario in process — 3-DOF arm, 500 lb payload, sea-state-5 6-DOF deck motion, RK4,
PD — as a real-time factor, with the paper's own method (symbolic Lagrange model
evaluated numerically, arm_dynamics_pkg.symbolic_lagrange) integrated in the same run
as the peer baseline.

More in docs/performance.md (bench.arm_dynamics).
"""

import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from ship_motion_pkg import deck_motion
from ship_motion_pkg.deck_messages import motion_to_fields
from ship_motion_pkg.deck_motion import DeckSample
from shipsim_common.parameter_spec import resolve

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.integrators import rk4_step
from arm_dynamics_pkg.moving_base_dynamics import base_motion
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation
from arm_dynamics_pkg.symbolic_lagrange import SymbolicLagrangeArm
from bringup_scripts.scenario import write_scenario_with
from bench._timing import best_per_call, python_dynamics

SCENARIO = {"initial_positions": "shoulder=-0.6, elbow=0.4", "payload_mass": 226.8}
SEA = {"sea_state": 5, "component_count": 200, "wave_heading": 2.5, "seed": 1}
STIFFNESS, DAMPING = 20000.0, 8000.0  # N m/rad, N m s/rad: about 3.6 rad/s, 0.7 damping with the payload


class _DeckFeed:
    """Deck samples handed to the simulation LOOKAHEAD s ahead of its clock, as the graph does."""

    LOOKAHEAD = 1.0

    def __init__(self, simulation, seconds):
        self.simulation = simulation
        stamps = np.arange(int(round(2 * seconds / simulation.dt)) + 1) * (simulation.dt_ns // 2)
        self.motion = deck_motion(SEA, stamps * 1e-9)
        # Samples as the simulator receives them (the numbers of each Odometry + AccelStamped
        # pair), built before the clock starts.
        self.stamps = stamps.tolist()
        self.samples = motion_to_fields(self.motion)  # rows handed over as views, as the in-process feed does
        self.next = 0
        self.ahead_ns = int(self.LOOKAHEAD * 1e9)

    def top_up(self):
        horizon = self.simulation.t_ns + self.ahead_ns
        while self.next < len(self.stamps) and self.stamps[self.next] <= horizon:
            self.simulation.deck.add_message_fields(self.stamps[self.next], self.samples[self.next])
            self.next += 1


def _simulation(seconds, dt):
    params = resolve(SIMULATOR_PARAMETERS, {**SCENARIO, "dt": dt})
    simulation = ArmSimulation(load_arm(params), params)
    feed = _DeckFeed(simulation, seconds)
    feed.top_up()
    return simulation, feed


def _pd(simulation):
    start = simulation.q.copy()
    hold = simulation.arm.bias(start, np.zeros(simulation.arm.dof), _level_deck())

    def law(q, v):
        return hold + STIFFNESS * (start - q) - DAMPING * v

    return law


def _level_deck():
    zero = np.zeros(3)
    return DeckSample(zero, zero, zero, zero, zero, zero)


def _fast_scenario(seconds, dt):
    simulation, feed = _simulation(seconds, dt)
    law = _pd(simulation)
    steps = int(round(seconds / dt))
    started = time.perf_counter()
    trajectory = np.empty((steps, simulation.arm.dof))
    for k in range(steps):
        feed.top_up()
        simulation.offer_command("pd", simulation.t_ns, (), law(simulation.q, simulation.v))
        simulation.step()
        trajectory[k] = simulation.q
    return seconds / (time.perf_counter() - started), trajectory, simulation


def _symbolic_scenario(symbolic, seconds, dt, reference):
    """The same RK4, PD and deck samples with the symbolic model's accelerations."""
    simulation, feed = _simulation(seconds, dt)
    law = _pd(simulation)
    q, v = simulation.q.copy(), simulation.v.copy()
    steps = int(round(seconds / dt))
    worst = 0.0
    started = time.perf_counter()
    for k in range(steps):
        tau = law(q, v)
        decks = [feed.motion.sample(i) for i in range(2 * k, 2 * k + 3)]
        q, v = rk4_step(lambda q, v, deck: symbolic.forward_dynamics(q, v, tau, deck), q, v, dt, decks)
        worst = max(worst, float(np.max(np.abs(q - reference[k]))))
    return seconds / (time.perf_counter() - started), worst


ROOT = Path(__file__).resolve().parents[1]
SOURCE_ROOTS = [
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
SCENARIO_FILE = ROOT / "bringup_scripts" / "bringup_scripts" / "scenarios" / "sea_state_5_irregular.yaml"
GRAPH_TIMEOUT = 240.0  # wall s before a stuck graph run is abandoned


def _graph_scenario(dt, publish_rate, seconds, folder, simulator=None):
    """The scenario file of a row: the packaged one with its values in their own sections
    (write_scenario_with: `-p publish_rate:=2000` would leave sea_state at 200 Hz);
    `simulator`: more simulator parameters (bench.hydraulics: the actuators)."""
    return write_scenario_with(
        SCENARIO_FILE,
        {
            "/**": {"dt": dt},
            "sea_state": {"publish_rate": publish_rate},
            # Reports five times a wall second: the factor is taken between the first and
            # the last, and a fast graph finishes a short run within two of the default 1 s.
            "simulator": {"duration": seconds, "diagnostics_period": 0.2, **(simulator or {})},
        },
        Path(folder) / f"graph_dt_{dt:g}.yaml",
    )


def _graph_command(scenario_file):
    """The three nodes' argv on `scenario_file`."""

    def node(module, name):
        return name, [
            sys.executable,
            "-m",
            module,
            "--ros-args",
            "-r",
            f"__node:={name}",
            "--params-file",
            str(scenario_file),
        ]

    return [
        node("ship_motion_pkg.sea_state_node", "sea_state"),
        node("controllers_pkg.pd_node", "pd"),
        node("arm_dynamics_pkg.simulator_node", "simulator"),
    ]


def _graph_lockstep(dt, publish_rate, seconds, simulator=None):
    """Real-time factor of the lockstep graph (see module doc) and the command context;
    `simulator`: more simulator parameters for the scenario file."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor

    domain = str(random.randint(150, 230))
    env = {
        **os.environ,
        "ROS_DOMAIN_ID": domain,
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "PYTHONPATH": os.pathsep.join(
            SOURCE_ROOTS + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        ),
    }
    folder = tempfile.TemporaryDirectory()
    commands = _graph_command(_graph_scenario(dt, publish_rate, seconds, folder.name, simulator))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(domain))
    probe = rclpy.create_node("arm_dynamics_bench_probe", context=context)
    reports = []  # (wall s, sim s) of the simulator's /diagnostics

    def on_diagnostics(message):
        for status in message.status:
            if status.name == "simulator":
                reports.append((time.monotonic(), float({kv.key: kv.value for kv in status.values}["t"])))

    probe.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    logs = [tempfile.TemporaryFile() for _ in commands]  # a pipe could fill and block a node
    processes = [
        subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        for (_, argv), log in zip(commands, logs)
    ]
    started = time.monotonic()
    try:
        while processes[-1].poll() is None and time.monotonic() - started < GRAPH_TIMEOUT:
            executor.spin_once(timeout_sec=0.1)
    finally:
        for process in processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for process in processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
    logs[-1].seek(0)
    simulator_log = logs[-1].read().decode(errors="replace")
    for log in logs:
        log.close()
    if processes[-1].returncode != 0:
        raise RuntimeError(f"simulator exited {processes[-1].returncode}: {simulator_log[-300:]}")
    running = [(wall, t) for wall, t in reports if 0.0 < t < seconds]
    if len(running) < 2:
        raise RuntimeError(
            f"only {len(running)} simulator reports while running; run longer than {seconds} s"
        )
    (wall0, t0), (wall1, t1) = running[0], running[-1]
    folder.cleanup()
    context_note = f"dt {dt:g} s, sea_state publish_rate {publish_rate:g} Hz (RK4 stages on its grid)"
    return (t1 - t0) / (wall1 - wall0), context_note


def _graph_row(dt, publish_rate, seconds):
    """(value, note context) of a graph row; a failed run is a NaN row saying why, the other rows stand."""
    try:
        return _graph_lockstep(dt, publish_rate, seconds)
    except RuntimeError as error:
        return float("nan"), f"FAILED: {error}"


def run():
    arm = load_arm(SCENARIO)
    deck = deck_motion(SEA, np.array([3.0])).sample(0)
    q, v, tau = np.array([0.2, -0.6, 0.4]), np.array([0.1, -0.2, 0.3]), np.array([100.0, -9000.0, -3000.0])
    base = base_motion(deck)
    forward_s = best_per_call(lambda k: arm.forward_dynamics(q, v, tau, deck), 20000)
    hot_s = best_per_call(lambda k: arm.joint_accelerations(q, v, tau, base), 20000)
    started = time.perf_counter()
    symbolic = SymbolicLagrangeArm(payload_mass=SCENARIO["payload_mass"])
    derivation_s = time.perf_counter() - started
    symbolic_s = best_per_call(lambda k: symbolic.forward_dynamics(q, v, tau, deck), 2000)

    rtf_100hz, trajectory, simulation = _fast_scenario(120.0, 0.01)
    with python_dynamics():
        python_100hz, python_trajectory, _ = _fast_scenario(120.0, 0.01)
    python_gap = float(np.max(np.abs(python_trajectory - trajectory)))
    baseline_100hz, worst = _symbolic_scenario(symbolic, 120.0, 0.01, trajectory)
    rtf_1khz, _, _ = _fast_scenario(120.0, 0.001)
    baseline_1khz, _ = _symbolic_scenario(symbolic, 6.0, 0.001, _fast_scenario(6.0, 0.001)[1])
    moved = float(np.max(np.abs(trajectory - trajectory[0])))
    graph_100hz, context_100hz = _graph_row(0.01, 200.0, 60.0)
    graph_1khz, context_1khz = _graph_row(0.001, 2000.0, 20.0)
    return [
        {
            "name": "arm forward_dynamics (deck sample)",
            "value": forward_s * 1e6,
            "unit": "us",
            "target": "",
            "note": "Arm.forward_dynamics: deck conversion + Eq. 21 (RNEA free-flyer + ABA solve)",
        },
        {
            "name": "arm joint_accelerations (RK4 stage)",
            "value": hot_s * 1e6,
            "unit": "us",
            "target": "",
            "note": "the integrators' hot path, deck already converted",
        },
        {
            "name": "symbolic Lagrange forward dynamics",
            "value": symbolic_s * 1e6,
            "unit": "us",
            "target": "",
            "note": f"paper's method (sympy, lambdify+cse, numpy solve); derivation {derivation_s:.1f} s",
        },
        {
            "name": "simulator core stepping, dt 10 ms",
            "value": rtf_100hz,
            "unit": "x real",
            "target": "",
            "note": f"ArmSimulation alone ({simulation.stepping_note()}; the targets are the in-process runner's rows): "
            f"120 s, RK4, a local PD, SS5 6-DOF deck samples made beforehand; Python path {python_100hz:.0f} x "
            f"(max |q - q_python| {python_gap:.1e} rad); symbolic baseline {baseline_100hz:.1f} x "
            f"(ratio {rtf_100hz / baseline_100hz:.0f}); max |q - q_sym| {worst:.1e} rad, arm moved {moved:.2f} rad",
        },
        {
            "name": "simulator core stepping, dt 1 ms",
            "value": rtf_1khz,
            "unit": "x real",
            "target": "",
            "note": f"120 s; symbolic baseline {baseline_1khz:.1f} x over 6 s (ratio {rtf_1khz / baseline_1khz:.0f})",
        },
        {
            "name": "node graph lockstep, dt 10 ms",
            "value": graph_100hz,
            "unit": "x real",
            "target": ">= 10 x",
            "note": f"3 processes (sea_state, pd, simulator), sea_state_5_irregular, {context_100hz}; "
            "no recorder, so the simulator builds no tip poses or markers (no subscriber)",
        },
        {
            "name": "node graph lockstep, dt 1 ms",
            "value": graph_1khz,
            "unit": "x real",
            "target": ">= 1 x",
            "note": f"3 processes (sea_state, pd, simulator), sea_state_5_irregular, {context_1khz}; "
            "no recorder, so the simulator builds no tip poses or markers (no subscriber)",
        },
    ]


if __name__ == "__main__":
    for row in run():
        print(row)

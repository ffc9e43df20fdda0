"""In-process runner benchmarks: the paper's scenario — 3-DOF arm,
500 lb payload, sea state 5 irregular 6-DOF deck motion (the packaged
sea_state_5_irregular), RK4, PD — through `run_scenario` end to end (sea state samples
and their conversion, simulator core, controller core, no recording) as a real-time
factor, at dt = 10 ms over the paper's 120 s and at dt = 1 ms over a shorter span; each
the best of two runs, every run a new graph with its own sea state computed as it runs.
The Python dynamics path (SHIPSIM_PYTHON_DYNAMICS) is timed the same way beside it.

The peer baseline, in the same run: the same composition with the paper's own method in
the simulator's place, the symbolically derived Lagrange model (Appendix A) evaluated
numerically (arm_dynamics_pkg.symbolic_lagrange), over a shorter span (the real-time
factor does not depend on the length). Everything else (sea state, controller, loop)
is shared, so the ratio is the dynamics' share. Where the time goes is shown by a run
of the same scenario with the sea state computed beforehand (a kept SeaStateFeed).
"""

import time

import numpy as np
from arm_dynamics_pkg.symbolic_lagrange import SymbolicLagrangeArm
from shipsim_common.rotations import rpy_from_rotation

from bringup_scripts.inprocess_runner import InProcessGraph, sea_state_feed
from bringup_scripts.scenario import load_scenario
from bench._timing import python_dynamics

SCENARIO = "sea_state_5_irregular"
PAPER_SECONDS = 120.0
FINE_SECONDS = 10.0  # at dt = 1 ms (10 000 steps)
PEER_SECONDS = 20.0  # symbolic model at dt = 10 ms
PEER_FINE_SECONDS = 1.0  # symbolic model at dt = 1 ms


def _scenario(dt):
    scenario = load_scenario(SCENARIO)
    scenario["/**"]["dt"] = dt
    scenario["sea_state"]["publish_rate"] = 2.0 / dt  # RK4's half steps on the sample grid
    return scenario


class SymbolicDynamics:
    """An Arm's MovingBaseDynamics with the joint accelerations (Eq. 21) of the symbolic
    Lagrange model instead of Pinocchio's; kinematics and the rest stay Pinocchio's."""

    def __init__(self, dynamics, symbolic):
        self._dynamics, self._symbolic = dynamics, symbolic

    def __getattr__(self, name):
        return getattr(self._dynamics, name)

    def joint_accelerations(self, q, v, generalized_force, base):
        return self._symbolic.forward_dynamics(q, v, generalized_force, _deck_sample(base))

    def compiled_rk4(self):
        return None  # the peer is stepped by the Python RK4 around its own accelerations


class _Deck:
    __slots__ = (
        "position",
        "orientation_rpy",
        "linear_velocity",
        "angular_velocity",
        "linear_acceleration",
        "angular_acceleration",
    )


def _deck_sample(base):
    """The world-frame deck sample of a BaseMotion (its body-frame twist and acceleration rotated back)."""
    rotation = base.rotation
    velocity, rate = base.twist[:3], base.twist[3:]
    deck = _Deck()
    deck.position = base.configuration[:3]
    deck.orientation_rpy = np.array(rpy_from_rotation(rotation))
    deck.linear_velocity = rotation @ velocity
    deck.angular_velocity = rotation @ rate
    deck.linear_acceleration = rotation @ (base.acceleration[:3] + np.cross(rate, velocity))
    deck.angular_acceleration = rotation @ base.acceleration[3:]
    return deck


REPEATS = 2  # the best of two: the run least disturbed by the machine's other work (bench._timing)


def _timed(make_graph, seconds, repeats=REPEATS):
    """(best real-time factor over `repeats` runs of `seconds` of sim time, RunResult of
    the first); `make_graph()` builds each run's graph (a graph runs once)."""
    best, first = 0.0, None
    for _ in range(repeats):
        graph = make_graph()
        started = time.perf_counter()
        result = graph.run(seconds)
        best = max(best, seconds / (time.perf_counter() - started))
        first = result if first is None else first
    return best, first


def run():
    coarse = _scenario(0.01)
    rtf, paper = _timed(lambda: InProcessGraph(coarse), PAPER_SECONDS)  # the sea state computed as it runs
    kept = sea_state_feed(coarse, keep=True)
    _timed(lambda: InProcessGraph(coarse, sea=kept), PAPER_SECONDS, repeats=1)  # computes and keeps it
    rtf_kept, _ = _timed(lambda: InProcessGraph(coarse, sea=kept), PAPER_SECONDS)  # reuses it
    kept = None  # frees the kept samples before the next rows
    with python_dynamics():
        rtf_python, python = _timed(lambda: InProcessGraph(coarse), PAPER_SECONDS)
    python_gap = float(np.max(np.abs(python.q - paper.q)))
    sea_cost = (PAPER_SECONDS / rtf - PAPER_SECONDS / rtf_kept) / (2 * len(paper.effort) + 1)
    fine = _scenario(0.001)
    rtf_fine, fine_run = _timed(lambda: InProcessGraph(fine), FINE_SECONDS)
    sparse = load_scenario(SCENARIO)  # dt = 1 ms on the scenario's own 200 Hz samples
    sparse["/**"]["dt"] = 0.001
    rtf_sparse, _ = _timed(lambda: InProcessGraph(sparse), FINE_SECONDS, repeats=1)

    started = time.perf_counter()
    composed = InProcessGraph(coarse)
    simulator, stepping = composed.simulator_parameters, composed.simulation.stepping_note()
    symbolic = SymbolicLagrangeArm(
        payload_mass=simulator["payload_mass"],
        payload_inertia=simulator["payload_inertia"],
        gravity=simulator["gravity"],
    )
    derivation = time.perf_counter() - started
    peers = []
    for scenario, seconds, reference in ((coarse, PEER_SECONDS, paper), (fine, PEER_FINE_SECONDS, fine_run)):

        def peer_graph(scenario=scenario):
            graph = InProcessGraph(scenario)
            arm = graph.simulation.arm  # this graph's own Arm: the swap touches nothing else
            arm.dynamics = SymbolicDynamics(arm.dynamics, symbolic)
            return graph

        peer_rtf, peer = _timed(peer_graph, seconds, repeats=1)
        peers.append((peer_rtf, float(np.max(np.abs(peer.q - reference.q[: len(peer.q)])))))
    (peer_coarse, gap_coarse), (peer_fine, gap_fine) = peers
    moved = float(np.max(np.abs(paper.q - paper.q[0])))
    return [
        {
            "name": "in-process paper scenario, dt 10 ms",
            "value": rtf,
            "unit": "x real",
            "target": ">= 200 x",
            "note": f"run_scenario {SCENARIO}, {PAPER_SECONDS:g} s, RK4 ({stepping}), PD, end to end; with the "
            f"sea state computed beforehand {rtf_kept:.0f} x; with the Python dynamics path {rtf_python:.0f} x "
            f"(max |q - q_python| {python_gap:.1e} rad); symbolic Lagrange peer {peer_coarse:.2f} x over {PEER_SECONDS:g} s "
            f"(ours / peer {rtf / peer_coarse:.0f}), max |q - q_peer| {gap_coarse:.1e} rad, arm moved "
            f"{moved:.3f} rad",
        },
        {
            "name": "in-process paper scenario, dt 1 ms",
            "value": rtf_fine,
            "unit": "x real",
            "target": ">= 20 x",
            "note": f"{FINE_SECONDS:g} s at publish_rate 2 kHz (RK4 stages on the grid); {rtf_sparse:.1f} x on the "
            f"scenario's 200 Hz samples (stages interpolated); symbolic peer {peer_fine:.2f} x over "
            f"{PEER_FINE_SECONDS:g} s (ours / peer {rtf_fine / peer_fine:.0f}), max |q - q_peer| "
            f"{gap_fine:.1e} rad",
        },
        {
            "name": "in-process sea state, per sample",
            "value": sea_cost * 1e6,
            "unit": "us",
            "target": "",
            "note": "GridSampler (sea_state's message numbers) + their conversion to deck samples, from the two "
            "120 s runs; two samples per RK4 step when publish_rate = 2 / dt",
        },
        {
            "name": "in-process symbolic Lagrange peer, dt 10 ms",
            "value": peer_coarse,
            "unit": "x real",
            "target": "",
            "note": f"the paper's method in the simulator's place, derivation {derivation:.1f} s",
        },
        {
            "name": "in-process ours / symbolic peer, dt 10 ms",
            "value": rtf / peer_coarse,
            "unit": "ratio",
            "target": "",
            "note": "same sea state, controller and loop; the dynamics differ, and their integration (ours: "
            f"{stepping}; the peer: the Python RK4 around its accelerations); with our Python path "
            f"{rtf_python / peer_coarse:.0f}",
        },
    ]


if __name__ == "__main__":
    for row in run():
        print(row)

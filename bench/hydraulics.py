"""Hydraulic actuation benchmark: the paper's scenario (packaged sea_state_5_irregular,
120 s, dt 10 ms, RK4, PD) in process with every joint hydraulic, as a real-time factor,
beside the same run with ideal torques, measured in the same run; and through the node
graph in lockstep (bench.arm_dynamics' graph run, the simulator's actuators hydraulic).

As bench.inprocess puts RK4's half steps on the sea state's sample grid (2 / dt), the
hydraulic runs put every sub-stage there: the packaged arm takes n = 2 sub-steps at dt =
10 ms, so sea_state publishes at 2 n / dt = 400 Hz; the row beside it keeps the packaged
200 Hz, where every other sub-stage is interpolated (docs/hydraulics.md, performance).
"""

import time

import numpy as np

from bench.arm_dynamics import _graph_lockstep
from bringup_scripts.inprocess_runner import InProcessGraph
from bringup_scripts.scenario import load_scenario

SCENARIO = "sea_state_5_irregular"
SUBSTAGE_RATE = 400.0  # [Hz] 2 n / dt with n = 2 sub-steps of dt = 10 ms
PAPER_SECONDS = 120.0
GRAPH_SECONDS = 60.0  # through the node graph (the factor does not depend on the length)


def _timed(actuator, seconds, publish_rate=None):
    scenario = load_scenario(SCENARIO)
    scenario["simulator"]["actuator"] = actuator
    if publish_rate is not None:
        scenario["sea_state"]["publish_rate"] = publish_rate
    graph = InProcessGraph(scenario)
    started = time.perf_counter()
    result = graph.run(seconds)
    return seconds / (time.perf_counter() - started), result, graph.simulation


def run():
    rtf, result, simulation = _timed("hydraulic", PAPER_SECONDS, SUBSTAGE_RATE)
    packaged_rtf, _, _ = _timed("hydraulic", PAPER_SECONDS)
    ideal_rtf, ideal, _ = _timed("", PAPER_SECONDS)
    tip = result.tip_deck - result.tip_deck[0]
    ideal_tip = ideal.tip_deck - ideal.tip_deck[0]
    rms, ideal_rms = (1000 * float(np.sqrt((t**2).sum(axis=1).mean())) for t in (tip, ideal_tip))
    try:
        graph, context = _graph_lockstep(0.01, SUBSTAGE_RATE, GRAPH_SECONDS, {"actuator": "hydraulic"})
    except RuntimeError as error:  # a failed graph run is a NaN row saying why
        graph, context = float("nan"), f"FAILED: {error}"
    return [
        {
            "name": "in-process paper scenario, hydraulic, dt 10 ms",
            "value": rtf,
            "unit": "x real",
            "target": ">= 50 x",
            "note": f"run_scenario {SCENARIO}, {PAPER_SECONDS:g} s, every joint hydraulic ({simulation.stepping_note()}), "
            f"PD, sea_state at {SUBSTAGE_RATE:g} Hz (every sub-stage a sample); at the packaged 200 Hz "
            f"{packaged_rtf:.1f} x; the same run with ideal torques (200 Hz, every stage a sample) {ideal_rtf:.0f} x "
            f"(ratio {ideal_rtf / rtf:.1f}); rms tip error in "
            f"deck {rms:.1f} mm hydraulic, {ideal_rms:.1f} mm ideal; cavitation clamps "
            f"{simulation.hydraulics.cavitation_clamps}",
        },
        {
            "name": "node graph lockstep, hydraulic, dt 10 ms",
            "value": graph,
            "unit": "x real",
            "target": ">= 5 x",
            "note": f"sea_state + pd + simulator processes, {GRAPH_SECONDS:g} s, every joint hydraulic; {context}",
        },
    ]


if __name__ == "__main__":
    for row in run():
        print(row)

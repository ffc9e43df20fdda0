"""Hydraulic actuation benchmark: the paper's scenario (packaged sea_state_5_irregular,
120 s, dt 10 ms, RK4, PD) in process with every joint hydraulic, as a real-time factor,
beside the same run with ideal torques, measured in the same run; and through the node
graph in lockstep (bench.arm_dynamics' graph run, the simulator's actuators hydraulic). Where the time goes:
per step, the coupled arm + hydraulics RK4 sub-steps in Python (docs/hydraulics.md).
"""

import time

import numpy as np

from bench.arm_dynamics import _graph_lockstep
from bringup_scripts.inprocess_runner import InProcessGraph
from bringup_scripts.scenario import load_scenario

SCENARIO = "sea_state_5_irregular"
PAPER_SECONDS = 120.0
GRAPH_SECONDS = 20.0  # through the node graph (the factor does not depend on the length)


def _timed(actuator, seconds):
    scenario = load_scenario(SCENARIO)
    scenario["simulator"]["actuator"] = actuator
    graph = InProcessGraph(scenario)
    started = time.perf_counter()
    result = graph.run(seconds)
    return seconds / (time.perf_counter() - started), result, graph.simulation


def run():
    rtf, result, simulation = _timed("hydraulic", PAPER_SECONDS)
    ideal_rtf, ideal, _ = _timed("", PAPER_SECONDS)
    tip = result.tip_deck - result.tip_deck[0]
    ideal_tip = ideal.tip_deck - ideal.tip_deck[0]
    rms, ideal_rms = (1000 * float(np.sqrt((t**2).sum(axis=1).mean())) for t in (tip, ideal_tip))
    try:
        graph, context = _graph_lockstep(0.01, 200.0, GRAPH_SECONDS, {"actuator": "hydraulic"})
    except RuntimeError as error:  # a failed graph run is a NaN row saying why
        graph, context = float("nan"), f"FAILED: {error}"
    return [
        {
            "name": "in-process paper scenario, hydraulic, dt 10 ms",
            "value": rtf,
            "unit": "x real",
            "target": ">= 50 x",
            "note": f"run_scenario {SCENARIO}, {PAPER_SECONDS:g} s, every joint hydraulic ({simulation.stepping_note()}), "
            f"PD; the same run with ideal torques {ideal_rtf:.0f} x (ratio {ideal_rtf / rtf:.0f}); rms tip error in "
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

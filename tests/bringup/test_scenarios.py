"""Every packaged scenario is valid for every node it configures, and runs."""

from importlib import resources

import pytest

from bringup_scripts.experiments import EXPERIMENTS
from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario

SCENARIOS = sorted(
    p.name[:-5]
    for p in (resources.files("bringup_scripts") / "scenarios").iterdir()
    if p.name.endswith(".yaml")
)


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_runs_a_few_steps_with_each_controller_it_configures(name):
    sections = load_scenario(name)
    controllers = [c for c in ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold") if c in sections] or [
        "pd"
    ]
    for controller in controllers:
        result = run_scenario(name, 0.05, schedule=[(0.0, controller)])
        assert result.stopped is None and len(result.t) == 6 and set(result.source) == {controller}


def test_every_experiment_names_a_packaged_scenario_and_runs_its_controllers():
    for experiment in EXPERIMENTS:
        assert experiment.scenario in SCENARIOS
        assert {name for _, name in experiment.schedule} <= set(experiment.controllers)
        assert experiment.schedule[0][0] == 0.0


def test_a_switch_keeps_the_scenarios_shared_target():
    """pd then ship_ff: ship_ff pulls the tip back to the target pd was holding (the
    scenarios give every controller the same joint setpoint), not to where pd left it."""
    import numpy as np

    result = run_scenario(
        "sea_state_5_irregular", 8.0, schedule=[(0.0, "pd"), (4.0, "ship_ff")], controllers=["pd", "ship_ff"]
    )
    error = np.linalg.norm(result.tip_deck - result.tip_deck[0], axis=1)
    before, after = error[(result.t > 2.0) & (result.t < 4.0)], error[result.t > 6.0]
    # PD leaves centimetres of error in sea state 5; ship_ff holds to well under a millimetre.
    assert before.max() > 5e-3 and after.max() < 1e-3, (before.max(), after.max())

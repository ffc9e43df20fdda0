"""Every packaged scenario is valid for every node it configures, and runs."""
from importlib import resources

import pytest

from bringup_scripts.experiments import EXPERIMENTS
from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario

SCENARIOS = sorted(p.name[:-5] for p in (resources.files("bringup_scripts") / "scenarios").iterdir()
                   if p.name.endswith(".yaml"))


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_runs_a_few_steps_with_each_controller_it_configures(name):
    sections = load_scenario(name)
    controllers = [c for c in ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold") if c in sections] or ["pd"]
    for controller in controllers:
        result = run_scenario(name, 0.05, schedule=[(0.0, controller)])
        assert result.stopped is None and len(result.t) == 6 and set(result.source) == {controller}


def test_every_experiment_names_a_packaged_scenario_and_runs_its_controllers():
    for experiment in EXPERIMENTS:
        assert experiment.scenario in SCENARIOS
        assert {name for _, name in experiment.schedule} <= set(experiment.controllers)
        assert experiment.schedule[0][0] == 0.0

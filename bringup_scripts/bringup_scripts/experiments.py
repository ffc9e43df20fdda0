"""The experiments `make demo` runs: scenario, controllers, switch schedule, duration."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Experiment:
    name: str
    scenario: str
    controllers: tuple
    schedule: tuple  # ((sim time [s], controller name), ...), first entry at t = 0
    duration: float  # sim seconds


EXPERIMENTS = (
    Experiment("sea_state_5_pd_smoke", "sea_state_5_irregular", ("pd",), ((0.0, "pd"),), 10.0),
)

"""The experiments `make demo` runs: the paper's (Sec. IV, Figs. 6-9) and what goes beyond.

Each is a scenario, the controllers that run as nodes, the switch schedule and the sim
duration (the paper's 120 s).
"""

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Experiment:
    name: str
    scenario: str
    controllers: tuple
    schedule: tuple  # ((sim time [s], controller name), ...); the first at t = 0 starts active
    duration: float  # sim seconds
    # {section: {parameter: value}} set in the scenario for this experiment
    overrides: dict = field(default_factory=dict)

    @property
    def first_controller(self):
        return self.schedule[0][1]


PAPER_DURATION = 120.0

EXPERIMENTS = (
    # Figs. 6-7: regular waves, PD alone, then RLC with T_d = the wave period.
    Experiment("regular_pd", "sea_state_5_regular", ("pd",), ((0.0, "pd"),), PAPER_DURATION),
    Experiment("regular_rlc", "sea_state_5_regular", ("rlc",), ((0.0, "rlc"),), PAPER_DURATION),
    # Figs. 8-9: irregular sea state 5, PD against fixed-delay RLC.
    Experiment("irregular_pd", "sea_state_5_irregular", ("pd",), ((0.0, "pd"),), PAPER_DURATION),
    Experiment("irregular_rlc", "sea_state_5_irregular", ("rlc",), ((0.0, "rlc"),), PAPER_DURATION),
    # Beyond the paper: the period learnt on line, and ship-motion feedforward.
    Experiment(
        "irregular_adaptive_rlc",
        "sea_state_5_irregular",
        ("adaptive_rlc",),
        ((0.0, "adaptive_rlc"),),
        PAPER_DURATION,
    ),
    Experiment(
        "irregular_ship_ff", "sea_state_5_irregular", ("ship_ff",), ((0.0, "ship_ff"),), PAPER_DURATION
    ),
    Experiment(
        "irregular_ship_ff_imu",
        "sea_state_5_irregular_imu",
        ("ship_ff",),
        ((0.0, "ship_ff"),),
        PAPER_DURATION,
    ),
    # The computation delay: the paper's PD and RLC with the command acting over the step
    # of the state it answers (command_delay_steps 0), beside the default of one step.
    Experiment(
        "regular_rlc_no_delay",
        "sea_state_5_regular",
        ("rlc",),
        ((0.0, "rlc"),),
        PAPER_DURATION,
        {"/**": {"command_delay_steps": 0}},
    ),
    Experiment(
        "irregular_pd_no_delay",
        "sea_state_5_irregular",
        ("pd",),
        ((0.0, "pd"),),
        PAPER_DURATION,
        {"/**": {"command_delay_steps": 0}},
    ),
    # A controller swap mid-run, by topic, as a user would do it.
    Experiment(
        "irregular_swap_pd_to_ship_ff",
        "sea_state_5_irregular",
        ("pd", "ship_ff"),
        ((0.0, "pd"), (60.0, "ship_ff")),
        PAPER_DURATION,
    ),
)

"""The controllers' parameters: one table per law, read by its node and by `make_law`.

`dt` and `hold_damping` carry the simulator's names on purpose, so the scenario's shared
`/**` section sets the control step and the safe hold identically for simulator and
controllers. Frequencies in rad/s unless the name says Hz; angles of margins in degrees
and gains in dB because that is how loop margins are specified.
"""

from arm_dynamics_pkg.simulator_parameters import DEFAULT_COMMAND_DELAY_STEPS, MAX_COMMAND_DELAY_STEPS
from shipsim_common.parameter_spec import ParameterSpec

SHIP_SOURCES = ("odom_accel", "imu")

SAFE_HOLD = [
    ParameterSpec(
        "hold_damping",
        5.0,
        "safe command (gravity hold) damping rate [1/s]: torque G(q) - M(q) * rate * velocity, used on "
        "NaN input and by gravity_hold; must be below 1/dt",
        minimum=0.0,
        maximum=1000.0,
    ),
]

SAMPLING = [
    ParameterSpec(
        "dt",
        0.01,
        "control step [s]: the simulator step the command is held for (zero-order hold)",
        minimum=1e-4,
        maximum=0.1,
    ),
]

PD_DESIGN = [
    ParameterSpec(
        "command_delay_steps",
        DEFAULT_COMMAND_DELAY_STEPS,
        "steps of computation delay the simulator applies to a command (its parameter of the same name, "
        "shared under /**): the design's margins and learning condition are taken with it",
        minimum=0,
        maximum=MAX_COMMAND_DELAY_STEPS,
    ),
    ParameterSpec(
        "crossover_frequency",
        10.0,
        "loop gain crossover [rad/s] of every joint loop; default 10 rad/s, ten times the sea state 5 "
        "wave frequency (2 pi / 6 s) and well below a hydraulic handler's valve bandwidth",
        minimum=0.0,
        maximum=1000.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "phase_margin",
        60.0,
        "phase margin [deg] the PD is designed for (the paper: 60 deg), "
        "including the zero-order hold and command_delay_steps of computation delay",
        minimum=20.0,
        maximum=85.0,
    ),
    ParameterSpec(
        "gain_margin",
        10.0,
        "smallest gain margin [dB] accepted, upper and lower (a gain reduction that destabilises a joint "
        "the gravity stiffness makes open-loop unstable), on the exact discrete loop (the paper: 10 dB); "
        "a design below it is refused, naming the crossover_frequency or dt that meets it",
        minimum=0.0,
        maximum=60.0,
    ),
    ParameterSpec(
        "integral_time",
        0.0,
        "integral time T_i [s] of the optional integral action (Ki = Kp / T_i); 0 disables it",
        minimum=0.0,
        maximum=1e4,
    ),
]

LEARNING = [
    ParameterSpec(
        "delay_period",
        6.0,
        "RLC delay T_d [s] (Fig. 5); default 6 s, the paper's sea state 5 wave period; for adaptive_rlc "
        "the initial period estimate",
        minimum=0.0,
        maximum=120.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "q_filter_cutoff",
        5.0,
        "-3 dB frequency [Hz] of the zero-phase low-pass q of the delay loop (robustness above it)",
        minimum=0.0,
        maximum=500.0,
        min_exclusive=True,
    ),
]

FIXED_LEARNING_GAIN = ParameterSpec(
    "learning_gain",
    0.5,
    "learning gain k_r of b(s) = k_r * (inverse closed joint loop): 1 learns a periodic disturbance in one period; "
    "0.5 halves the error each period; a white non-repeating disturbance grows by 2/(2 - k_r) in variance",
    minimum=0.0,
    maximum=1.0,
    min_exclusive=True,
)
ADAPTIVE_LEARNING_GAIN = ParameterSpec(
    "learning_gain",
    1.0,
    "learning gain k_r of b(s) as for rlc; default 1: with the memory's retention (the measured periodicity rho) "
    "the learned torque is then rho times the disturbance one period ago, the best one-period predictor",
    minimum=0.0,
    maximum=1.0,
    min_exclusive=True,
)

PERIOD_TRACKING = [
    ParameterSpec(
        "period_min", 2.0, "shortest wave period [s] the estimator accepts", minimum=0.1, maximum=120.0
    ),
    ParameterSpec(
        "period_max",
        20.0,
        "longest wave period [s] the estimator accepts (sizes the memory)",
        minimum=0.1,
        maximum=120.0,
    ),
    ParameterSpec(
        "period_averaging",
        60.0,
        "time constant [s] of the running difference function the period and periodicity are taken from: "
        "longer is steadier, shorter follows a drifting sea faster",
        minimum=1.0,
        maximum=3600.0,
    ),
]

FEEDFORWARD = [
    ParameterSpec(
        "feedforward",
        True,
        "feed the measured deck motion forward (Eq. 21's M_rs q_s'' + NLT_r); "
        "false leaves computed torque with gravity on a level deck only",
    ),
]

LAW_PARAMETERS = {
    "gravity_hold": SAMPLING + SAFE_HOLD,  # dt bounds hold_damping
    "pd": SAMPLING + PD_DESIGN + SAFE_HOLD,
    "rlc": SAMPLING + PD_DESIGN + LEARNING + [FIXED_LEARNING_GAIN] + SAFE_HOLD,
    "adaptive_rlc": SAMPLING + PD_DESIGN + LEARNING + [ADAPTIVE_LEARNING_GAIN] + PERIOD_TRACKING + SAFE_HOLD,
    "ship_ff": SAMPLING + PD_DESIGN + FEEDFORWARD + SAFE_HOLD,
}

SETPOINT_FRAMES = ("none", "joint", "deck", "world")

# What every controller node adds to its law's table: the deck motion source and the
# setpoint to hold from the start (later ones come on /arm/setpoint, /arm/setpoint_joints).
NODE_PARAMETERS = [
    ParameterSpec(
        "setpoint_frame",
        "none",
        "setpoint held from the start: none (hold the measured position when activated), joint (setpoint "
        "= joint positions, rad), deck or world (setpoint = tip point x, y, z in that frame, m)",
        choices=SETPOINT_FRAMES,
    ),
    ParameterSpec(
        "setpoint",
        [0.0, 0.0, 0.0],
        "the start setpoint's numbers (see setpoint_frame)",
        minimum=-1000.0,
        maximum=1000.0,
    ),
    ParameterSpec(
        "ship_source",
        "odom_accel",
        "deck motion source: odom_accel (/ship/odom + /ship/accel, exact) or imu (/ship/imu: orientation, "
        "angular rate and specific force; no deck position, so world-frame setpoints are refused)",
        choices=SHIP_SOURCES,
    ),
    ParameterSpec(
        "imu_rate_cutoff",
        3.0,
        "imu source: cutoff [Hz] of the filter that differentiates the angular rate into angular "
        "acceleration",
        minimum=0.01,
        maximum=1000.0,
    ),
]

"""The simulator's parameters: one table read by the node and by `load_arm(params)`, and
`resolve_simulator_parameters`, the checks between them (as `resolve_law_parameters`).

`ARM_PARAMETERS` describe the mechanism (URDF, payload, gravity, friction), then the
simulation (step, integrator, initial state, timing, controllers) and the actuators
(`actuator` per joint, `hydraulic_*`).
Joint-indexed settings are named, `"shoulder=-0.6, elbow=0.4"`, so a typo in a joint
name is refused instead of shifting every value by one joint.
"""

from arm_dynamics_pkg.hydraulics.actuator import HYDRAULIC_PARAMETERS
from arm_dynamics_pkg.integrators import INTEGRATORS
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, ParameterSpec, resolve
from shipsim_common.stamps import seconds_to_ns

MODELS = ("strength_amplifier_3dof", "planar_1dof", "urdf")
MODES = ("lockstep", "real_time")
WATCHDOG_POLICIES = ("zero_torque", "hold")
DEFAULT_CONTROLLERS = "pd, rlc, adaptive_rlc, ship_ff, gravity_hold"
# One step: a controller's answer to the state at t_k cannot act before t_k+1 (docs/controllers.md).
DEFAULT_COMMAND_DELAY_STEPS = 1
# A delay beyond a few steps is no longer a computation delay but a different plant.
MAX_COMMAND_DELAY_STEPS = 10

ARM_PARAMETERS = [
    ParameterSpec(
        "model",
        "strength_amplifier_3dof",
        "arm model: the paper's 3-DOF strength amplifier (Fig. 4), its 1-DOF planar system "
        "(Fig. 3, Eq. 19), or 'urdf' for your own serial arm from urdf_path",
        choices=MODELS,
    ),
    ParameterSpec(
        "urdf_path",
        "",
        "URDF file of your own serial arm (used when model is 'urdf'); "
        "its root link is bolted to the deck frame, its joint, effort and speed limits apply",
    ),
    ParameterSpec(
        "tip_link",
        "",
        "link whose origin is the tip (payload point, tip poses, tip wrench); "
        "empty: the last link of the chain",
    ),
    ParameterSpec(
        "payload_mass",
        226.8,
        "payload at the tip in kg (default 500 lb, the paper's case)",
        minimum=0.0,
        maximum=100000.0,
    ),
    ParameterSpec(
        "payload_inertia",
        [0.0, 0.0, 0.0],
        "payload principal inertia [Ixx, Iyy, Izz] about its centre, in the tip frame, kg m^2 "
        "(default zero: a point mass as in the paper's Appendix A)",
        minimum=0.0,
        length=3,
    ),
    ParameterSpec(
        "gravity", 9.80665, "magnitude g of gravity along -z of world, m/s^2", minimum=0.0, maximum=100.0
    ),
    ParameterSpec(
        "viscous_friction",
        "",
        "joint viscous friction, 'joint=coefficient, ...' in N m s/rad "
        "(N s/m for prismatic joints); unnamed joints have none",
    ),
    ParameterSpec(
        "coulomb_friction",
        "",
        "joint Coulomb friction, 'joint=level, ...' in N m (N); unnamed joints have none",
    ),
    ParameterSpec(
        "coulomb_velocity",
        1e-3,
        "speed (rad/s) over which Coulomb friction rises to its level "
        "(tanh), so RK4 sees a smooth right-hand side",
        minimum=0.0,
        maximum=10.0,
        min_exclusive=True,
    ),
]

SIMULATION_PARAMETERS = [
    ParameterSpec(
        "dt",
        0.01,
        "integration and control step in s (the paper: 0.01 s); the grid of /clock",
        minimum=1e-5,
        maximum=1.0,
    ),
    ParameterSpec(
        "integrator",
        "rk4",
        "fixed-step integrator: RK4 (the paper's) or semi-implicit Euler",
        choices=tuple(INTEGRATORS),
    ),
    ParameterSpec(
        "initial_positions",
        "",
        "initial joint positions, 'joint=value, ...' in rad (m); unnamed joints start at 0",
    ),
    ParameterSpec(
        "initial_velocities",
        "",
        "initial joint velocities, 'joint=value, ...' in rad/s (m/s); unnamed joints start at 0",
    ),
    ParameterSpec(
        "command_delay_steps",
        DEFAULT_COMMAND_DELAY_STEPS,
        "steps between the state a command answers and the step it acts over: 1 (default) applies the "
        "command answering t_k over [t_k+1, t_k+2], as a real controller's computation takes a step; 0 "
        "applies it at once over [t_k, t_k+1]; the controllers design for the same value (shared under /**)",
        minimum=0,
        maximum=MAX_COMMAND_DELAY_STEPS,
    ),
    ParameterSpec(
        "mode",
        "lockstep",
        "lockstep: each step waits for ship motion and the active "
        "controller's command (deterministic); real_time: paced to the wall clock",
        choices=MODES,
    ),
    ParameterSpec(
        "real_time_factor",
        1.0,
        "real_time mode: simulated seconds per wall second",
        minimum=0.0,
        maximum=1000.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "command_timeout",
        0.5,
        "s without a valid command of the active controller before the "
        "watchdog policy applies (lockstep: wall time waited for an answer; both modes: the "
        "largest sim-time age of the command in force)",
        minimum=0.0,
        maximum=3600.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "resend_period",
        0.2,
        "wall s between re-sends of the state while paused (either mode) or, in lockstep, while a "
        "command is awaited (a controller that joined late gets it; re-sends repeat the same message)",
        minimum=0.001,
        maximum=60.0,
    ),
    ParameterSpec(
        "ship_motion_timeout",
        10.0,
        "lockstep: wall s to wait for the ship motion a step needs "
        "before reporting it stale on /diagnostics (the step still waits)",
        minimum=0.1,
        maximum=3600.0,
    ),
    ParameterSpec(
        "ship_motion_hold",
        1.0,
        "real_time: sim s the newest deck sample is held (zero-order hold) when the ship "
        "motion stops coming (sea_state lost); beyond it stepping stops until it is back (0: no hold)",
        minimum=0.0,
        maximum=3600.0,
    ),
    ParameterSpec(
        "watchdog_policy",
        "zero_torque",
        "without a valid command: zero torque, or hold the "
        "current joint positions by gravity compensation plus damping",
        choices=WATCHDOG_POLICIES,
    ),
    ParameterSpec(
        "hold_damping",
        5.0,
        "hold policy: damping rate in 1/s (torque -M(q) * rate * velocity)",
        minimum=0.0,
        maximum=1000.0,
    ),
    ParameterSpec(
        "controllers",
        DEFAULT_CONTROLLERS,
        "comma-separated names of the controllers whose "
        "/controllers/<name>/joint_torque the simulator listens to",
    ),
    ParameterSpec("active_controller", "pd", "controller applied at start; /arm/active_controller switches"),
    ParameterSpec(
        "start_paused",
        False,
        "publish the initial state, then wait for ~/resume (or ~/step) before "
        "stepping: lets a recorder and every controller connect first",
    ),
    ParameterSpec(
        "duration",
        0.0,
        "simulated s after which the simulator stops and exits 0; 0 runs until stopped",
        minimum=0.0,
    ),
    ParameterSpec("marker_period", 0.1, "simulated s between /arm/markers updates", minimum=0.0),
    ParameterSpec(
        "diagnostics_period",
        1.0,
        "wall s between /diagnostics reports (rejections are reported at most this often)",
        minimum=0.1,
        maximum=60.0,
    ),
]

# The actuators of the joints (arm_dynamics_pkg.hydraulics, docs/hydraulics.md).
SIMULATOR_PARAMETERS = ARM_PARAMETERS + SIMULATION_PARAMETERS + HYDRAULIC_PARAMETERS


def joint_values(name, text, joint_names):
    """`'a=1, b=2'` as {joint: float}; ParameterError naming `name` for a bad entry, an
    unknown joint or one given twice."""
    values = {}
    for entry in (e.strip() for e in text.split(",")):
        if not entry:
            continue
        joint, sep, number = (part.strip() for part in entry.partition("="))
        try:
            value = float(number)
        except ValueError:
            value = float("nan")
        if not sep or value != value or abs(value) == float("inf"):
            raise ParameterError(name, f"entry {entry!r} is not 'joint=number' (e.g. '{joint_names[0]}=0.5')")
        if joint not in joint_names:
            raise ParameterError(
                name, f"unknown joint {joint!r}; the arm's joints are {', '.join(joint_names)}"
            )
        if joint in values:
            raise ParameterError(name, f"joint {joint!r} is given twice")
        values[joint] = value
    return values


def controller_names(text):
    """The comma-separated controller list as names, refusing an empty list or a bad name."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ParameterError("controllers", "needs at least one controller name")
    for n in names:
        if not n.replace("_", "").isalnum():
            raise ParameterError("controllers", f"{n!r} is not a valid topic name part (letters, digits, _)")
    return names


def check_hold_damping(damping, dt):
    """ParameterError naming hold_damping unless damping * dt < 1 (the simulator's hold
    policy and the controllers' hold use the same damping torque).

    The damping torque -M(q) c v is computed from the state at the start of a step and
    held over it (zero-order hold), so it is explicit damping: the velocity scales by
    1 - c dt per step, which must stay in (0, 1) not to overshoot (beyond c dt = 2 it
    diverges, bang-bang at the effort limits).
    """
    if damping * dt >= 1.0:
        raise ParameterError(
            "hold_damping",
            f"{damping:g} 1/s is too high for dt = {dt:g} s: a damping held over "
            f"each step needs hold_damping < 1/dt = {1 / dt:g} 1/s",
        )


def resolve_simulator_parameters(params):
    """`params` validated for the simulator, including the checks between parameters."""
    values = resolve(SIMULATOR_PARAMETERS, params)
    check_simulator_parameters(values)
    return values


def check_simulator_parameters(values):
    """The checks between resolved simulator parameters (the node resolves each parameter
    as it declares it, then runs these): ConfigurationError or ParameterError, one line."""
    dt_ns = seconds_to_ns(values["dt"])
    if dt_ns % 2:
        raise ConfigurationError(
            f"parameter 'dt': {values['dt']!r} s is not a whole number of 2 ns "
            "(RK4's half step must fall on the integer-ns grid)"
        )
    controllers = controller_names(values["controllers"])
    if values["active_controller"] not in controllers:
        raise ParameterError(
            "active_controller",
            f"{values['active_controller']!r} is not one of the controllers: {', '.join(controllers)}",
        )
    if values["watchdog_policy"] == "hold":
        check_hold_damping(values["hold_damping"], dt_ns * 1e-9)

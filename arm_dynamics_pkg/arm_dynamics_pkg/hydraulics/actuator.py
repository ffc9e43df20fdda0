"""Hydraulic actuators of the joints: the parameter table, its defaults for the packaged
3-DOF arm, and `HydraulicActuator` (servo valve + cylinder + linkage + force loop).

More in docs/hydraulics.md (parameters and defaults).
"""

import math

from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, ParameterSpec

from arm_dynamics_pkg.hydraulics.cylinder import Cylinder
from arm_dynamics_pkg.hydraulics.force_loop import ForceLoop, bandwidth_gain
from arm_dynamics_pkg.hydraulics.linkage import PinnedLinkage, RackLinkage
from arm_dynamics_pkg.hydraulics.servo_valve import ServoValve

ACTUATOR_KINDS = ("ideal_torque", "hydraulic")
LINKAGES = ("pinned", "rack")
STATE_FIELDS = ("spool", "spool_rate", "pressure_a", "pressure_b")

# Joint-indexed sizes: "joint=value, ..."; joints not named take the packaged model's
# default below (none for other models: then every hydraulic joint must be named).
JOINT_SIZES = {
    "hydraulic_linkage": "pinned: cylinder between two pins; rack: rack-and-pinion rotary actuator",
    "hydraulic_bore": "piston diameter, m",
    "hydraulic_rod": "rod diameter, m (0: equal areas, as a rack-and-pinion's double piston)",
    "hydraulic_stroke": "stroke, m",
    "hydraulic_retracted_length": "pinned: pin-to-pin length fully retracted, m",
    "hydraulic_base_radius": "pinned: distance of the parent link's pin from the joint axis, m",
    "hydraulic_rod_radius": "pinned: distance of the child link's pin from the joint axis, m",
    "hydraulic_angle_offset": "pinned: angle between the two pin radii at q = 0, rad",
    "hydraulic_pitch_radius": "rack: pinion pitch radius, m (mid-stroke at q = 0)",
    "hydraulic_rated_flow": "valve rated flow at rated current and rated pressure drop, m^3/s",
}
# Plausible for the paper's 3-DOF munitions handler (docs/hydraulics.md derives them from
# the URDF's reach, masses and effort limits): slew by a rack and pinion (it turns +-3 rad),
# shoulder and elbow by cylinders whose stroke ends are the working range's stops.
MODEL_DEFAULTS = {
    "strength_amplifier_3dof": {
        "slew": {
            "hydraulic_linkage": "rack",
            "hydraulic_bore": 0.08,
            "hydraulic_rod": 0.0,
            "hydraulic_stroke": 0.62,
            "hydraulic_pitch_radius": 0.1,
            "hydraulic_rated_flow": 20.0 / 60000.0,
        },
        "shoulder": {
            "hydraulic_linkage": "pinned",
            "hydraulic_bore": 0.125,
            "hydraulic_rod": 0.07,
            "hydraulic_stroke": 0.56,
            "hydraulic_retracted_length": 0.73,
            "hydraulic_base_radius": 1.0,
            "hydraulic_rod_radius": 0.3,
            "hydraulic_angle_offset": 1.85,
            "hydraulic_rated_flow": 60.0 / 60000.0,
        },
        "elbow": {
            "hydraulic_linkage": "pinned",
            "hydraulic_bore": 0.1,
            "hydraulic_rod": 0.056,
            "hydraulic_stroke": 0.555,
            "hydraulic_retracted_length": 0.63,
            "hydraulic_base_radius": 0.9,
            "hydraulic_rod_radius": 0.3,
            "hydraulic_angle_offset": 1.5707963267948966,
            "hydraulic_rated_flow": 40.0 / 60000.0,
        },
    }
}


def _positive(name, default, description, maximum=None):
    return ParameterSpec(name, default, description, minimum=0.0, maximum=maximum, min_exclusive=True)


HYDRAULIC_PARAMETERS = [
    ParameterSpec(
        "actuator",
        "",
        "per joint 'joint=ideal_torque|hydraulic, ...' (or one word for every joint); "
        "unnamed joints are ideal_torque (the torque commanded is applied)",
    ),
    *[ParameterSpec(name, "", f"per joint 'joint=value, ...': {text}") for name, text in JOINT_SIZES.items()],
    _positive("hydraulic_supply_pressure", 210e5, "supply pressure, Pa absolute"),
    _positive("hydraulic_tank_pressure", 2e5, "tank (return) pressure, Pa absolute"),
    _positive("hydraulic_bulk_modulus", 1.4e9, "effective bulk modulus of oil and hoses, Pa"),
    _positive(
        "hydraulic_dead_volume", 5e-4, "oil volume of each chamber at its end of stroke (ports, hoses), m^3"
    ),
    _positive("hydraulic_rated_current", 20.0, "valve rated current, mA (the amplifier's limit)"),
    _positive("hydraulic_rated_pressure_drop", 70e5, "valve rated pressure drop over both edges, Pa"),
    _positive("hydraulic_valve_frequency", 60.0, "spool natural frequency, Hz"),
    _positive("hydraulic_valve_damping", 0.7, "spool damping ratio"),
    ParameterSpec(
        "hydraulic_valve_leakage_flow",
        8.3e-6,
        "valve centre (tare) leakage at supply pressure, m^3/s (0.5 L/min)",
        minimum=0.0,
    ),
    _positive(
        "hydraulic_laminar_transition", 2e5, "edge pressure drop below which orifice flow is laminar, Pa"
    ),
    ParameterSpec("hydraulic_internal_leakage", 2e-13, "leakage across the piston, m^3/s/Pa", minimum=0.0),
    ParameterSpec(
        "hydraulic_external_leakage", 1e-14, "leakage of each chamber to the drain, m^3/s/Pa", minimum=0.0
    ),
    ParameterSpec("hydraulic_viscous_friction", 5e3, "cylinder viscous friction, N s/m", minimum=0.0),
    ParameterSpec("hydraulic_coulomb_friction", 300.0, "cylinder Coulomb friction, N", minimum=0.0),
    _positive("hydraulic_coulomb_velocity", 1e-2, "speed over which Coulomb friction rises (tanh), m/s"),
    _positive("hydraulic_stop_stiffness", 5e7, "end-stop stiffness, N/m"),
    ParameterSpec("hydraulic_stop_damping", 5e5, "end-stop damping, N s/m", minimum=0.0),
    _positive("hydraulic_cavitation_pressure", 5e3, "absolute pressure below which oil cavitates, Pa"),
    _positive(
        "hydraulic_air_release_pressure", 1e5, "pressure scale of the oil's softening near cavitation, Pa"
    ),
    _positive("hydraulic_force_bandwidth", 10.0, "force loop bandwidth on a blocked piston, Hz"),
    ParameterSpec(
        "hydraulic_force_gain", 0.0, "force loop gain, mA/N; 0: from hydraulic_force_bandwidth", minimum=0.0
    ),
    ParameterSpec(
        "hydraulic_velocity_feedforward",
        0.0,
        "fraction of the flow-matching current fed forward from the piston speed (0: none, the "
        "valve's own flow-pressure damping stays)",
        minimum=0.0,
    ),
    ParameterSpec(
        "hydraulic_substeps",
        0,
        "RK4 sub-steps of the coupled arm and hydraulics per step; 0: automatic (the least "
        "stable count, measured at start)",
        minimum=0,
        maximum=10000,
    ),
]


def _entries(name, text, joints):
    values = {}
    for entry in (e.strip() for e in text.split(",")):
        if not entry:
            continue
        joint, sep, value = (part.strip() for part in entry.partition("="))
        if not sep or not value:
            raise ParameterError(name, f"entry {entry!r} is not 'joint=value'")
        if joint not in joints:
            raise ParameterError(name, f"unknown joint {joint!r}; the arm's joints are {', '.join(joints)}")
        if joint in values:
            raise ParameterError(name, f"joint {joint!r} is given twice")
        values[joint] = value
    return values


def actuator_kinds(params, joints):
    """The actuator of each joint, in joint order."""
    text = params["actuator"].strip()
    if text in ACTUATOR_KINDS:
        return [text] * len(joints)
    kinds = _entries("actuator", text, joints)
    for joint, kind in kinds.items():
        if kind not in ACTUATOR_KINDS:
            raise ParameterError(
                "actuator", f"joint {joint!r}: {kind!r} is not one of {', '.join(ACTUATOR_KINDS)}"
            )
    return [kinds.get(j, "ideal_torque") for j in joints]


def _joint_size(params, name, joint, joints, model):
    given = _entries(name, params[name], joints)
    if joint in given:
        value = given[joint]
    else:
        value = MODEL_DEFAULTS.get(model, {}).get(joint, {}).get(name)
        if value is None:
            raise ParameterError(
                name, f"joint {joint!r} is hydraulic and has no value (no default for model {model!r})"
            )
    if name == "hydraulic_linkage":
        if value not in LINKAGES:
            raise ParameterError(name, f"joint {joint!r}: {value!r} is not one of {', '.join(LINKAGES)}")
        return value
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not math.isfinite(number):
        raise ParameterError(name, f"joint {joint!r}: {value!r} is not a finite number")
    if name == "hydraulic_angle_offset":
        return number
    if number < 0.0 or (number == 0.0 and name != "hydraulic_rod"):
        raise ParameterError(name, f"joint {joint!r}: {number:g}; allowed: > 0")
    return number


class HydraulicActuator:
    """Valve, cylinder, linkage and force loop of one joint; `rates` is the actuator's part
    of the coupled right-hand side. State: (spool, spool rate, p_A, p_B)."""

    def __init__(self, joint, valve, cylinder, linkage, retracted_length, loop, supply, tank):
        self.joint = joint
        self.valve, self.cylinder, self.linkage, self.loop = valve, cylinder, linkage, loop
        self.retracted_length = retracted_length
        self.supply, self.tank = supply, tank
        self.area_a, self.area_b = cylinder.area_a, cylinder.area_b

    def equilibrium_pressures(self):
        """Chamber pressures with the valve centred and the piston still: each chamber's
        centre leakage from supply equals its leakage to tank and drain (linear, closed form)."""
        g = self.valve.centre_leakage
        c_i, c_e = self.cylinder.internal_leakage, self.cylinder.external_leakage
        # g (p_s - p) = g (p - p_t) + c_e (p - p_t) + c_i (p_A - p_B): symmetric, so p_A = p_B.
        del c_i
        if 2.0 * g + c_e == 0.0:
            # No leakage at all: closed chambers hold any pressure at rest; take mid-pressure.
            p = 0.5 * (self.supply + self.tank)
        else:
            p = (g * self.supply + (g + c_e) * self.tank) / (2.0 * g + c_e)
        return p, p

    def piston(self, q, qd):
        """(y, y', L, dL/dq) at joint angle q and rate qd."""
        length, arm = self.linkage.length_and_arm(q)
        return length - self.retracted_length, arm * qd, length, arm

    def rates(self, q, qd, state, torque_command, current_command):
        """(joint torque, spool', spool'', p_A', p_B', current) at this state; the current is
        `current_command` (mA) when given, else the force loop's for `torque_command`."""
        x, xd, p_a, p_b = state
        length, arm = self.linkage.length_and_arm(q)
        y = length - self.retracted_length
        yd = arm * qd
        cylinder = self.cylinder
        force = p_a * self.area_a - p_b * self.area_b
        if current_command is None:
            current = self.loop.current(torque_command / arm, force, self.area_a, self.area_b, yd)
        else:
            current = current_command
        q_pa, q_at, q_pb, q_bt = self.valve.flows(x, self.supply, self.tank, p_a, p_b)
        dp_a, dp_b = cylinder.pressure_rates(y, yd, p_a, p_b, self.tank, q_pa - q_at, q_pb - q_bt)
        net = force - cylinder.friction(yd) + cylinder.stop_force(y, yd)
        return net * arm, xd, self.valve.spool_acceleration(x, xd, current), dp_a, dp_b, current

    def power_ledger(self, q, qd, state):
        """Rates of the flow and energy ledger at this state (tests and the energy report):
        net inflow of A and B, p V' of A and B, supply power in, tank power out, edge
        losses, leakage losses, friction power, end-stop power, compression power p V p' / beta."""
        x, _, p_a, p_b = state
        length, arm = self.linkage.length_and_arm(q)
        y, yd = length - self.retracted_length, arm * qd
        c = self.cylinder
        p_s, p_t = self.supply, self.tank
        q_pa, q_at, q_pb, q_bt = self.valve.flows(x, p_s, p_t, p_a, p_b)
        internal, out_a, out_b = c.leakages(p_a, p_b, p_t)
        in_a = q_pa - q_at - internal - out_a
        in_b = q_pb - q_bt + internal - out_b
        inside = 0.0 <= y <= c.stroke
        dv_a = c.area_a * yd if inside else 0.0
        dv_b = -c.area_b * yd if inside else 0.0
        edges = q_pa * (p_s - p_a) + q_at * (p_a - p_t) + q_pb * (p_s - p_b) + q_bt * (p_b - p_t)
        leaks = internal * (p_a - p_b) + out_a * (p_a - p_t) + out_b * (p_b - p_t)
        return (
            in_a,
            in_b,
            p_a * dv_a,
            p_b * dv_b,
            p_s * (q_pa + q_pb),
            p_t * (q_at + q_bt + out_a + out_b),
            edges,
            leaks,
            c.friction(yd) * yd,
            -c.stop_force(y, yd) * yd,
            p_a * (in_a - dv_a) + p_b * (in_b - dv_b),
        )


def build_actuator(params, joint, joints, model):
    """The HydraulicActuator of `joint` from resolved simulator parameters (sizes refused
    with one line naming the parameter)."""

    def size(name):
        return _joint_size(params, name, joint, joints, model)

    supply, tank = params["hydraulic_supply_pressure"], params["hydraulic_tank_pressure"]
    if tank >= supply:
        raise ParameterError(
            "hydraulic_tank_pressure", f"{tank:g} Pa is not below the supply pressure {supply:g} Pa"
        )
    if params["hydraulic_cavitation_pressure"] >= tank:
        raise ParameterError(
            "hydraulic_cavitation_pressure",
            f"{params['hydraulic_cavitation_pressure']:g} Pa is not below the tank pressure",
        )
    bore, rod, stroke = size("hydraulic_bore"), size("hydraulic_rod"), size("hydraulic_stroke")
    if rod >= bore:
        raise ParameterError(
            "hydraulic_rod", f"joint {joint!r}: rod {rod:g} m is not smaller than the bore {bore:g} m"
        )
    kind = size("hydraulic_linkage")
    if kind == "rack":
        linkage = RackLinkage(size("hydraulic_pitch_radius"), 0.0)
        retracted = -0.5 * stroke  # L = r q: mid-stroke at q = 0
    else:
        linkage = PinnedLinkage(
            size("hydraulic_base_radius"), size("hydraulic_rod_radius"), size("hydraulic_angle_offset")
        )
        retracted = size("hydraulic_retracted_length")
    valve = ServoValve(
        rated_flow=size("hydraulic_rated_flow"),
        rated_current=params["hydraulic_rated_current"],
        rated_drop=params["hydraulic_rated_pressure_drop"],
        frequency=params["hydraulic_valve_frequency"],
        damping=params["hydraulic_valve_damping"],
        centre_leakage=params["hydraulic_valve_leakage_flow"] / (supply - tank),
        transition=params["hydraulic_laminar_transition"],
    )
    dead = params["hydraulic_dead_volume"]
    cylinder = Cylinder(
        bore=bore,
        rod=rod,
        stroke=stroke,
        dead_volume_a=dead,
        dead_volume_b=dead,
        bulk_modulus=params["hydraulic_bulk_modulus"],
        internal_leakage=params["hydraulic_internal_leakage"],
        external_leakage=params["hydraulic_external_leakage"],
        viscous_friction=params["hydraulic_viscous_friction"],
        coulomb_friction=params["hydraulic_coulomb_friction"],
        coulomb_velocity=params["hydraulic_coulomb_velocity"],
        stop_stiffness=params["hydraulic_stop_stiffness"],
        stop_damping=params["hydraulic_stop_damping"],
        cavitation_pressure=params["hydraulic_cavitation_pressure"],
        air_release_pressure=params["hydraulic_air_release_pressure"],
    )
    flow_gain = valve.gain * math.sqrt(0.5 * (supply - tank))  # m^3/s at full opening, balanced chambers
    v_a, v_b = cylinder.volumes(0.5 * stroke)
    gain = params["hydraulic_force_gain"] or bandwidth_gain(
        params["hydraulic_force_bandwidth"],
        cylinder.bulk_modulus,
        flow_gain,
        cylinder.area_a,
        cylinder.area_b,
        v_a,
        v_b,
        valve.rated_current,
    )
    loop = ForceLoop(
        gain=gain,
        velocity_feedforward=params["hydraulic_velocity_feedforward"],
        rated_current=valve.rated_current,
        flow_per_current_a=flow_gain / valve.rated_current,
        flow_per_current_b=flow_gain / valve.rated_current,
    )
    return HydraulicActuator(joint, valve, cylinder, linkage, retracted, loop, supply, tank)


def check_linkage(actuator, lower, upper, samples=2001):
    """The joint range the cylinder can reach (URDF limits within its stroke), refusing a
    stroke that misses the range or a moment arm that vanishes or turns inside it."""
    joint = actuator.joint
    qs = [lower + (upper - lower) * k / (samples - 1) for k in range(samples)]
    reach = [q for q in qs if 0.0 <= actuator.piston(q, 0.0)[0] <= actuator.cylinder.stroke]
    if not reach:
        raise ConfigurationError(
            f"parameter 'hydraulic_retracted_length': joint {joint!r}: the cylinder's stroke reaches "
            "no angle inside the joint's limits"
        )
    arms = [actuator.linkage.moment_arm(q) for q in reach]
    smallest = min(abs(a) for a in arms)
    if smallest < 1e-3 or (min(arms) < 0.0 < max(arms)):
        raise ConfigurationError(
            f"parameter 'hydraulic_angle_offset': joint {joint!r}: the mount points give a zero moment arm "
            f"inside the joint range [{reach[0]:.3g}, {reach[-1]:.3g}] rad"
        )
    return reach[0], reach[-1]

"""PD(+I) gains from the arm linearised at the setpoint, and their loop margins.

More in docs/controllers.md (controllers_pkg.pd_design).
"""

from dataclasses import dataclass

import numpy as np
from shipsim_common.threshold_search import least_passing

from controllers_pkg.discrete_loop import DESIGN_DELAY_STEPS, DiscreteLoop


def loop_delay(dt, delay_steps=DESIGN_DELAY_STEPS):
    """Delay [s] the closed form designs for: zero-order hold (T/2) plus the computation
    delay (`delay_steps` T, the simulator's command_delay_steps)."""
    return (0.5 + delay_steps) * dt


@dataclass(frozen=True)
class PdGains:
    """Matrix gains (n, n) and the scalar closed-loop rates they were built from."""

    stiffness: np.ndarray  # Kp [N·m/rad]
    damping: np.ndarray  # Kd [N·m·s/rad]
    integral: np.ndarray  # Ki [N·m/(rad·s)], zero without integral action
    rate_stiffness: float  # a [1/s²]
    rate_damping: float  # d [1/s]
    crossover_frequency: float  # ω_c [rad/s]
    delay: float  # τ [s]


@dataclass(frozen=True)
class LoopMargins:
    """One joint's loop broken with the others closed: margins and where they are."""

    phase_margin: float  # [deg]
    gain_margin: float  # [dB], inf when the phase never crosses −180°
    crossover_frequency: float  # [rad/s]
    phase_crossover_frequency: float  # [rad/s], nan when none


class DesignError(ValueError):
    """The requested margins cannot be had at the requested crossover; says why and what
    to change. `parameter` names the one to change."""

    def __init__(self, message, parameter="crossover_frequency"):
        super().__init__(message)
        self.parameter = parameter


def rate_gains(crossover, phase_margin_deg, delay, integral_time=0.0):
    """(a, d) of the closed-form design (module docstring), DesignError if infeasible:
    naming crossover_frequency when the delay alone leaves a PD no lead for the phase
    margin, integral_time when its lag is what takes the last of it."""
    integral_lag = np.arctan(1.0 / (crossover * integral_time)) if integral_time > 0.0 else 0.0
    room = np.pi / 2 - np.radians(phase_margin_deg) - crossover * delay  # lead a PD (< 90 deg) has left
    if room <= 0.0:
        limit = (np.pi / 2 - np.radians(phase_margin_deg)) / delay
        raise DesignError(
            f"a PD cannot give {phase_margin_deg:g} deg phase margin at crossover {crossover:g} rad/s with a "
            f"{delay * 1e3:g} ms loop delay (needs {np.degrees(np.pi / 2 - room):.0f} deg of lead, a PD has < 90); "
            f"use crossover_frequency < {limit:.3g} rad/s{' (less with integral action)' if integral_lag else ''} "
            f"or a smaller dt"
        )
    if integral_lag >= room:
        raise DesignError(
            f"integral_time {integral_time:g} s lags the loop {np.degrees(integral_lag):.0f} deg at crossover "
            f"{crossover:g} rad/s, and a PD has only {np.degrees(room):.0f} deg of lead left after the "
            f"{phase_margin_deg:g} deg phase margin and the {delay * 1e3:g} ms loop delay",
            "integral_time",
        )
    lead = np.radians(phase_margin_deg) + crossover * delay + integral_lag
    integral_gain = np.hypot(1.0, 1.0 / (crossover * integral_time)) if integral_time > 0.0 else 1.0
    magnitude = crossover**2 / integral_gain
    return magnitude * np.cos(lead), magnitude * np.sin(lead) / crossover


def design_pd(
    mass,
    gravity_stiffness,
    dt,
    crossover,
    phase_margin_deg,
    integral_time=0.0,
    delay_steps=DESIGN_DELAY_STEPS,
):
    """PdGains for the linearised arm (M, K_g at the setpoint), the control step `dt` and
    `delay_steps` steps of computation delay."""
    mass = np.asarray(mass, dtype=float)
    gravity_stiffness = np.asarray(gravity_stiffness, dtype=float)
    delay = loop_delay(dt, delay_steps)
    a, d = rate_gains(crossover, phase_margin_deg, delay, integral_time)
    if integral_time > 0.0:  # the series form of the module doc
        stiffness, integral = mass * (a + d / integral_time) - gravity_stiffness, mass * a / integral_time
    else:
        stiffness, integral = mass * a - gravity_stiffness, np.zeros_like(mass)
    return PdGains(stiffness, mass * d, integral, a, d, crossover, delay)


def controller_response(gains, s):
    """C(s) e^{−sτ} at the complex frequencies `s` (m,): (m, n, n)."""
    s = np.asarray(s, dtype=complex)[:, None, None]
    return (gains.stiffness + gains.damping * s + gains.integral / s) * np.exp(-s * gains.delay)


def loop_transfer(gains, mass, gravity_stiffness, s):
    """The loop matrix C(s) e^{−sτ} (M s² + K_g)^{−1} at `s` (m,): (m, n, n)."""
    s = np.asarray(s, dtype=complex)
    plant_inverse = np.asarray(mass)[None] * (s**2)[:, None, None] + np.asarray(gravity_stiffness)[None]
    return controller_response(gains, s) @ np.linalg.inv(plant_inverse)


def joint_loop(loop, joint):
    """Loop-at-a-time transfer of `joint`: L_ii − L_ir (I + L_rr)^{−1} L_ri, over the frequencies."""
    n = loop.shape[-1]
    rest = [j for j in range(n) if j != joint]
    if not rest:
        return loop[:, joint, joint]
    closed = np.linalg.solve(
        np.eye(len(rest))[None] + loop[:, rest][:, :, rest], loop[:, rest][:, :, [joint]]
    )
    return loop[:, joint, joint] - (loop[:, [joint]][:, :, rest] @ closed)[:, 0, 0]


def margins(response, omega):
    """LoopMargins of a SISO loop sampled at the increasing frequencies `omega`.

    Phase margin at the highest gain crossover; gain margin the smallest distance in dB
    from 0 dB of |L| at any −180° crossing (so a conditionally stable loop's
    gain-reduction margin counts too).
    """
    magnitude = np.abs(response)
    phase = np.unwrap(np.angle(response))
    above = magnitude >= 1.0
    crossings = np.nonzero(above[:-1] & ~above[1:])[0]
    if len(crossings) == 0:
        raise DesignError("the loop gain never crosses 1 in the analysed band")
    i = crossings[-1]
    f = (np.log(magnitude[i])) / (np.log(magnitude[i]) - np.log(magnitude[i + 1]))
    w_c = np.exp(np.log(omega[i]) + f * (np.log(omega[i + 1]) - np.log(omega[i])))
    phase_c = phase[i] + f * (phase[i + 1] - phase[i])
    phase_margin = (np.degrees(phase_c) + 180.0 + 180.0) % 360.0 - 180.0
    # −180° crossings of the (unwrapped) phase at any multiple of 360°.
    k = np.floor((phase + np.pi) / (2 * np.pi))
    jumps = np.nonzero(k[:-1] != k[1:])[0]
    gain_margin, w_180 = np.inf, np.nan
    for j in jumps:
        level = -np.pi + 2 * np.pi * max(k[j], k[j + 1])
        g = (level - phase[j]) / (phase[j + 1] - phase[j])
        log_mag = np.log(magnitude[j]) + g * (np.log(magnitude[j + 1]) - np.log(magnitude[j]))
        distance = abs(20.0 * log_mag / np.log(10.0))
        if distance < gain_margin:
            gain_margin = distance
            w_180 = np.exp(np.log(omega[j]) + g * (np.log(omega[j + 1]) - np.log(omega[j])))
    return LoopMargins(float(phase_margin), float(gain_margin), float(w_c), float(w_180))


def joint_margins_with_actuator(gains, mass, gravity_stiffness, dt, bandwidth_hz):
    """LoopMargins of each joint's loop with a first-order actuator lag w_a / (s + w_a),
    w_a = 2 pi `bandwidth_hz`, between the command and the joint (a hydraulic force loop;
    docs/hydraulics.md), on the continuous loop (the hold and the delay as e^{-s tau})."""
    omega = analysis_frequencies(gains, dt)
    s = 1j * omega
    w_a = 2.0 * np.pi * bandwidth_hz
    loop = loop_transfer(gains, mass, gravity_stiffness, s) * (w_a / (s + w_a))[:, None, None]
    return [margins(joint_loop(loop, i), omega) for i in range(loop.shape[-1])]


def analysis_frequencies(gains, dt):
    """A log grid from well below crossover to the Nyquist frequency π/T [rad/s]."""
    return np.logspace(np.log10(gains.crossover_frequency / 1e3), np.log10(np.pi / dt), 800)


def joint_margins(gains, mass, gravity_stiffness, dt):
    """LoopMargins of each joint's loop (broken at that joint, the others closed)."""
    omega = analysis_frequencies(gains, dt)
    loop = loop_transfer(gains, mass, gravity_stiffness, 1j * omega)
    return [margins(joint_loop(loop, i), omega) for i in range(loop.shape[-1])]


def _reaimed(mass, gravity_stiffness, dt, crossover, aim, integral_time, delay_steps):
    """The closed form re-aimed until the smallest loop-at-a-time phase margin of the
    coupled continuous model (the delay as e^{−(0.5 + d)sT}) is `aim` (a few iterations:
    coupling moves it by about a degree); None when it does not settle or a re-aim needs
    more lead than a PD has."""
    target = aim
    for _ in range(20):
        try:
            gains = design_pd(mass, gravity_stiffness, dt, crossover, aim, integral_time, delay_steps)
        except DesignError:
            if aim == target:
                raise
            return None  # the coupling asks more lead than a PD has: the aim is not the user's
        shortfall = target - min(m.phase_margin for m in joint_margins(gains, mass, gravity_stiffness, dt))
        if -0.05 <= shortfall <= 0.0:
            return gains
        aim += shortfall + 0.02
    return None


def exact_margins(gains, mass, gravity_stiffness, dt, delay_steps=DESIGN_DELAY_STEPS):
    """([DiscreteMargins] per joint, DiscreteMargins of the MIMO loop) on the exact discrete loop."""
    loop = DiscreteLoop(mass, gravity_stiffness, gains, dt, delay_steps)
    return [loop.joint_margins(i) for i in range(loop.n)], loop.mimo_margins()


def missed_bound(joints, mimo, phase_margin_bound, gain_margin_db):
    """The first bound the margins miss, as a phrase, or None."""
    for margin in joints + [mimo]:
        if not margin.spectral_radius < 1.0:
            return f"the closed loop is unstable (spectral radius {margin.spectral_radius:.4f})"
    for label, key, bound, unit in (
        ("phase margin", "phase_margin", phase_margin_bound, "deg"),
        ("upper gain margin", "upper_gain_margin", gain_margin_db, "dB"),
        ("lower gain margin", "lower_gain_margin", gain_margin_db, "dB"),
    ):
        worst = min(getattr(m, key) for m in joints)
        if worst < bound:
            return f"{label} {worst:.2f} {unit} < the required {bound:g} {unit}"
    return None


def design_for_margins(
    mass,
    gravity_stiffness,
    dt,
    crossover,
    phase_margin_deg,
    gain_margin_db,
    integral_time=0.0,
    phase_margin_bound=None,
    delay_steps=DESIGN_DELAY_STEPS,
    with_mimo=False,
):
    """(PdGains, [DiscreteMargins] per joint) meeting every bound on the exact discrete loop.

    The gains are the closed form aimed at `phase_margin_deg` on the continuous model
    (_reaimed); every margin is then taken on the exact discrete loop (discrete_loop):
    phase margin >= `phase_margin_bound` (default: the aim less the re-aim's 0.05 deg),
    upper and lower gain margins >= `gain_margin_db`, a stable closed loop. A phase margin
    short of its bound raises the aim (1 deg steps). At a given crossover and dt the phase
    margin fixes both PD gains, and more of it lowers both gain margins, so a missed gain
    margin is a DesignError naming the bound missed and the crossover_frequency range
    that meets every bound (or dt when none does). `with_mimo` adds the MIMO
    loop's DiscreteMargins as a third value.
    """
    bound = phase_margin_deg - 0.05 if phase_margin_bound is None else phase_margin_bound
    first_miss = None
    for aim in [phase_margin_deg] + list(np.arange(np.ceil(phase_margin_deg) + 1.0, 86.0, 1.0)):
        try:
            gains = _reaimed(mass, gravity_stiffness, dt, crossover, aim, integral_time, delay_steps)
        except DesignError:
            if first_miss is None:
                raise
            break
        if gains is None:
            miss = f"no PD reaches {aim:g} deg phase margin on every joint"
        else:
            joints, mimo = exact_margins(gains, mass, gravity_stiffness, dt, delay_steps)
            miss = missed_bound(joints, mimo, bound, gain_margin_db)
            if miss is None:
                return (gains, joints, mimo) if with_mimo else (gains, joints)
        first_miss = first_miss or miss
        if gains is not None and not miss.startswith("phase margin"):
            break  # more phase margin lowers both gain margins: only the crossover can help
    remedy = _working_crossovers(
        mass, gravity_stiffness, dt, phase_margin_deg, gain_margin_db, integral_time, bound, delay_steps
    )
    parameter = (
        "crossover_frequency"
        if remedy.startswith("use crossover")
        else "dt"
        if "use dt" in remedy
        else "gain_margin"
    )
    raise DesignError(
        f"{first_miss} at crossover_frequency {crossover:g} rad/s and dt {dt:g} s; {remedy}", parameter
    )


def _meets(mass, gravity_stiffness, dt, crossover, aim, gain_margin_db, integral_time, bound, delay_steps):
    try:
        gains = _reaimed(mass, gravity_stiffness, dt, crossover, aim, integral_time, delay_steps)
    except DesignError:
        return False
    if gains is None:
        return False
    joints, mimo = exact_margins(gains, mass, gravity_stiffness, dt, delay_steps)
    return missed_bound(joints, mimo, bound, gain_margin_db) is None


def _working_crossovers(mass, gravity_stiffness, dt, aim, gain_margin_db, integral_time, bound, delay_steps):
    """What would meet the bounds: the crossover_frequency range (on a log scan), else the
    largest dt (of a few fractions of this one) that does at this crossover."""
    case = (aim, gain_margin_db, integral_time, bound, delay_steps)
    works = [w for w in np.geomspace(0.5, 100.0, 40) if _meets(mass, gravity_stiffness, dt, w, *case)]
    if works:
        middle = works[len(works) // 2]
        return f"use crossover_frequency in [{works[0]:.3g}, {works[-1]:.3g}] rad/s (e.g. {middle:.3g})"
    for fraction in (0.8, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1):
        for crossover in np.geomspace(0.5, 100.0, 12):
            if _meets(mass, gravity_stiffness, fraction * dt, crossover, *case):
                return (
                    f"no crossover_frequency in [0.5, 100] rad/s meets them at this dt: use dt <= "
                    f"{fraction * dt:g} s (with crossover_frequency {crossover:.3g} rad/s) or a lower gain_margin"
                )
    extra = ", or lengthen integral_time" if integral_time > 0.0 else ""
    return f"no crossover_frequency in [0.5, 100] rad/s meets them even at dt/10: lower gain_margin{extra}"


def meets_margins_decoupled(
    dt, crossover, phase_margin_deg, gain_margin_db, integral_time, delay_steps=DESIGN_DELAY_STEPS
):
    """Whether design_for_margins succeeds on the decoupled joint loop (unit double
    integrator: what the closed form designs every joint for, coupling aside)."""
    unit = np.eye(1)
    try:
        design_for_margins(
            unit,
            0.0 * unit,
            dt,
            crossover,
            phase_margin_deg,
            gain_margin_db,
            integral_time,
            delay_steps=delay_steps,
        )
    except DesignError:
        return False
    return True


def minimum_integral_time(
    dt, crossover, phase_margin_deg, gain_margin_db, longest=1e4, delay_steps=DESIGN_DELAY_STEPS
):
    """The shortest T_i [s] (to 0.1 %, rounded up) with which the decoupled joint loop meets
    both margins (meets_margins_decoupled), None when none up to `longest` does.

    Shorter T_i only adds lag and low-frequency gain, so feasibility is taken as monotone
    in T_i (as it is on a scan of the defaults) and bisected from the closed form's bound,
    where the integral lag takes all the lead a PD has left (infeasible there).
    """
    room = np.pi / 2 - np.radians(phase_margin_deg) - crossover * loop_delay(dt, delay_steps)
    if room <= 0.0:
        return None
    return least_passing(
        lambda t_i: meets_margins_decoupled(
            dt, crossover, phase_margin_deg, gain_margin_db, t_i, delay_steps
        ),
        1.0 / (crossover * np.tan(room)),
        ceiling=longest,
    )

"""PD(+I) gains from the arm linearised at the setpoint, and their loop margins.

More in docs/controllers.md (controllers_pkg.pd_design).
"""

from dataclasses import dataclass

import numpy as np
from shipsim_common.threshold_search import least_passing


def loop_delay(dt):
    """Delay [s] the design assumes: zero-order hold (T/2) plus one computation step (T)."""
    return 1.5 * dt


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


def design_pd(mass, gravity_stiffness, dt, crossover, phase_margin_deg, integral_time=0.0):
    """PdGains for the linearised arm (M, K_g at the setpoint) and the control step `dt`."""
    mass = np.asarray(mass, dtype=float)
    gravity_stiffness = np.asarray(gravity_stiffness, dtype=float)
    delay = loop_delay(dt)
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


def analysis_frequencies(gains, dt):
    """A log grid from well below crossover to the Nyquist frequency π/T [rad/s]."""
    return np.logspace(np.log10(gains.crossover_frequency / 1e3), np.log10(np.pi / dt), 800)


def joint_margins(gains, mass, gravity_stiffness, dt):
    """LoopMargins of each joint's loop (broken at that joint, the others closed)."""
    omega = analysis_frequencies(gains, dt)
    loop = loop_transfer(gains, mass, gravity_stiffness, 1j * omega)
    return [margins(joint_loop(loop, i), omega) for i in range(loop.shape[-1])]


def design_for_margins(
    mass, gravity_stiffness, dt, crossover, phase_margin_deg, gain_margin_db, integral_time=0.0
):
    """(PdGains, [LoopMargins]) whose every joint loop has at least the requested margins.

    The closed form is corrected by re-aiming its phase margin until the smallest
    loop-at-a-time phase margin of the coupled model meets the request (a few
    iterations: coupling moves it by about a degree). DesignError when no design at
    this crossover gives `phase_margin_deg` and `gain_margin_db`.
    """
    aim = phase_margin_deg
    for _ in range(20):
        gains = design_pd(mass, gravity_stiffness, dt, crossover, aim, integral_time)
        result = joint_margins(gains, mass, gravity_stiffness, dt)
        shortfall = phase_margin_deg - min(m.phase_margin for m in result)
        if -0.05 <= shortfall <= 0.0:
            break
        aim += shortfall + 0.02
    else:
        raise DesignError(
            f"no PD reaches {phase_margin_deg:g} deg phase margin on every joint at crossover "
            f"{crossover:g} rad/s; lower crossover_frequency"
        )
    worst = min(m.gain_margin for m in result)
    if worst < gain_margin_db:
        # Integral action lowers the gain margin at low frequency (the loop is conditionally
        # stable with it), so a longer T_i is a remedy too.
        remedy = ", or lengthen integral_time" if integral_time > 0.0 else ""
        raise DesignError(
            f"gain margin {worst:.1f} dB < the required {gain_margin_db:g} dB at crossover "
            f"{crossover:g} rad/s; lower crossover_frequency or dt{remedy}"
        )
    return gains, result


def meets_margins_decoupled(dt, crossover, phase_margin_deg, gain_margin_db, integral_time):
    """Whether design_for_margins succeeds on the decoupled joint loop (unit double
    integrator: what the closed form designs every joint for, coupling aside)."""
    unit = np.eye(1)
    try:
        design_for_margins(unit, 0.0 * unit, dt, crossover, phase_margin_deg, gain_margin_db, integral_time)
    except DesignError:
        return False
    return True


def minimum_integral_time(dt, crossover, phase_margin_deg, gain_margin_db, longest=1e4):
    """The shortest T_i [s] (to 0.1 %, rounded up) with which the decoupled joint loop meets
    both margins (meets_margins_decoupled), None when none up to `longest` does.

    Shorter T_i only adds lag and low-frequency gain, so feasibility is taken as monotone
    in T_i (as it is on a scan of the defaults) and bisected from the closed form's bound,
    where the integral lag takes all the lead a PD has left (infeasible there).
    """
    room = np.pi / 2 - np.radians(phase_margin_deg) - crossover * loop_delay(dt)
    if room <= 0.0:
        return None
    return least_passing(
        lambda t_i: meets_margins_decoupled(dt, crossover, phase_margin_deg, gain_margin_db, t_i),
        1.0 / (crossover * np.tan(room)),
        ceiling=longest,
    )

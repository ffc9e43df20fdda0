"""`pd_design`: the PD gains at a setpoint and the loop margins of every joint.

The arm is the simulator's (same parameter names: --model, --payload-mass, ...), the
design the pd controller's (--dt, --crossover-frequency, --phase-margin, ...), so the
printed gains are the ones the pd node uses at that setpoint.
"""

import argparse
import sys

import numpy as np
from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.simulator_parameters import ARM_PARAMETERS
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError

from controllers_pkg.laws import resolve_law_parameters
from controllers_pkg.controller_parameters import PD_DESIGN, SAMPLING
from controllers_pkg.pd_design import DesignError, joint_margins, joint_margins_with_actuator
from controllers_pkg.setpoint_linearisation import DRIFT_ALLOWANCE, REDESIGN_DISTANCE, SetpointLinearisation
from controllers_pkg.setpoints import Setpoint, SetpointRefused, SetpointResolver

_ARM_OPTIONS = ("model", "urdf_path", "tip_link", "payload_mass", "payload_inertia", "gravity")


def _add_options(parser, specs):
    for spec in specs:
        kind = spec.kind
        options = dict(
            default=spec.default,
            help=f"{spec.description} (allowed: {spec.allowed()}; default: {spec.default})",
        )
        if kind is list:
            options.update(type=float, nargs=spec.length or "+")
        else:
            options.update(type=kind)
        parser.add_argument("--" + spec.name.replace("_", "-"), dest=spec.name, **options)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="pd_design",
        description="Design the pd controller's gains from the arm linearised at a setpoint (mass matrix M(q*) and "
        "gravity stiffness dG/dq at q*) and print every loop margin on the exact discrete loop (zero-order "
        "hold, one step of computation delay): per joint with the others closed and for the MIMO loop, the "
        "phase margin, upper and lower gain margins (a gain reduction destabilises an open-loop unstable "
        "joint), delay margin, the closed-loop spectral radius, and which margin limits each joint.",
        epilog="Example: pd_design --payload-mass 226.8 --joint-target 0 0.3 0.2 --crossover-frequency 10",
    )
    target = parser.add_mutually_exclusive_group()
    target.add_argument(
        "--joint-target",
        type=float,
        nargs="+",
        metavar="RAD",
        help="setpoint as joint positions [rad], one per joint (default: all zero)",
    )
    target.add_argument(
        "--tip",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="setpoint as a tip point in the deck frame [m] (solved by inverse kinematics)",
    )
    _add_options(parser, [spec for spec in ARM_PARAMETERS if spec.name in _ARM_OPTIONS])
    _add_options(parser, SAMPLING + PD_DESIGN)
    parser.add_argument(
        "--actuator-bandwidth",
        type=float,
        default=0.0,
        metavar="HZ",
        help="also print the margins with a first-order actuator lag of this bandwidth between command and "
        "joint (a hydraulic joint's force loop: the simulator's hydraulic_force_bandwidth, whose default is 10 Hz); "
        "default 0: ideal torque only",
    )
    return parser


def _setpoint(args, arm):
    if args.tip is not None:
        return SetpointResolver(arm).request(Setpoint("deck", args.tip), np.zeros(len(arm.joint_names)))
    target = np.zeros(len(arm.joint_names)) if args.joint_target is None else np.array(args.joint_target)
    return SetpointResolver(arm).request(Setpoint("joint", target), target)


def _db(value):
    return f"{value:.2f}" if np.isfinite(value) else "none"


def report(arm, target, design, params):
    """The printed design: setpoint, loop rates, gains, every margin per joint and MIMO."""
    gains = design.gains
    lines = [
        f"pd design at q* = {np.round(target, 4).tolist()} rad, dt = {params['dt']:g} s, "
        f"loop delay {gains.delay * 1e3:g} ms (zero-order hold T/2 + command_delay_steps "
        f"{params['command_delay_steps']} x T)",
        f"closed joint loop: a = {gains.rate_stiffness:.4g} 1/s^2, d = {gains.rate_damping:.4g} 1/s "
        f"(Kp = M a - dG/dq, Kd = M d), crossover {gains.crossover_frequency:g} rad/s",
        f"aimed at {params['phase_margin'] + DRIFT_ALLOWANCE:g} deg so that {params['phase_margin']:g} deg holds "
        f"while the target stays within {REDESIGN_DISTANCE:g} rad of q* (gains kept there)",
        f"margins on the exact discrete loop (zero-order hold, {params['command_delay_steps']} step(s) of "
        f"computation delay), each joint's loop broken with the others closed; bounds: phase >= "
        f"{params['phase_margin']:g} deg, upper and lower gain >= {params['gain_margin']:g} dB",
        f"closed-loop spectral radius {design.mimo_margins.spectral_radius:.4f} (< 1: stable)",
        "",
        f"{'joint':<10}{'Kp_ii N m/rad':>14}{'Kd_ii N m s/rad':>16}{'crossover rad/s':>16}"
        f"{'phase deg':>10}{'upper dB':>9}{'at rad/s':>10}{'lower dB':>9}{'at rad/s':>10}"
        f"{'delay ms':>9}  limiting",
    ]
    rows = [(name, margin, i) for i, (name, margin) in enumerate(zip(arm.joint_names, design.margins))]
    rows.append(("MIMO", design.mimo_margins, None))
    for name, margin, i in rows:
        kp = f"{gains.stiffness[i, i]:.5g}" if i is not None else "-"
        kd = f"{gains.damping[i, i]:.5g}" if i is not None else "-"
        lines.append(
            f"{name:<10}{kp:>14}{kd:>16}{margin.crossover_frequency:>16.4g}{margin.phase_margin:>10.2f}"
            f"{_db(margin.upper_gain_margin):>9}{margin.upper_frequency:>10.4g}"
            f"{_db(margin.lower_gain_margin):>9}{margin.lower_frequency:>10.4g}"
            f"{margin.delay_margin * 1e3:>9.1f}  {margin.limiting(params['phase_margin'], params['gain_margin'])}"
        )
    lines += [
        "",
        "Kp [N m/rad] =",
        np.array2string(gains.stiffness, precision=5),
        "Kd [N m s/rad] =",
        np.array2string(gains.damping, precision=5),
    ]
    if params["integral_time"] > 0.0:
        lines += ["Ki [N m/(rad s)] =", np.array2string(gains.integral, precision=5)]
    return "\n".join(lines)


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        arm = load_arm({name: getattr(args, name) for name in _ARM_OPTIONS})
        params = resolve_law_parameters(
            "pd", {spec.name: getattr(args, spec.name) for spec in SAMPLING + PD_DESIGN}
        )
        target = _setpoint(args, arm)
        design = SetpointLinearisation(arm, params)
        design.design_for(target)
    except (ParameterError, ConfigurationError, SetpointRefused, DesignError) as error:
        print(f"pd_design: {error}", file=sys.stderr)
        return 2
    if not (args.actuator_bandwidth >= 0.0 and np.isfinite(args.actuator_bandwidth)):
        print(
            f"pd_design: --actuator-bandwidth {args.actuator_bandwidth!r}: allowed a finite number >= 0 Hz",
            file=sys.stderr,
        )
        return 2
    text = report(arm, target, design, params)
    if args.actuator_bandwidth > 0.0:
        try:
            text += "\n\n" + actuator_report(arm, design, params, args.actuator_bandwidth)
        except DesignError as error:
            print(f"pd_design: with the actuator lag: {error}", file=sys.stderr)
            return 2
    print(text)
    return 0


def actuator_report(arm, design, params, bandwidth_hz):
    """The margins of each joint (others closed) on the continuous loop, ideal torque and
    with a first-order actuator lag of `bandwidth_hz`, side by side."""
    gains, dt = design.gains, params["dt"]
    ideal = joint_margins(gains, design.mass, design.stiffness, dt)
    lagged = joint_margins_with_actuator(gains, design.mass, design.stiffness, dt, bandwidth_hz)
    lines = [
        f"with a first-order actuator lag at {bandwidth_hz:g} Hz (continuous loop, hold and delay as e^(-s tau)):",
        f"{'joint':<10}{'phase deg':>10}{'gain dB':>9}{'crossover rad/s':>16}{'  with the actuator:':<21}"
        f"{'phase deg':>10}{'gain dB':>9}{'crossover rad/s':>16}",
    ]
    for name, a, b in zip(arm.joint_names, ideal, lagged):
        lines.append(
            f"{name:<10}{a.phase_margin:>10.2f}{_db(a.gain_margin):>9}{a.crossover_frequency:>16.4g}{'':<21}"
            f"{b.phase_margin:>10.2f}{_db(b.gain_margin):>9}{b.crossover_frequency:>16.4g}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())

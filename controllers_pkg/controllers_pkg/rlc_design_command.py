"""`rlc_design`: the RLC's learning condition at a setpoint, and its plot over frequency.

The arm and the PD design take the options of `pd_design`; the learning ones are the rlc
controller's (--q-filter-cutoff, --learning-gain, ...).
"""

import argparse
import os
import sys

import numpy as np
from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.simulator_parameters import ARM_PARAMETERS
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError

from controllers_pkg.controller_parameters import FIXED_LEARNING_GAIN, LEARNING, PD_DESIGN, SAMPLING
from controllers_pkg.design_command import _ARM_OPTIONS, _add_options, _setpoint
from controllers_pkg.discrete_loop import (
    DiscreteLoop,
    largest_converging,
    learning_condition,
    learning_spectrum,
)
from controllers_pkg.laws import resolve_law_parameters
from controllers_pkg.pd_design import DesignError
from controllers_pkg.setpoint_linearisation import SetpointLinearisation
from controllers_pkg.setpoints import SetpointRefused

_LAW_SPECS = (
    SAMPLING
    + PD_DESIGN
    + [spec for spec in LEARNING if spec.name == "q_filter_cutoff"]
    + [FIXED_LEARNING_GAIN]
)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="rlc_design",
        description="Check the rlc controller's learning condition at a setpoint: the largest over frequency of "
        "sigma_max[Q(I - B H)], Q the zero-phase q filter, B the learning filter, H the exact discrete closed "
        "PD loop of the arm linearised there (zero-order hold, one step of computation delay), the factor the "
        "learned error is multiplied by each period (Srinivasan & Shaw's regeneration spectrum). Below 1 "
        "learning converges; prints it, its margin to 1 and the largest q_filter_cutoff that converges.",
        epilog="Example: rlc_design --joint-target 0 0.3 0.2 --q-filter-cutoff 20 --output plots",
    )
    target = parser.add_mutually_exclusive_group()
    target.add_argument(
        "--joint-target", type=float, nargs="+", metavar="RAD", help="setpoint [rad] per joint"
    )
    target.add_argument(
        "--tip", type=float, nargs=3, metavar=("X", "Y", "Z"), help="setpoint as a deck-frame tip point [m]"
    )
    parser.add_argument(
        "--output", metavar="DIR", help="also plot the condition over frequency to DIR/rlc_condition.png"
    )
    _add_options(parser, [spec for spec in ARM_PARAMETERS if spec.name in _ARM_OPTIONS])
    _add_options(parser, _LAW_SPECS)
    return parser


def _plot(omega, spectrum, params, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4))
    axes.plot(omega / (2 * np.pi), spectrum, label=f"q_filter_cutoff {params['q_filter_cutoff']:g} Hz")
    axes.axhline(1.0, color="k", linestyle="--", linewidth=0.8, label="convergence limit")
    axes.set_xlabel("frequency [Hz]")
    axes.set_ylabel("sigma_max[Q(I - B H)]")
    axes.set_title(
        f"RLC learning condition, learning_gain {params['learning_gain']:g}, dt {params['dt']:g} s"
    )
    axes.grid(True, alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        arm = load_arm({name: getattr(args, name) for name in _ARM_OPTIONS})
        given = {spec.name: getattr(args, spec.name) for spec in _LAW_SPECS}
        params = resolve_law_parameters(
            "pd", {k: v for k, v in given.items() if k in {s.name for s in SAMPLING + PD_DESIGN}}
        )
        params.update(q_filter_cutoff=args.q_filter_cutoff, learning_gain=args.learning_gain)
        if not 0.0 < args.q_filter_cutoff <= 0.5 / params["dt"]:
            raise ParameterError(
                "q_filter_cutoff", f"{args.q_filter_cutoff:g} Hz outside (0, {0.5 / params['dt']:g}] Hz"
            )
        if not 0.0 < args.learning_gain <= 1.0:
            raise ParameterError("learning_gain", f"{args.learning_gain:g} outside (0, 1]")
        target = _setpoint(args, arm)
        design = SetpointLinearisation(arm, params)
        design.design_for(target)
    except (ParameterError, ConfigurationError, SetpointRefused, DesignError) as error:
        print(f"rlc_design: {error}", file=sys.stderr)
        return 2
    delay_steps = params["command_delay_steps"]
    loop = DiscreteLoop(design.mass, design.stiffness, design.gains, params["dt"], delay_steps)
    cutoff, gain = params["q_filter_cutoff"], params["learning_gain"]
    omega, spectrum = learning_spectrum(loop, cutoff, gain)
    condition = float(spectrum.max())
    worst = omega[int(np.argmax(spectrum))] / (2 * np.pi)
    largest = largest_converging(lambda c: learning_condition(loop, c, gain), 0.5 / params["dt"], 0.05)
    print(
        f"rlc learning condition at q* = {np.round(target, 4).tolist()} rad, dt = {params['dt']:g} s, "
        f"{delay_steps} step(s) of computation delay, learning_gain {gain:g}, q_filter_cutoff {cutoff:g} Hz"
    )
    verdict = "converges" if condition < 1.0 else "DIVERGES"
    print(
        f"max sigma_max[Q(I - B H)] = {condition:.4f} at {worst:.3g} Hz: {verdict} (margin {1.0 - condition:+.4f})"
    )
    print(
        f"at the wave frequencies (< 0.5 Hz) it is {spectrum[omega < np.pi].max():.4f} (1 - learning_gain = {1 - gain:g})"
    )
    print(
        "largest q_filter_cutoff that converges: "
        + (f"{largest:g} Hz" if largest is not None else "none")
        + f" (Nyquist {0.5 / params['dt']:g} Hz)"
    )
    if args.output:
        os.makedirs(args.output, exist_ok=True)
        path = os.path.join(args.output, "rlc_condition.png")
        _plot(omega, spectrum, params, path)
        print(f"plot: {path}")
    return 0 if condition < 1.0 else 1


if __name__ == "__main__":
    raise SystemExit(main())

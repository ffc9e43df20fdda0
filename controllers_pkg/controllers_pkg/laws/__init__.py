"""The control laws and their registry: `make_law(name, params, arm)` builds one.

base.ControlLaw is the contract every law keeps; one module per law (pd, rlc, adaptive_rlc,
ship_ff, gravity_hold). `params` uses the controller node's parameter names
(controller_parameters.LAW_PARAMETERS[name]); missing ones take their defaults, a bad one raises
ParameterError naming it and its allowed range.
"""

from collections.abc import Mapping
from typing import Any

import numpy as np
from arm_dynamics_pkg.arm import Arm
from arm_dynamics_pkg.simulator_parameters import check_hold_damping
from shipsim_common.parameter_spec import ParameterError, ParameterSpec, resolve

from controllers_pkg.laws.adaptive_rlc import AdaptiveRepetitiveLearningLaw
from controllers_pkg.laws.base import ControlLaw
from controllers_pkg.laws.gravity_hold import GravityHoldLaw
from controllers_pkg.laws.pd import PdLaw
from controllers_pkg.laws.rlc import RepetitiveLearningLaw
from controllers_pkg.laws.ship_ff import ShipFeedforwardLaw
from controllers_pkg.controller_parameters import LAW_PARAMETERS
from controllers_pkg.pd_design import (
    DesignError,
    design_for_margins,
    loop_delay,
    meets_margins_decoupled,
    minimum_integral_time,
    rate_gains,
)
from controllers_pkg.repetitive_learning import decoupled_loop, learning_refusal, shortest_delay
from controllers_pkg.setpoint_linearisation import DRIFT_ALLOWANCE

__all__ = [
    "CONTROLLER_NAMES",
    "AdaptiveRepetitiveLearningLaw",
    "ControlLaw",
    "GravityHoldLaw",
    "PdLaw",
    "RepetitiveLearningLaw",
    "ShipFeedforwardLaw",
    "law_parameters",
    "make_law",
    "resolve_law_parameters",
]

CONTROLLER_NAMES = ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold")

_LAWS = {
    law.name: law
    for law in (
        PdLaw,
        RepetitiveLearningLaw,
        AdaptiveRepetitiveLearningLaw,
        ShipFeedforwardLaw,
        GravityHoldLaw,
    )
}


def law_parameters(name: str) -> list[ParameterSpec]:
    """The ParameterSpec table of controller `name`; ValueError for an unknown name."""
    if name not in _LAWS:
        raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLER_NAMES)}")
    return LAW_PARAMETERS[name]


def resolve_law_parameters(name: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """`params` validated for controller `name`, including the checks between parameters."""
    values = resolve(law_parameters(name), params)
    check_hold_damping(values["hold_damping"], values["dt"])
    if "crossover_frequency" in values:
        _check_design(values)
    if "q_filter_cutoff" in values:
        _check_learning(values)
    return values


def _check_design(values):
    """ParameterError naming the parameter to change when the closed-form design does not exist."""
    crossover, margin, dt = values["crossover_frequency"], values["phase_margin"], values["dt"]
    delay_steps = values["command_delay_steps"]
    try:
        rate_gains(crossover, margin, loop_delay(dt, delay_steps), values["integral_time"])
    except DesignError as error:
        advice = _integral_time_advice(values) if error.parameter == "integral_time" else ""
        raise ParameterError(error.parameter, f"{error}{advice}") from None
    # Every margin on the exact discrete loop of a decoupled joint (unit mass, no gravity
    # stiffness): what holds for any arm before its setpoint is known. The arm's own loop
    # (its gravity stiffness sets the lower gain margin) is checked when the law designs.
    unit = np.eye(1)
    try:
        design_for_margins(
            unit,
            0.0 * unit,
            dt,
            crossover,
            margin,
            values["gain_margin"],
            values["integral_time"],
            margin,
            delay_steps=delay_steps,
        )
    except DesignError as error:
        if values["integral_time"] > 0.0 and not meets_margins_decoupled(
            dt, crossover, margin, values["gain_margin"], 0.0, delay_steps
        ):
            raise ParameterError(error.parameter, str(error)) from None
        if values["integral_time"] > 0.0:
            raise ParameterError("integral_time", f"{error}{_integral_time_advice(values)}") from None
        raise ParameterError(error.parameter, str(error)) from None


def _integral_time_advice(values):
    """What integral_time would do, for a design its lag makes infeasible."""
    dt, crossover, gain_margin = values["dt"], values["crossover_frequency"], values["gain_margin"]
    delay_steps = values["command_delay_steps"]
    # ship_ff is designed on the decoupled loop at the phase margin itself, the setpoint-
    # linearised laws DRIFT_ALLOWANCE above it (with the arm's coupling): the longer of the
    # two minima serves ship_ff and is a lower bound for the others.
    aims = (values["phase_margin"], values["phase_margin"] + DRIFT_ALLOWANCE)
    minima = [minimum_integral_time(dt, crossover, aim, gain_margin, delay_steps=delay_steps) for aim in aims]
    if None not in minima:
        return (
            f"; use integral_time >= {max(minima):g} s (the least the decoupled joint loop takes; the arm's "
            f"gravity stiffness at a setpoint can need more) or 0 (no integral action)"
        )
    if all(meets_margins_decoupled(dt, crossover, aim, gain_margin, 0.0, delay_steps) for aim in aims):
        return "; no integral_time meets the margins here: use 0 (no integral action)"
    return "; not even a PD without integral action meets the margins here: lower crossover_frequency"


def _check_learning(values):
    dt, cutoff = values["dt"], values["q_filter_cutoff"]
    if cutoff > 0.5 / dt:
        raise ParameterError(
            "q_filter_cutoff",
            f"{cutoff:g} Hz is above the Nyquist frequency {0.5 / dt:g} Hz of dt = {dt:g} s",
        )
    problem = learning_refusal(decoupled_loop(values), cutoff, values["learning_gain"])
    if problem is not None:
        raise ParameterError(*problem)
    shortest = shortest_delay(cutoff, dt)
    low, high = values.get("period_min", shortest), values.get("period_max", float("inf"))
    if "period_min" in values and low < shortest:
        raise ParameterError(
            "period_min",
            f"{low:g} s is shorter than the delay loop supports at this "
            f"q_filter_cutoff and dt ({shortest:g} s)",
        )
    if high < low:
        raise ParameterError("period_max", f"{high:g} s is below period_min = {low:g} s")
    if not low <= values["delay_period"] <= high:
        raise ParameterError(
            "delay_period",
            f"{values['delay_period']:g} s outside [{low:g}, {high:g}] s "
            f"(period_min, period_max and the q filter's support)",
        )


def make_law(name: str, params: Mapping[str, Any], arm: Arm) -> ControlLaw:
    """The ControlLaw `name` (one of CONTROLLER_NAMES) for `arm` with `params`."""
    values = resolve_law_parameters(name, params)
    return _LAWS[name](arm, values)

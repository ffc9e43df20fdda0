"""The repetitive learning memory of the paper's Fig. 5, discretised.

More in docs/controllers.md (controllers_pkg.repetitive_learning).
"""

import math
from operator import mul

import numpy as np

from controllers_pkg.delay_line import DelayLine
from controllers_pkg.discrete_loop import DiscreteLoop, largest_converging, learning_condition

# The smallest q_filter_cutoff [Hz] searched for one that converges.
_SMALLEST_CUTOFF = 0.05


def decoupled_loop(values):
    """The exact discrete loop of a decoupled joint (unit mass, no gravity stiffness) with
    the gains of the pd design for `values` (the law's parameters): the loop the learning
    condition is checked on before the arm's setpoint is known."""
    from controllers_pkg.pd_design import design_pd
    from controllers_pkg.setpoint_linearisation import DRIFT_ALLOWANCE

    unit = np.eye(1)
    gains = design_pd(
        unit,
        0.0 * unit,
        values["dt"],
        values["crossover_frequency"],
        values["phase_margin"] + DRIFT_ALLOWANCE,
        values["integral_time"],
        values["command_delay_steps"],
    )
    return DiscreteLoop(unit, 0.0 * unit, gains, values["dt"], values["command_delay_steps"])


def learning_refusal(loop, cutoff_hz, learning_gain, condition=None):
    """None when the learning converges on `loop` (max over ω of σ_max[Q(I − B·H)] < 1,
    `condition` when already computed), else (parameter, one-line reason with the largest
    q_filter_cutoff that converges)."""
    if condition is None:
        condition = learning_condition(loop, cutoff_hz, learning_gain)
    if condition < 1.0:
        return None
    reason = (
        f"{cutoff_hz:g} Hz makes the learning diverge: max over frequency of sigma_max[Q(I - B H)] = "
        f"{condition:.3f} >= 1 on the discrete closed loop (learning_gain {learning_gain:g}, dt {loop.dt:g} s)"
    )
    largest = largest_converging(
        lambda c: learning_condition(loop, c, learning_gain), cutoff_hz, _SMALLEST_CUTOFF
    )
    if largest is not None:
        return "q_filter_cutoff", f"{reason}; the largest q_filter_cutoff that converges is {largest:g} Hz"
    gain = largest_converging(lambda k: learning_condition(loop, cutoff_hz, k), learning_gain, 1e-3)
    if gain is not None:
        return "learning_gain", f"{reason}; the largest learning_gain that converges is {gain:g}"
    return (
        "q_filter_cutoff",
        f"{reason}; no q_filter_cutoff or learning_gain converges: lower crossover_frequency",
    )


def q_filter_weights(cutoff_hz, dt):
    """Weights g_−K … g_K of the zero-phase Gaussian low-pass with its −3 dB point at
    `cutoff_hz`: |q(ω)| = exp(−ω²σ²/2) with σ = √(ln 2)/(2π f_c), truncated at ±3σ."""
    sigma = np.sqrt(np.log(2.0)) / (2.0 * np.pi * cutoff_hz) / dt  # in samples
    half_width = int(np.ceil(3.0 * sigma))
    j = np.arange(-half_width, half_width + 1)
    weights = np.exp(-0.5 * (j / sigma) ** 2) if sigma > 0 else np.ones(1)
    return weights / weights.sum()


def shortest_delay(cutoff_hz, dt):
    """The shortest T_d [s] the memory supports: the q filter's half support plus the
    samples its interpolation and the central differences of b look ahead."""
    return ((len(q_filter_weights(cutoff_hz, dt)) - 1) // 2 + 3) * dt


class RepetitiveMemory:
    """w[n] = Σ_j g_j r(n − N + j), r[k] = w[k] + b{e}[k], N = T_d / dt (real)."""

    def __init__(self, joint_count, dt, max_delay, q_cutoff_hz, learning_gain):
        self.dt = dt
        self.learning_gain = learning_gain
        self._weights = q_filter_weights(q_cutoff_hz, dt)
        self._half_width = (len(self._weights) - 1) // 2
        # Linear interpolation at fraction f: (1 − f)·[g, 0] + f·[0, g] over r[i0 − K … i0 + K + 1].
        self._kernel_0 = np.append(self._weights, 0.0)
        self._kernel_step = np.insert(self._weights, 0, 0.0) - self._kernel_0
        self.min_delay = shortest_delay(q_cutoff_hz, dt)
        if max_delay < self.min_delay:
            raise ValueError(
                f"delay {max_delay:g} s is shorter than the q filter's support "
                f"({self.min_delay:g} s at this cutoff and dt)"
            )
        self._memory = DelayLine(int(np.ceil(max_delay / dt)) + self._half_width + 4, joint_count)
        self.max_delay = max_delay
        self._joint_count = joint_count
        self._filter_rows = [[0.0] * (3 * joint_count)] * joint_count  # b before set_learning_filter: 0
        self._errors = [0.0] * (3 * joint_count)  # e[n], e[n−1], e[n−2] after a step
        self._output = np.zeros(joint_count)  # w[n−1]
        self._fraction = self._kernel = None  # the interpolation kernel of the last fraction

    def set_learning_filter(self, mass, damping, stiffness):
        """b(s) = k_r (M s² + K_d s + K) with K = K_p + K_g: the closed joint loop it inverts."""
        mass = self.learning_gain * np.asarray(mass) / self.dt**2
        damping = self.learning_gain * np.asarray(damping) / (2.0 * self.dt)
        stiffness = self.learning_gain * np.asarray(stiffness)
        # b{e}[n−1] = M (e[n] − 2e[n−1] + e[n−2]) + D (e[n] − e[n−2]) + K e[n−1], one row per joint
        # over [e[n], e[n−1], e[n−2]] (plain floats: numpy's per-call cost dominates 3-vectors).
        self._filter_rows = np.hstack([mass + damping, stiffness - 2.0 * mass, mass - damping]).tolist()

    def reset(self, error):
        """Forget everything learned; the error history starts flat at `error`."""
        self._memory.clear()
        self._errors = (
            np.broadcast_to(np.asarray(error, dtype=float), (3, self._joint_count)).ravel().tolist()
        )
        self._output = np.zeros(self._joint_count)

    def step(self, error, delay, retention=1.0):
        """Take e[n] (a sequence of floats), return w[n] for the delay T_d = `delay` [s]
        (min_delay … max_delay).

        `retention` ∈ [0, 1] scales what is stored for the next period, w + b e, as a
        whole: 1 is the repetitive controller; ρ < 1 makes it the one-period predictor
        of a disturbance that repeats only in part (laws.adaptive_rlc)."""
        errors = self._errors = list(error) + self._errors[: 2 * self._joint_count]
        # r[n−1] needs e[n] for its central differences, so the memory lags one sample.
        self._memory.push(
            [
                retention * (w + sum(map(mul, row, errors)))
                for w, row in zip(self._output.tolist(), self._filter_rows)
            ]
        )
        position = self._memory.count - delay / self.dt  # fractional index of r(t − T_d)
        first = math.floor(position)
        fraction = position - first
        if fraction != self._fraction:
            self._fraction, self._kernel = fraction, self._kernel_0 + fraction * self._kernel_step
        window = self._memory.window(first - self._half_width, len(self._kernel))
        self._output = self._kernel @ window
        return self._output

"""On-line period and periodicity of the deck's disturbance, from its difference function.

More in docs/controllers.md (controllers_pkg.disturbance_period).
"""

import numpy as np

CORRELATION_STEP = 0.1  # [s]: wave periods are ≥ 2 s; the parabola resolves the minimum far below this
PEAK_FRACTION = 0.9


class DisturbancePeriodEstimator:
    """Running (period [s], periodicity ρ ≤ 1) of a vector signal sampled every dt."""

    def __init__(self, width, dt, initial, minimum, maximum, averaging_time):
        if not minimum <= initial <= maximum:
            raise ValueError(f"initial period {initial:g} s outside [{minimum:g}, {maximum:g}] s")
        self.period, self.periodicity = float(initial), 1.0
        self._block = max(1, int(round(CORRELATION_STEP / dt)))
        self._step = self._block * dt
        self._lags = np.arange(int(np.ceil(maximum / self._step)) + 2)
        self._first_lag = max(1, int(np.floor(minimum / self._step)))
        self._minimum, self._maximum = minimum, maximum
        self._averaging_blocks = averaging_time / self._step
        self._history = np.zeros((len(self._lags), width))  # newest block first
        self._differences = np.zeros(len(self._lags))
        self._power = 0.0
        self._mean = np.zeros(width)
        self._sum = np.zeros(width)
        self._in_block = 0
        self.blocks = 0

    def update(self, value):
        """Feed one sample; return (period, periodicity)."""
        self._sum += value
        self._in_block += 1
        if self._in_block == self._block:
            self._add_block(self._sum / self._block)
            self._sum[:] = 0.0
            self._in_block = 0
        return self.period, self.periodicity

    def _add_block(self, block):
        self.blocks += 1
        floor = 1.0 / self._averaging_blocks
        weight = max(1.0 / self.blocks, floor)
        self._mean += weight * (block - self._mean)
        self._power += weight * (float((block - self._mean) @ (block - self._mean)) - self._power)
        self._history[1:] = self._history[:-1]
        self._history[0] = block
        # Lag k has blocks − k differences so far (none yet when negative).
        counts = self.blocks - self._lags
        live = counts > 0
        gaps = self._history[0] - self._history[live]
        weights = np.maximum(1.0 / counts[live], floor)
        self._differences[live] += weights * (np.einsum("ij,ij->i", gaps, gaps) - self._differences[live])
        if self._power > 0.0:
            self._pick_peak(1.0 - self._differences / (2.0 * self._power), counts >= self._lags)

    def _pick_peak(self, rho, eligible):
        inner = np.arange(self._first_lag, len(rho) - 1)
        inner = inner[eligible[inner + 1]]
        peaks = inner[(rho[inner] >= rho[inner - 1]) & (rho[inner] >= rho[inner + 1])]
        if len(peaks) == 0:
            return
        k = peaks[np.argmax(rho[peaks] >= PEAK_FRACTION * rho[peaks].max())]
        left, centre, right = rho[k - 1], rho[k], rho[k + 1]
        curvature = left - 2.0 * centre + right
        shift = 0.5 * (left - right) / curvature if curvature < 0.0 else 0.0
        self.period = float(np.clip((k + shift) * self._step, self._minimum, self._maximum))
        self.periodicity = float(min(1.0, centre - 0.25 * (left - right) * shift))

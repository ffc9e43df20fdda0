"""Evaluate sums of harmonics and their exact time derivatives, vectorised.

Channel j of the sum is x_j(t) = Re Σ_k c_kj·exp(i ω_k t) with signed frequencies ω_k.
Its rate and acceleration multiply each term by iω_k and −ω_k². All three are one
matrix product of (cos ω_k t, sin ω_k t), interleaved as exp(i ω_k t) lies in memory
(one complex exp costs less than a cos and a sin), with real constants precomputed
once; that is what makes a single sample of hundreds of components cost microseconds.
"""

import numpy as np

# Rows of the cos/sin block evaluated at once; bounds memory for long records.
_CHUNK_ELEMENTS = 1 << 21


class HarmonicSum:
    """Sum of K harmonics over m channels: `frequencies` (K,), `coefficients` complex (K, m)."""

    def __init__(self, frequencies, coefficients):
        omega = np.asarray(frequencies, dtype=float)
        c = np.asarray(coefficients, dtype=complex)
        if c.ndim != 2 or c.shape[0] != omega.shape[0] or omega.ndim != 1:
            raise ValueError(f"coefficients must be (K, m) for K = {omega.shape} frequencies, got {c.shape}")
        self.frequencies = omega
        self.coefficients = c
        self.channels = c.shape[1]
        w = omega[:, None]
        # Value, rate and acceleration of channel j are Re Σ_k P_kj exp(i ω_k t), P = (c, iωc, −ω²c),
        # and Re{P e^{iωt}} = Re P cos ωt − Im P sin ωt.
        phasors = np.hstack([c, 1j * w * c, -(w**2) * c])
        self._weights = np.empty((2 * omega.shape[0], 3 * self.channels))
        self._weights[0::2] = phasors.real
        self._weights[1::2] = -phasors.imag
        self._conjugate_phasors = np.ascontiguousarray(phasors.conj().T)  # (3m, K)
        self._steps = (
            None  # ((step, count), (cos, sin) of ω·k·step as (2K, count)) of the latest evaluate_grid
        )

    def evaluate(self, t, progress=None):
        """(value, rate, acceleration) at times `t` (n,), each (n, m). `progress(done, n)`
        is called after each block of rows (the blocks are the same with or without it)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.shape[0], 3 * self.channels))
        step = max(1, _CHUNK_ELEMENTS // max(1, self.frequencies.shape[0]))
        for start in range(0, t.shape[0], step):
            rotor = np.exp(1j * np.multiply.outer(t[start : start + step], self.frequencies))
            out[start : start + step] = rotor.view(float) @ self._weights
            if progress is not None:
                progress(min(start + step, t.shape[0]), t.shape[0])
        m = self.channels
        return out[:, :m], out[:, m : 2 * m], out[:, 2 * m :]

    def evaluate_grid(self, start, step, count):
        """(value, rate, acceleration) at the `count` times start + k·step, each (count, m).

        exp(iω(start + k·step)) is taken as exp(iω·k·step)·exp(iω·start): the first factor
        is computed once per (step, count) and kept, the second goes into the (3m, K)
        weights, so a call costs K exps and one real matrix product, nothing else per
        term; a few ulp from `evaluate` at the same times. The arrays returned are
        transposed views of one (3m, count) product: each channel is a contiguous row.
        """
        if self._steps is None or self._steps[0] != (step, count):
            steps = np.exp(1j * np.multiply.outer(np.arange(count) * float(step), self.frequencies))
            self._steps = ((step, count), np.ascontiguousarray(steps.view(float).T))
        # Re{P e^{iωs} z} = (Re, Im) of conj(P e^{iωs}) · (Re z, Im z).
        weights = self._conjugate_phasors * np.exp(-1j * float(start) * self.frequencies)
        out = weights.view(float) @ self._steps[1]
        m = self.channels
        return out[:m].T, out[m : 2 * m].T, out[2 * m :].T

    def evaluate_one(self, t):
        """(value, rate, acceleration) at the single time `t`, each (m,)."""
        out = np.exp(1j * float(t) * self.frequencies).view(float) @ self._weights
        m = self.channels
        return out[:m], out[m : 2 * m], out[2 * m :]

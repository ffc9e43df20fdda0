"""Tabulated RAOs over wave frequency, relative heading and speed, interpolated on demand.

More in docs/ship_motion.md (ship_motion_pkg.response.grid).
"""

import numpy as np
from shipsim_common.parameter_spec import ParameterError

from ship_motion_pkg.response.base import ShipResponse

MIRROR_SIGNS = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
ROTATIONS = np.array([False, False, False, True, True, True])
SPEED_TOLERANCE = 1e-6  # m/s: a single-speed table accepts its own speed to rounding


def complete_headings(headings, values):
    """Headings [rad] sorted in [0, 2π) and values (nω, nμ, nV, 6), a table of one side
    (all μ in [0, π], or all in [π, 2π) and 0) completed by mirroring; sorted result."""
    headings = np.asarray(headings, dtype=float)
    tolerance = 1e-9
    on_axis = (headings < tolerance) | (np.abs(headings - np.pi) < tolerance)
    one_side = np.all(headings <= np.pi + tolerance) or np.all(on_axis | (headings >= np.pi - tolerance))
    if one_side:
        headings = np.concatenate([headings, 2.0 * np.pi - headings[~on_axis]])
        values = np.concatenate([values, values[:, ~on_axis] * MIRROR_SIGNS], axis=1)
    order = np.argsort(headings)
    return headings[order], values[:, order]


class RaoGrid(ShipResponse):
    """Complex RAOs `values[i_ω, i_μ, i_V, dof]` in the contract axes of `base`."""

    def __init__(self, omega, headings, speeds, values, source):
        self.omega = np.asarray(omega, dtype=float)
        self.headings, values = complete_headings(headings, np.asarray(values, dtype=complex))
        self.speeds = np.asarray(speeds, dtype=float)
        self.source = source
        # Close the heading circle so interpolation wraps from 350° to 360° = 0°.
        self.headings = np.append(self.headings, self.headings[0] + 2.0 * np.pi)
        self.values = np.concatenate([values, values[:, :1]], axis=1)

    @property
    def speed_range(self):
        return float(self.speeds[0]), float(self.speeds[-1])

    def _at_speed(self, speed):
        low, high = self.speed_range
        if not low - SPEED_TOLERANCE <= speed <= high + SPEED_TOLERANCE:
            raise ParameterError(
                "ship_speed",
                f"{speed:g} m/s outside [{low:g}, {high:g}] m/s, the speeds tabulated in {self.source}",
            )
        if len(self.speeds) == 1:
            return self.values[:, :, 0]
        j = int(np.clip(np.searchsorted(self.speeds, speed) - 1, 0, len(self.speeds) - 2))
        w = (speed - self.speeds[j]) / (self.speeds[j + 1] - self.speeds[j])
        return (1.0 - w) * self.values[:, :, j] + w * self.values[:, :, j + 1]

    def transfer(self, omega, relative_heading, speed):
        omega = np.asarray(omega, dtype=float)
        mu = np.mod(np.broadcast_to(np.asarray(relative_heading, dtype=float), omega.shape), 2.0 * np.pi)
        table = self._at_speed(float(speed))
        grid = self.omega
        clipped = np.clip(omega, grid[0], grid[-1])
        i = np.clip(np.searchsorted(grid, clipped) - 1, 0, len(grid) - 2)
        wi = ((clipped - grid[i]) / (grid[i + 1] - grid[i]))[:, None]
        # μ below the first tabulated heading wraps to the closing point at +2π.
        mu = np.where(mu < self.headings[0], mu + 2.0 * np.pi, mu)
        h = np.clip(np.searchsorted(self.headings, mu) - 1, 0, len(self.headings) - 2)
        wh = ((mu - self.headings[h]) / (self.headings[h + 1] - self.headings[h]))[:, None]
        result = (
            (1 - wi) * (1 - wh) * table[i, h]
            + wi * (1 - wh) * table[i + 1, h]
            + (1 - wi) * wh * table[i, h + 1]
            + wi * wh * table[i + 1, h + 1]
        )
        below = omega < grid[0]
        scale = np.where(ROTATIONS, (omega[below, None] / grid[0]) ** 2, 1.0)
        result[below] *= scale
        result[omega > grid[-1]] = 0.0
        return result

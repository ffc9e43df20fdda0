"""Deck motion on the integer-nanosecond sample grid, as the messages sea_state publishes.

Samples are evaluated in fixed blocks of BLOCK grid points aligned to the grid, never in
batches of whatever size a caller needs: numpy's (BLAS) sums differ in the last bit with
the batch size, and lockstep runs must be bit-identical however /clock messages happen to
arrive. The sea_state node and the in-process runner both draw their samples from here,
so they see the same bits. IMU noise is drawn once per block, in block order.
"""
from dataclasses import dataclass

import numpy as np
from shipsim_common.stamps import NS_PER_S

from ship_motion_pkg.deck_messages import imu_message, motion_to_messages, wave_elevation_message

BLOCK = 64


@dataclass(frozen=True)
class GridSample:
    """The messages of one grid point: Odometry, AccelStamped, Imu, wave elevation."""

    stamp_ns: int
    odom: object
    accel: object
    imu: object
    wave_elevation: object


class GridSampler:
    """`samples(first, last)`: GridSamples of grid indices first..last (inclusive), asked
    for in increasing order (a block's IMU noise is drawn once; going back raises)."""

    def __init__(self, model, imu, period_ns):
        self.model = model
        self.imu = imu
        self.period_ns = int(period_ns)
        self._block_index = -1
        self._block = []

    def samples(self, first, last):
        out = []
        for block_index in range(first // BLOCK, last // BLOCK + 1):
            block = self._evaluate(block_index)
            start = block_index * BLOCK
            out.extend(block[max(first, start) - start:min(last, start + BLOCK - 1) - start + 1])
        return out

    def _evaluate(self, block_index):
        if block_index == self._block_index:
            return self._block
        if block_index < self._block_index:
            raise ValueError(f"grid block {block_index} asked for after block {self._block_index}")
        stamps = (np.arange(BLOCK, dtype=np.int64) + block_index * BLOCK) * self.period_ns
        times = stamps / NS_PER_S
        motion = self.model.evaluate(times)
        readings = self.imu.read(self.model, times)
        stamps = stamps.tolist()
        imu = zip(readings.orientation.tolist(), readings.angular_velocity.tolist(), readings.specific_force.tolist())
        self._block = [GridSample(stamp, odom, accel, imu_message(stamp, *reading), wave_elevation_message(stamp, z))
                       for stamp, (odom, accel), reading, z in zip(stamps, motion_to_messages(stamps, motion), imu,
                                                                   motion.wave_elevation.tolist())]
        self._block_index = block_index
        return self._block

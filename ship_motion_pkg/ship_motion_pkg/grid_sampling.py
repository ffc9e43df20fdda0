"""Deck motion on the integer-nanosecond sample grid: what sea_state publishes, as numbers.

Samples are evaluated in fixed blocks of BLOCK grid points aligned to the grid, never in
batches of whatever size a caller needs: numpy's (BLAS) sums differ in the last bit with
the batch size, and lockstep runs must be bit-identical however /clock messages happen to
arrive. The sea_state node and the in-process runner both draw their samples from here,
so they see the same bits. IMU noise is drawn once per block, in block order.

A block holds the float64 numbers of the messages (deck_messages.FIELDS per Odometry +
AccelStamped pair, the Imu's orientation, angular velocity and specific force, the wave
elevation); `GridBlock.messages(i)` packs row i into the four messages (serialized, as
sea_state publishes them: deck_cdr), a lossless copy.
"""

from contextlib import contextmanager
from dataclasses import dataclass
from typing import List

import numpy as np
from shipsim_common.stamps import NS_PER_S
from threadpoolctl import ThreadpoolController

from ship_motion_pkg.deck_cdr import imu_cdr, odom_accel_cdr, wave_elevation_cdr
from ship_motion_pkg.deck_messages import motion_to_fields

BLOCK = 256
# A block's product (21 x 400 @ 400 x 256) runs on one BLAS thread: a dgemm's last bits
# can depend on its thread count (5e-14 between 1 and 2 threads for random matrices of
# that shape here), and the graph and the in-process runner must see the same bits
# whatever the process has set; on a busy machine the threads only wait for cores.
_BLAS = ThreadpoolController().select(user_api="blas").lib_controllers


@contextmanager
def _one_blas_thread():
    """BLAS on one thread inside, as it was outside; threadpoolctl's `limit` does the same
    with bookkeeping that costs 12-35 µs a call, a tenth of a block's work."""
    threads = [lib.num_threads for lib in _BLAS]
    for lib in _BLAS:
        lib.set_num_threads(1)
    try:
        yield
    finally:
        for lib, count in zip(_BLAS, threads):
            lib.set_num_threads(count)


@dataclass(frozen=True)
class GridSample:
    """The messages of one grid point, serialized (deck_cdr): Odometry, AccelStamped, Imu,
    wave elevation (PointStamped)."""

    stamp_ns: int
    odom: object
    accel: object
    imu: object
    wave_elevation: object


@dataclass(frozen=True)
class GridBlock:
    """BLOCK grid points from index `first`: stamps [int ns], `deck` (BLOCK, FIELDS) rows of
    /ship/odom + /ship/accel, `imu` (BLOCK, 10) rows of /ship/imu (quaternion x, y, z, w;
    angular velocity; specific force), `wave_elevation` (BLOCK,) [m]."""

    first: int
    stamps_ns: List[int]
    deck: np.ndarray
    imu: np.ndarray
    wave_elevation: np.ndarray

    def imu_reading(self, i):
        """Row i of /ship/imu as Python floats: (orientation (4), angular velocity (3), specific force (3))."""
        row = self.imu[i].tolist()
        return row[0:4], row[4:7], row[7:10]

    def messages(self, i):
        """The GridSample of row i."""
        stamp = self.stamps_ns[i]
        return GridSample(
            stamp,
            *odom_accel_cdr(stamp, self.deck[i].tolist()),
            imu_cdr(stamp, *self.imu_reading(i)),
            wave_elevation_cdr(stamp, self.wave_elevation[i]),
        )


class _Evaluated:
    """A DeckMotionModel whose motion at `times` is known: the IMU reads the model at
    t − latency, which with no latency is the block's own times, so it is not evaluated
    twice (the same call on the same times: the same bits)."""

    def __init__(self, model, times, motion):
        self._model, self._times, self._motion = model, times, motion

    def evaluate(self, t):
        return self._motion if np.array_equal(t, self._times) else self._model.evaluate(t)


class GridSampler:
    """Grid indices asked for in increasing order (a block's IMU noise is drawn once;
    going back raises): `blocks(first, last)` as numbers, `samples(first, last)` as messages."""

    def __init__(self, model, imu, period_ns):
        self.model = model
        self.imu = imu
        self.period_ns = int(period_ns)
        self._block = None

    def blocks(self, first, last):
        """[(GridBlock, start, stop)]: rows start..stop-1 of each block hold grid indices first..last (inclusive)."""
        out = []
        for block_index in range(first // BLOCK, last // BLOCK + 1):
            block = self._evaluate(block_index)
            start = block_index * BLOCK
            out.append((block, max(first, start) - start, min(last, start + BLOCK - 1) - start + 1))
        return out

    def samples(self, first, last):
        """GridSamples (the four serialized messages) of grid indices first..last (inclusive)."""
        return [
            block.messages(i) for block, start, stop in self.blocks(first, last) for i in range(start, stop)
        ]

    def _evaluate(self, block_index):
        first = block_index * BLOCK
        if self._block is not None and first <= self._block.first:
            if first == self._block.first:
                return self._block
            raise ValueError(f"grid block {block_index} asked for after block {self._block.first // BLOCK}")
        with _one_blas_thread():
            motion = self.model.evaluate_grid(
                first * self.period_ns / NS_PER_S, self.period_ns / NS_PER_S, BLOCK
            )
            readings = self.imu.read(_Evaluated(self.model, motion.t, motion), motion.t)
        imu = np.concatenate(
            [readings.orientation, readings.angular_velocity, readings.specific_force], axis=1
        )
        stamps = list(range(first * self.period_ns, (first + BLOCK) * self.period_ns, self.period_ns))
        self._block = GridBlock(first, stamps, motion_to_fields(motion), imu, motion.wave_elevation)
        return self._block

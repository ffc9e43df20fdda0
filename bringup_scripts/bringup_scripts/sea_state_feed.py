"""sea_state's output as the simulator and the controllers receive it, for in-process runs.

The samples are the sea_state node's own (GridSampler on the grid 1/publish_rate: the
Odometry, AccelStamped and Imu messages it publishes), and each Odometry + AccelStamped
pair is converted by deck_messages.messages_to_sample as the simulator and the
controllers convert it. The conversion is pure, so it is done once per sample and the
result handed to every consumer.

A feed with `keep=True` holds what it has computed, so several runs on one sea (a batch
of controllers, say) pay for the sea state once; it then holds about 5 kB per sample
(a 200 s run at 200 Hz: 200 MB). Without `keep` it streams in O(1) memory and serves
one run.
"""
from typing import NamedTuple

from ship_motion_pkg.deck_messages import messages_to_sample
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import GridSampler
from ship_motion_pkg.imu_model import ImuModel
from shipsim_common.stamps import NS_PER_S


class FeedSample(NamedTuple):
    """One grid point: its stamp [ns], the DeckSample (world frame) and the messages."""

    stamp_ns: int
    deck: object
    odom: object
    accel: object
    imu: object


class SeaStateFeed:
    """The samples of resolved sea_state parameters `parameters`; see the module doc."""

    def __init__(self, parameters, keep=False):
        self.parameters = dict(parameters)
        self.period_ns = int(round(NS_PER_S / parameters["publish_rate"]))
        self.keep = keep
        self._sampler = GridSampler(DeckMotionModel.from_parameters(parameters), ImuModel.from_parameters(parameters),
                                    self.period_ns)
        self._kept = []
        self._next = 0  # the first grid index not yet computed

    def samples(self, first, last):
        """FeedSamples of grid indices first..last (inclusive). Without `keep`, indices must
        come in increasing order, each once (ValueError otherwise)."""
        if self.keep:
            if last >= self._next:
                self._kept.extend(self._computed(self._next, last))
            return self._kept[first:last + 1]
        if first != self._next:
            raise ValueError(f"a streaming sea state feed is at grid index {self._next}, not {first}: "
                             "build it with keep=True to serve several runs")
        return self._computed(first, last)

    def _computed(self, first, last):
        self._next = last + 1
        return [FeedSample(*messages_to_sample(grid.odom, grid.accel), grid.odom, grid.accel, grid.imu)
                for grid in self._sampler.samples(first, last)]

"""sea_state's output as the simulator and the controllers receive it, for in-process runs.

The samples are the sea_state node's own (GridSampler on the grid 1/publish_rate), and
each Odometry + AccelStamped row is handed over as its numbers (what the simulator node
reads from the pair) and, for whoever asks, converted by deck_messages.deck_samples, the
arithmetic messages_to_sample does for the controller nodes; the messages themselves
are a lossless copy of those numbers, so they are skipped here and built only for
whoever wants them (`odom_accel_cdr`: the recorder). The conversion
is pure, so it is done once per block, on first use, and handed to every consumer.

A feed with `keep=True` holds what it has computed, so several runs on one sea (a batch
of controllers, say) pay for the sea state once; it then holds about 1 kB per sample
(a 200 s run at 200 Hz: 40 MB). Without `keep` it streams in O(1) memory and serves
one run.
"""

from ship_motion_pkg.deck_cdr import odom_accel_cdr, wave_elevation_cdr
from ship_motion_pkg.deck_messages import deck_samples
from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import GridSampler
from ship_motion_pkg.imu_model import ImuModel
from shipsim_common.stamps import NS_PER_S


class FeedSample:
    """One grid point: its stamp [ns], the numbers of its Odometry + AccelStamped pair
    (`fields`), the DeckSample (world frame) they convert to, and the IMU reading
    (orientation, angular velocity, specific force)."""

    __slots__ = ("stamp_ns", "_block", "_row")

    def __init__(self, stamp_ns, block, row):
        self.stamp_ns, self._block, self._row = stamp_ns, block, row

    @property
    def fields(self):
        return self._block.grid.deck[self._row]

    @property
    def deck(self):
        return self._block.deck_samples()[self._row]

    @property
    def imu_reading(self):
        return self._block.grid.imu_reading(self._row)

    def odom_accel_cdr(self):
        """The serialized (Odometry, AccelStamped) sea_state publishes for this sample."""
        return odom_accel_cdr(self.stamp_ns, self.fields.tolist())

    def wave_elevation_cdr(self):
        """The serialized /ship/wave_elevation (PointStamped) sea_state publishes for this sample."""
        return wave_elevation_cdr(self.stamp_ns, self._block.grid.wave_elevation[self._row])


class _FeedBlock:
    """A GridBlock and its DeckSamples, converted (all rows at once) on first use."""

    __slots__ = ("grid", "samples", "_decks")

    def __init__(self, grid):
        self.grid, self._decks = grid, None
        self.samples = [FeedSample(stamp, self, i) for i, stamp in enumerate(grid.stamps_ns)]

    def deck_samples(self):
        if self._decks is None:
            self._decks = deck_samples(self.grid.deck)
        return self._decks


class SeaStateFeed:
    """The samples of resolved sea_state parameters `parameters`; see the module doc."""

    def __init__(self, parameters, keep=False):
        self.parameters = dict(parameters)
        self.period_ns = int(round(NS_PER_S / parameters["publish_rate"]))
        self.keep = keep
        self._sampler = GridSampler(
            DeckMotionModel.from_parameters(parameters), ImuModel.from_parameters(parameters), self.period_ns
        )
        self._kept = []
        self._next = 0  # the first grid index not yet computed
        self._converted = None  # the _FeedBlock of the latest GridBlock

    def samples(self, first, last):
        """FeedSamples of grid indices first..last (inclusive). Without `keep`, indices must
        come in increasing order, each once (ValueError otherwise)."""
        if self.keep:
            if last >= self._next:
                self._kept.extend(self._computed(self._next, last))
            return self._kept[first : last + 1]
        if first != self._next:
            raise ValueError(
                f"a streaming sea state feed is at grid index {self._next}, not {first}: "
                "build it with keep=True to serve several runs"
            )
        return self._computed(first, last)

    def _computed(self, first, last):
        self._next = last + 1
        out = []
        for block, start, stop in self._sampler.blocks(first, last):
            out.extend(self._block_samples(block)[start:stop])
        return out

    def _block_samples(self, block):
        if self._converted is None or self._converted.grid is not block:
            self._converted = _FeedBlock(block)
        return self._converted.samples

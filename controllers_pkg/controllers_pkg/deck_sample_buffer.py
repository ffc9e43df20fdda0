"""Deck samples by stamp, so a state is answered with the deck motion of its own time.

In lockstep sea_state publishes ship motion ahead of /clock: the newest sample received
is in the future of the state being answered. The controller therefore uses the sample
stamped exactly at the state's stamp, or else the newest one before it, never a later
one. /ship/odom and /ship/accel arrive separately and are paired by stamp here.
Samples older than the newest one used are dropped (states come in stamp order).
"""
import bisect


class DeckSampleBuffer:
    """Stamp [int ns] → DeckSample; `at_or_before(stamp)`."""

    def __init__(self):
        self._stamps = []
        self._samples = {}

    def add(self, stamp_ns, sample):
        if stamp_ns not in self._samples:
            bisect.insort(self._stamps, stamp_ns)
        self._samples[stamp_ns] = sample

    @property
    def newest_ns(self):
        """The stamp of the newest sample held, or None."""
        return self._stamps[-1] if self._stamps else None

    def at_or_before(self, stamp_ns):
        """(stamp, sample) of the newest sample stamped ≤ stamp_ns, or None; forgets older ones."""
        index = bisect.bisect_right(self._stamps, stamp_ns) - 1
        if index < 0:
            return None
        for old in self._stamps[:index]:
            del self._samples[old]
        del self._stamps[:index]
        return self._stamps[0], self._samples[self._stamps[0]]


class MessagePairs:
    """Two message streams paired by stamp: `add(kind, stamp, message)` returns the pair when complete."""

    def __init__(self, kinds=("odom", "accel"), keep=1000):
        self._kinds = kinds
        self._pending = {kind: {} for kind in kinds}
        self._keep = keep

    def add(self, kind, stamp_ns, message):
        other = self._kinds[1 - self._kinds.index(kind)]
        match = self._pending[other].pop(stamp_ns, None)
        if match is None:
            pending = self._pending[kind]
            pending[stamp_ns] = message
            if len(pending) > self._keep:  # the other stream has lost these; do not grow without bound
                del pending[min(pending)]
            return None
        return (message, match) if kind == self._kinds[0] else (match, message)

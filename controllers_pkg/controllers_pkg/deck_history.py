"""The controller's recent deck samples by stamp, so a state is answered with the deck
motion of its own time.

In lockstep sea_state publishes ship motion ahead of /clock: the newest sample received
is in the future of the state being answered. The controller therefore uses the sample
stamped exactly at the state's stamp, or else the newest one before it, never a later
one (/ship/odom and /ship/accel, which arrive separately, are paired first: deck_pairs).
Samples older than the newest one used are dropped (states come in stamp order).
"""

import bisect


class DeckSampleHistory:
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

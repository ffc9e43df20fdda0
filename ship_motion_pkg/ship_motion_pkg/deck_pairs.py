"""/ship/odom and /ship/accel paired by stamp: the simulator and the controllers read a
deck sample from the two halves of one stamp, which DDS delivers separately.

Halves whose partner never comes (a lost message, a stream that stopped) are bounded:
past `keep` waiting on one side the oldest is dropped.
"""

KINDS = ("odom", "accel")


class OdomAccelPairs:
    """`add(kind, stamp_ns, message)` with kind 'odom' or 'accel' returns (odom, accel)
    once both halves of the stamp are in, else None."""

    def __init__(self, keep=1000):
        self._pending = {kind: {} for kind in KINDS}
        self._keep = keep

    def add(self, kind, stamp_ns, message):
        other = KINDS[1 - KINDS.index(kind)]
        match = self._pending[other].pop(stamp_ns, None)
        if match is None:
            pending = self._pending[kind]
            pending[stamp_ns] = message
            if len(pending) > self._keep:  # the other stream has lost these; do not grow without bound
                del pending[min(pending)]
            return None
        return (message, match) if kind == KINDS[0] else (match, message)

"""The deck's trajectory ahead of the clock: samples by integer-ns stamp, for the integrator stages.

More in docs/arm_dynamics.md (arm_dynamics_pkg.deck_trajectory).
"""

import bisect
import math

import numpy as np
from shipsim_common.float_lists import floats
from shipsim_common.rotations import angular_acceleration, angular_velocity
from ship_motion_pkg.deck_messages import deck_samples
from ship_motion_pkg.deck_motion import DeckSample

from shipsim_common.rotations import rpy_rates
from arm_dynamics_pkg.moving_base_dynamics import base_motion, deck_frame_base_motions


def _hermite(value0, rate0, acc0, value1, rate1, acc1, h, s):
    """Quintic Hermite on [0, h] at fraction s: (value, d/dt, d2/dt2), numpy arrays.

    Component by component on plain floats (numpy's per-call cost dominates 3-vectors):
    the same IEEE operations in the same order as the elementwise array expressions, so
    the same bits."""
    values, rates, accs = [], [], []
    hh = h * h
    for v0, r0, a0, v1, r1, a1 in zip(
        floats(value0), floats(rate0), floats(acc0), floats(value1), floats(rate1), floats(acc1)
    ):
        c1, c2 = h * r0, 0.5 * h * h * a0
        f = v1 - v0 - c1 - c2
        d = h * r1 - c1 - 2.0 * c2
        a = h * h * a1 - 2.0 * c2
        c3, c4, c5 = 10.0 * f - 4.0 * d + 0.5 * a, -15.0 * f + 7.0 * d - a, 6.0 * f - 3.0 * d + 0.5 * a
        values.append(v0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))))
        rates.append((c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h)
        accs.append((2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / hh)
    return np.array(values), np.array(rates), np.array(accs)


def _wrapped(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def interpolate(t0_ns, sample0, t1_ns, sample1, t_ns):
    """The DeckSample at `t_ns` between two samples (quintic Hermite, see module doc)."""
    h = (t1_ns - t0_ns) * 1e-9
    s = (t_ns - t0_ns) / (t1_ns - t0_ns)
    position, velocity, acceleration = _hermite(
        np.asarray(sample0.position, dtype=float),
        np.asarray(sample0.linear_velocity, dtype=float),
        np.asarray(sample0.linear_acceleration, dtype=float),
        np.asarray(sample1.position, dtype=float),
        np.asarray(sample1.linear_velocity, dtype=float),
        np.asarray(sample1.linear_acceleration, dtype=float),
        h,
        s,
    )
    rpy0 = np.asarray(sample0.orientation_rpy, dtype=float)
    rpy1 = rpy0 + np.array(
        [_wrapped(b - a) for a, b in zip(rpy0, np.asarray(sample1.orientation_rpy, dtype=float))]
    )
    rates0, accs0 = rpy_rates(rpy0, sample0.angular_velocity, sample0.angular_acceleration)
    rates1, accs1 = rpy_rates(
        np.asarray(sample1.orientation_rpy, dtype=float),
        sample1.angular_velocity,
        sample1.angular_acceleration,
    )
    rpy, rpy_rate, rpy_acc = _hermite(
        rpy0, np.array(rates0), np.array(accs0), rpy1, np.array(rates1), np.array(accs1), h, s
    )
    return DeckSample(
        position=position,
        orientation_rpy=np.array([_wrapped(a) for a in rpy]),
        linear_velocity=velocity,
        angular_velocity=angular_velocity(rpy, rpy_rate),
        linear_acceleration=acceleration,
        angular_acceleration=angular_acceleration(rpy, rpy_rate, rpy_acc),
    )


class _Held:
    """A stamp's deck motion: message numbers, a DeckSample, or both once converted; and
    its BaseMotion once asked for."""

    __slots__ = ("fields", "_sample", "base")

    def __init__(self, fields, sample):
        self.fields, self._sample, self.base = fields, sample, None

    @property
    def sample(self):
        if self._sample is None:
            self._sample = deck_samples(np.array([self.fields], dtype=float))[0]
        return self._sample


class DeckTrajectory:
    """Deck samples keyed by stamp (int ns); exact lookup, else interpolation between neighbours.

    Stamps are kept sorted; discarded ones are skipped by an offset and compacted in bulk,
    so a step's discard costs O(1) however far ahead the buffer is filled.
    """

    def __init__(self):
        self._stamps = []
        self._first = 0  # stamps before this index are discarded
        self._held = {}

    def __len__(self):
        return len(self._stamps) - self._first

    def add(self, t_ns, sample):
        """Store the DeckSample `sample` at `t_ns`; a stamp already held keeps its first sample (returns False).
        The buffer keeps `sample` (and what it derives from it): not to be modified afterwards."""
        return self._add(int(t_ns), _Held(None, sample))

    def add_message_fields(self, t_ns, numbers):
        """Store at `t_ns` the 19 numbers of an Odometry + AccelStamped pair (ship_motion_pkg.
        deck_messages.FIELDS order, floats or a float array, valid: moving_base_dynamics.
        ship_motion_problem says None, as the simulator node checks; they are converted
        with their neighbours, so a malformed row would fail its block); False if the
        stamp is held."""
        return self._add(int(t_ns), _Held(numbers, None))

    def _add(self, t_ns, held):
        if t_ns in self._held:
            return False
        self._held[t_ns] = held
        if len(self._stamps) == self._first or t_ns > self._stamps[-1]:
            self._stamps.append(t_ns)
        else:
            bisect.insort(self._stamps, t_ns, lo=self._first)
        return True

    @property
    def newest_ns(self):
        """The latest stamp held, or None."""
        return self._stamps[-1] if len(self) else None

    def covers(self, t_ns):
        """True when `sample(t_ns)` can answer: an exact stamp or samples on both sides."""
        return t_ns in self._held or (len(self) > 0 and self._stamps[self._first] < t_ns < self._stamps[-1])

    def sample(self, t_ns):
        """The DeckSample at `t_ns`; LookupError when the buffer does not cover it."""
        exact = self._held.get(t_ns)
        if exact is not None:
            return exact.sample
        return self._interpolated(t_ns)

    def base(self, t_ns):
        """The BaseMotion (moving_base_dynamics) at `t_ns`; LookupError when not covered.

        A stamp held as message numbers is converted together with every later one held
        unconverted (samples come ahead of the clock: one block conversion serves the
        steps that follow, see deck_frame_base_motions)."""
        exact = self._held.get(t_ns)
        if exact is None:
            return base_motion(self._interpolated(t_ns))
        if exact.base is None:
            if exact.fields is None:
                exact.base = base_motion(exact.sample)
            else:
                self._convert_from(t_ns)
        return exact.base

    def _convert_from(self, t_ns):
        start = bisect.bisect_left(self._stamps, t_ns, lo=self._first)
        pending = [
            held
            for held in map(self._held.__getitem__, self._stamps[start:])
            if held.base is None and held.fields is not None
        ]
        for held, base in zip(pending, deck_frame_base_motions([held.fields for held in pending])):
            held.base = base

    def _interpolated(self, t_ns):
        if not self.covers(t_ns):
            span = f"[{self._stamps[self._first]}, {self._stamps[-1]}] ns" if len(self) else "nothing"
            raise LookupError(f"no deck motion at {t_ns} ns (buffer holds {span})")
        i = bisect.bisect_left(self._stamps, t_ns, lo=self._first)
        t0, t1 = self._stamps[i - 1], self._stamps[i]
        if self._held[t0]._sample is None or self._held[t1]._sample is None:
            self._samples_from(i - 1)
        return interpolate(t0, self._held[t0].sample, t1, self._held[t1].sample, t_ns)

    def _samples_from(self, index):
        """The DeckSamples of every stamp held as message numbers from `self._stamps[index]`
        on, converted in one block (per sample that costs far less; the conversion is
        elementwise, so its bits do not depend on the block)."""
        pending = [
            held
            for held in map(self._held.__getitem__, self._stamps[index:])
            if held._sample is None and held.fields is not None
        ]
        if pending:
            for held, sample in zip(
                pending, deck_samples(np.array([held.fields for held in pending], dtype=float))
            ):
                held._sample = sample

    def discard_before(self, t_ns):
        """Forget samples no stage at or after `t_ns` can need (keeps the one at or before it)."""
        keep = bisect.bisect_right(self._stamps, t_ns, lo=self._first) - 1
        if keep <= self._first:
            return  # nothing held before the newest one at or before t_ns
        for stamp in self._stamps[self._first : keep]:
            del self._held[stamp]
        self._first = max(self._first, keep)
        if self._first > 1024 and self._first > len(self._stamps) // 2:
            del self._stamps[: self._first]
            self._first = 0

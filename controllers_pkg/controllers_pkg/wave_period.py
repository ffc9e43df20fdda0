"""On-line estimate of the dominant wave (encounter) period from the deck's motion.

The period between successive zero up-crossings, and between successive down-crossings,
of a wave-driven signal is measured twice per cycle; each measurement inside
[period_min, period_max] moves the estimate by the fraction `adaptation`. A crossing only
counts once the signal has gone on to ±¼ of its running RMS (hysteresis), and its time
is that of the last zero crossing before, interpolated between samples, so sensor noise
near zero neither adds crossings nor shifts them by whole samples. The mean (an
accelerometer bias) is removed by a slow running average.
"""
import math


class WavePeriodEstimator:
    """Running dominant period [s] of the samples fed to `update`."""

    HYSTERESIS = 0.25  # of the running RMS: above IMU noise, well below a wave's amplitude

    def __init__(self, initial, minimum, maximum, adaptation):
        if not minimum <= initial <= maximum:
            raise ValueError(f"initial period {initial:g} s outside [{minimum:g}, {maximum:g}] s")
        self.period = float(initial)
        self.minimum, self.maximum, self.adaptation = minimum, maximum, adaptation
        self._averaging_time = 2.0 * maximum
        self.measurements = 0
        self._mean = self._square = None
        self._previous = None  # (t, centred value)
        self._side = 0  # −1 after visiting below −threshold, +1 above +threshold
        self._zero_up = self._zero_down = None  # latest zero crossings, either direction
        self._confirmed = {+1: None, -1: None}  # last confirmed up (+1) and down (−1) crossing times

    def update(self, t, value):
        """Feed the signal's sample at time t [s]; return the current period estimate [s]."""
        if self._mean is None:
            self._mean, self._square, self._previous = value, 0.0, (t, 0.0)
            return self.period
        weight = min(1.0, (t - self._previous[0]) / self._averaging_time)
        self._mean += weight * (value - self._mean)
        x = value - self._mean
        self._square += weight * (x * x - self._square)
        t0, x0 = self._previous
        if (x0 < 0.0) != (x < 0.0) and t > t0:
            crossing = t0 + (t - t0) * x0 / (x0 - x)
            if x >= 0.0:
                self._zero_up = crossing
            else:
                self._zero_down = crossing
        threshold = self.HYSTERESIS * math.sqrt(self._square)
        if x > threshold and self._side <= 0:
            self._confirm(+1, self._zero_up)
        elif x < -threshold and self._side >= 0:
            self._confirm(-1, self._zero_down)
        self._previous = (t, x)
        return self.period

    def _confirm(self, side, crossing):
        self._side = side
        if crossing is None:
            return
        last = self._confirmed[side]
        self._confirmed[side] = crossing
        if last is not None and self.minimum <= crossing - last <= self.maximum:
            self.period += self.adaptation * (crossing - last - self.period)
            self.measurements += 1

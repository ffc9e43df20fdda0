"""Sea-keeping statistics of a uniformly sampled record (wave elevation or a motion).

- Hm0 = 4·std: the spectral significant height, 4√m0 of the record.
- H1/3 by zero up-crossing analysis: the mean of the highest third of the wave heights.
- Significant amplitude 2·std (single amplitude; Rayleigh: mean of the highest third
  of the amplitudes for a narrow band).
- Tz: record length over the number of zero up-crossings.
- Tp: peak of the record's Welch spectrum, smoothed by a cubic fit of log S against
  log f over the band where S ≥ 25 % of its maximum (an argmax of the raw estimate
  scatters by ±10 % on a broad Bretschneider peak; the fit is within ~2.5 %).
"""

import numpy as np
from scipy import signal

PEAK_RESOLUTION = 0.04  # Welch frequency resolution as a fraction of the mean frequency
PEAK_BAND = 0.25  # fit where the estimate is at least this fraction of its maximum


def significant_height(record):
    """Hm0 = 4·std of the record [units of the record]."""
    return 4.0 * float(np.std(record))


def significant_amplitude(record):
    """Significant single amplitude 2·std."""
    return 2.0 * float(np.std(record))


def _upcrossings(record):
    x = np.asarray(record, dtype=float) - np.mean(record)
    return np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0)), x


def highest_third_height(record):
    """H1/3: mean of the highest third of the zero up-crossing wave heights."""
    crossings, x = _upcrossings(record)
    heights = np.array([x[a:b].max() - x[a:b].min() for a, b in zip(crossings[:-1], crossings[1:])])
    if heights.size == 0:
        raise ValueError("record has fewer than two zero up-crossings")
    top = np.sort(heights)[::-1][: max(1, heights.size // 3)]
    return float(top.mean())


def zero_crossing_period(record, dt):
    """Tz [s]: the mean time between zero up-crossings."""
    crossings, _ = _upcrossings(record)
    if crossings.size < 2:
        raise ValueError("record has fewer than two zero up-crossings")
    return float((crossings[-1] - crossings[0]) * dt / (crossings.size - 1))


def peak_period(record, dt):
    """Tp [s] from the smoothed spectrum of the record (see the module docstring)."""
    x = np.asarray(record, dtype=float) - np.mean(record)
    power = np.abs(np.fft.rfft(x)) ** 2
    frequency = np.fft.rfftfreq(x.size, dt)
    mean_frequency = np.sum(frequency * power) / np.sum(power)
    segment = min(x.size, int(round(1.0 / (PEAK_RESOLUTION * mean_frequency * dt))))
    f, s = signal.welch(x, fs=1.0 / dt, nperseg=segment)
    top = int(np.argmax(s[1:])) + 1
    low, high = top, top
    while low > 1 and s[low - 1] >= PEAK_BAND * s[top]:
        low -= 1
    while high < s.size - 1 and s[high + 1] >= PEAK_BAND * s[top]:
        high += 1
    if high - low < 3:
        return float(1.0 / f[top])
    log_f = np.log(f[low : high + 1])
    fit = np.polyfit(log_f, np.log(s[low : high + 1]), 3)
    fine = np.linspace(log_f[0], log_f[-1], 4001)
    return float(np.exp(-fine[np.argmax(np.polyval(fit, fine))]))

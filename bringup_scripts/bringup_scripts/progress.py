"""A progress line for long runs: `[k/N] name: sim t / T s, x.x× real time, ETA ...`.

Shown on a terminal only (rewritten in place at most once a second); in a pipe or a
file it stays quiet, so logs get no carriage-return noise.
"""

import sys
import time


def format_eta(seconds):
    if seconds != seconds or seconds == float("inf"):  # nan or inf: not known yet
        return "?"
    seconds = int(round(seconds))
    minutes, seconds = divmod(seconds, 60)
    hours, minutes = divmod(minutes, 60)
    if hours:
        return f"{hours} h {minutes:02d} min"
    return f"{minutes} min {seconds:02d} s" if minutes else f"{seconds} s"


class Progress:
    """Progress of experiment k of n; `show(clock, duration)` after each clock update."""

    def __init__(
        self, index, count, name, remaining_after=0.0, stream=None, period=1.0, clock=time.monotonic
    ):
        self.index, self.count, self.name = index, count, name
        self.remaining_after = remaining_after  # sim seconds of the experiments after this one
        self.stream = stream if stream is not None else sys.stdout
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.period, self.clock = period, clock
        self.started = None  # (wall, sim) at the first clock seen
        self.last_shown = -float("inf")

    def line(self, t, duration):
        now = self.clock()
        if self.started is None:
            self.started = (now, t)
        wall, sim = now - self.started[0], t - self.started[1]
        factor = sim / wall if wall > 0 and sim > 0 else float("nan")
        eta = (
            (duration - t + self.remaining_after) / factor
            if factor == factor and factor > 0
            else float("nan")
        )
        factor_text = f"{factor:.1f}× real time" if factor == factor else "…× real time"
        return (
            f"[{self.index}/{self.count}] {self.name}: sim {t:.1f} / {duration:.1f} s, {factor_text}, "
            f"ETA {format_eta(eta)}"
        )

    def show(self, t, duration):
        text = self.line(t, duration)
        now = self.clock()
        if not self.enabled or (now - self.last_shown < self.period and t < duration):
            return
        self.last_shown = now
        self.stream.write("\r" + text.ljust(78) + ("\n" if t >= duration else ""))
        self.stream.flush()

    __call__ = show


class CaseProgress:
    """Progress of a batch of cases: `[done/total] cases, x.x cases/min, ETA ...` (with
    `note`, e.g. how many were skipped); `show(done)` after each case, `done()` at the end."""

    def __init__(self, total, note="", stream=None, period=1.0, clock=time.monotonic, skipped=0):
        self.total, self.note = total, note
        self.skipped = skipped  # done before this run (results kept): not in its rate
        self.stream = stream if stream is not None else sys.stdout
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.period, self.clock = period, clock
        self.started = clock()
        self.last_shown = -float("inf")

    def line(self, done):
        wall = self.clock() - self.started
        ran = done - self.skipped
        rate = ran / wall * 60.0 if wall > 0 and ran > 0 else float("nan")
        eta = (self.total - done) / rate * 60.0 if rate == rate else float("nan")
        rate_text = f"{rate:.1f} cases/min" if rate == rate else "… cases/min"
        note = f" ({self.note})" if self.note else ""
        return f"[{done}/{self.total}] cases{note}, {rate_text}, ETA {format_eta(eta)}"

    def show(self, done):
        now = self.clock()
        if not self.enabled or (now - self.last_shown < self.period and done < self.total):
            return
        self.last_shown = now
        self.stream.write("\r" + self.line(done).ljust(78) + ("\n" if done >= self.total else ""))
        self.stream.flush()

    __call__ = show

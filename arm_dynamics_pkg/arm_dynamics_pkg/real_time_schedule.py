"""The real-time mode's schedule: step k is due at t_0 + k·period of the wall clock.

A wall timer wakes the simulator about once a period; a wake-up that comes late (the
machine busy, a collection, a chunk written) takes the steps that fell due meanwhile, at
most MAX_CATCH_UP of them, so simulation time keeps to the wall clock instead of losing
the periods a late timer skips. A step that ends after its period is over (its deadline,
the next step's due time) is a missed deadline; periods beyond the catch-up are skipped
and counted. Waiting (paused, no ship motion) restarts the schedule at the next step.
"""

import math
from collections.abc import Callable

MAX_CATCH_UP = 10  # steps one wake-up may take: a hiccup of up to ten periods is made good


class RealTimeSchedule:
    """Due steps and deadline figures of the real-time mode, against a monotonic clock."""

    def __init__(self, period: float, max_catch_up: int = MAX_CATCH_UP):
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"the real-time period must be a positive number of seconds, not {period}")
        self.period = float(period)
        self.max_catch_up = int(max_catch_up)
        self._due = None  # wall time at which the next step is due
        self.missed_deadlines = 0  # steps that ended after their period
        self.skipped_periods = 0  # periods given up beyond the catch-up
        self.catch_up_steps = 0  # steps taken after another in the same wake-up
        self.lateness_max = 0.0  # [s] largest start of a step after its due time

    def restart(self) -> None:
        """Forget the schedule: the next step is due when it is next asked for."""
        self._due = None

    def due(self, now: float, first: bool = True) -> bool:
        """True when a step is due at wall time `now` (the first one after a restart is).

        For a wake-up's `first` step half a period early counts as due: the timer's phase
        wanders by its jitter around the schedule's, and a step taken a little early is not
        one skipped. Later steps of the wake-up are taken only when owed."""
        if self._due is None:
            self._due = now
        if now - self._due > self.max_catch_up * self.period:
            behind = math.floor((now - self._due) / self.period)
            skipped = behind - self.max_catch_up + 1
            self.skipped_periods += skipped
            self._due += skipped * self.period
        return now >= self._due - (0.5 * self.period if first else 0.0)

    def take_due_steps(
        self, clock: Callable[[], float], ready: Callable[[], bool], step: Callable[[], object]
    ) -> int:
        """One wake-up: while a step is due at `clock()` (at most max_catch_up of them),
        `ready()` says whether it can be taken (False: it waits, and the schedule restarts)
        and `step()` takes it. The number of steps taken."""
        taken = 0
        while taken < self.max_catch_up and self.due(clock(), first=taken == 0):
            if not ready():
                self.restart()
                break
            self.started(clock(), first=taken == 0)
            step()
            self.ended(clock())
            taken += 1
        return taken

    def started(self, now: float, first: bool) -> None:
        """A step starts at `now`; `first` when it is the wake-up's first step."""
        self.lateness_max = max(self.lateness_max, now - self._due)
        if not first:
            self.catch_up_steps += 1

    def ended(self, now: float) -> None:
        """The step started last ended at `now`."""
        if now > self._due + self.period:
            self.missed_deadlines += 1
        self._due += self.period

    def figures(self) -> dict:
        """The counters for /diagnostics."""
        return {
            "missed_deadlines": self.missed_deadlines,
            "skipped_periods": self.skipped_periods,
            "catch_up_steps": self.catch_up_steps,
            "lateness_max_ms": f"{self.lateness_max * 1e3:.2f}",
        }

"""The real-time mode's schedule: the steps a wake-up takes, deadlines and skipped periods."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arm_dynamics_pkg.real_time_schedule import RealTimeSchedule

PERIOD = 0.01


def wake(schedule, now, cost=0.0, ready=lambda: True):
    """One wake-up of the node's loop (RealTimeSchedule.take_due_steps) at wall time `now`,
    each step costing `cost` s: (steps taken, the wall time after them)."""
    clock = [now]

    def step():
        clock[0] += cost

    return schedule.take_due_steps(lambda: clock[0], ready, step), clock[0]


def test_a_punctual_timer_takes_one_step_per_period_and_misses_nothing():
    schedule = RealTimeSchedule(PERIOD)
    jitter = [0.0, 0.3, -0.2, 0.45, -0.45, 0.1] * 20
    taken = [wake(schedule, 1.0 + (k + j) * PERIOD, cost=0.2 * PERIOD)[0] for k, j in enumerate(jitter)]
    assert taken == [1] * len(jitter)
    assert (schedule.missed_deadlines, schedule.skipped_periods, schedule.catch_up_steps) == (0, 0, 0)


def test_a_late_wake_up_takes_the_steps_it_owes_and_counts_the_missed_deadlines():
    schedule = RealTimeSchedule(PERIOD)
    assert wake(schedule, 0.0)[0] == 1  # step 0, due at 0
    # Steps 1..4 are due at 0.01..0.04; the timer comes back only at 0.043.
    assert wake(schedule, 0.043, cost=0.001)[0] == 4
    assert schedule.catch_up_steps == 3
    # Step 1 ends at 0.044 (deadline 0.02), step 2 at 0.045 (0.03), step 3 at 0.046 (0.04);
    # step 4 ends at 0.047 before its deadline 0.05.
    assert schedule.missed_deadlines == 3
    assert schedule.skipped_periods == 0
    assert math.isclose(schedule.lateness_max, 0.033)
    assert wake(schedule, 0.05)[0] == 1  # back on the schedule: step 5, due at 0.05


def test_periods_beyond_the_catch_up_are_skipped_and_counted():
    schedule = RealTimeSchedule(PERIOD, max_catch_up=4)
    wake(schedule, 0.0)
    # Steps 1..25 are due by 0.25: four are taken, 21 given up.
    assert wake(schedule, 0.25)[0] == 4
    assert schedule.skipped_periods == 21
    assert wake(schedule, 0.26)[0] == 1  # step 26's slot: no debt left


def test_a_step_that_must_wait_is_not_taken_and_restarts_the_schedule():
    schedule = RealTimeSchedule(PERIOD)
    wake(schedule, 0.0)
    # Steps 1..3 are due by 0.03, but the first must wait (its inputs are not there).
    assert wake(schedule, 0.03, ready=lambda: False)[0] == 0
    assert wake(schedule, 0.5)[0] == 1  # the debt went with the restart
    assert (schedule.missed_deadlines, schedule.skipped_periods, schedule.catch_up_steps) == (0, 0, 0)
    answers = iter([True, True, False])  # a wake-up owing three steps takes two
    assert wake(schedule, 0.53, ready=lambda: next(answers))[0] == 2
    assert wake(schedule, 0.6)[0] == 1


def test_a_restart_forgets_the_debt_of_a_pause():
    schedule = RealTimeSchedule(PERIOD)
    wake(schedule, 0.0)
    schedule.restart()
    assert wake(schedule, 5.0)[0] == 1
    assert (schedule.missed_deadlines, schedule.skipped_periods) == (0, 0)


@pytest.mark.parametrize("period", [0.0, -0.01, math.nan, math.inf])
def test_a_period_that_is_not_a_positive_number_is_refused(period):
    with pytest.raises(ValueError, match="positive"):
        RealTimeSchedule(period)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(min_value=0.0, max_value=8.0), min_size=1, max_size=60))
def test_simulation_time_keeps_to_the_wall_clock_through_any_hiccups_within_the_catch_up(delays):
    """Wake-ups on a 1-period timer, each delayed by up to 8 periods (a timer that runs
    late skips the periods it missed): after every wake-up the steps taken since the
    first are never behind the wall clock by a whole period, nor ahead by more than half
    of one. A period of 2^-7 s keeps the arithmetic exact, so a boundary is decided by
    the rule, not by rounding."""
    period = 2.0**-7
    schedule = RealTimeSchedule(period)
    steps, tick, start = 0, 0, delays[0] * period
    for delay in delays:
        now = (tick + delay) * period
        steps += wake(schedule, now)[0]
        elapsed = (now - start) / period
        assert math.floor(elapsed) + 1 <= steps <= math.floor(elapsed + 0.5) + 1
        tick = math.floor(tick + delay) + 1  # the timer's next period after this wake-up
    assert schedule.skipped_periods == 0

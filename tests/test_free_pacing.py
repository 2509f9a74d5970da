"""Real-time pacer of the free-running simulator, on a fake wall clock (no sleeps)."""

from __future__ import annotations

import random
from fractions import Fraction

import pytest

from auv_dynamics.pacing import RealTimePacer, exact_factor

MS = 1_000_000
S = 1_000_000_000


class FakeClock:
    def __init__(self, start_ns: int = 123 * S) -> None:
        self.now = start_ns

    def __call__(self) -> int:
        return self.now

    def advance(self, dt_ns: int) -> None:
        self.now += dt_ns


def invariant(p: RealTimePacer, pace) -> None:
    assert p.scheduled_steps(pace.wall_ns) == p.steps_done + pace.lag_steps + pace.slipped_steps


def test_rtf_1_one_step_per_period() -> None:
    clock = FakeClock()
    p = RealTimePacer(1.0, 100 * MS, clock)
    assert p.poll().steps == 0  # nothing due at the start: step 1 ends at 0.1 s
    clock.advance(99_999_999)
    assert p.poll().steps == 0
    clock.advance(1)
    pace = p.poll()
    assert (pace.steps, pace.sim_ns, pace.lag_steps) == (1, 100 * MS, 0)
    for _ in range(10):
        clock.advance(100 * MS)
        assert p.poll().steps == 1
    assert p.steps_done == 11 and p.next_due_wall_ns() == clock.now + 100 * MS


def test_rtf_4_four_times_as_fast() -> None:
    clock = FakeClock()
    p = RealTimePacer(4.0, 100 * MS, clock)
    clock.advance(25 * MS)
    assert p.poll().steps == 1
    clock.advance(50 * MS)
    assert p.poll().steps == 2  # a late timer catches up at once
    clock.advance(925 * MS)  # 1 s of wall in all
    pace = p.poll()
    # 40 due, 3 done: 4 now (the per-tick cap), 20 kept owed (the default lag limit), 13 slipped
    assert (pace.steps, pace.lag_steps, pace.slipped_steps, pace.sim_ns) == (4, 20, 13, 7 * 100 * MS)
    invariant(p, pace)


def test_stalled_wall_clock_hands_out_nothing_then_lag_and_slip_are_reported() -> None:
    clock = FakeClock()
    p = RealTimePacer(1.0, 100 * MS, clock, max_steps_per_tick=4, max_lag_steps=10)
    clock.advance(1 * S)
    assert p.poll().steps == 4  # 10 owed: 4 now, 6 lag
    for _ in range(5):  # the wall clock stands still: nothing new is due, the lag is worked off
        pace = p.poll()
    assert p.steps_done == 10 and pace.steps == 0 and pace.lag_steps == 0
    clock.advance(5 * S)  # a 5 s stall: 50 owed
    pace = p.poll()
    assert (pace.steps, pace.lag_steps, pace.slipped_steps) == (4, 10, 36)
    invariant(p, pace)
    drained = [p.poll() for _ in range(3)]
    assert [d.steps for d in drained] == [4, 4, 2] and drained[-1].lag_steps == 0
    clock.advance(100 * MS)  # pacing resumes from the slipped schedule: one step per period
    pace = p.poll()
    assert pace.steps == 1 and pace.sim_ns == (10 + 14 + 1) * 100 * MS and pace.slipped_steps == 36
    assert p.scheduled_steps(pace.wall_ns) * 100 * MS - pace.sim_ns == 36 * 100 * MS  # sim behind by the slip


def test_clock_going_backwards_is_taken_as_standing_still() -> None:
    clock = FakeClock()
    p = RealTimePacer(1.0, 100 * MS, clock)
    clock.advance(300 * MS)
    assert p.poll().steps == 3
    clock.advance(-200 * MS)
    pace = p.poll()
    assert pace.steps == 0 and pace.wall_ns == 300 * MS and p.clock_regressions == 1
    clock.advance(300 * MS)  # 400 ms on the clock
    assert p.poll().steps == 1


@pytest.mark.parametrize(("rtf", "step_ns"), [(1.0, 10 * MS), (4.0, 100 * MS), (3.0, 100 * MS), (0.1, 10 * MS)])
def test_no_drift_over_1e5_steps(rtf: float, step_ns: int) -> None:
    """A jittery timer for 10^5 steps: the step count is the exact schedule, to the nanosecond."""
    clock = FakeClock(0)
    factor = Fraction(repr(rtf))
    p = RealTimePacer(rtf, step_ns, clock, max_steps_per_tick=8, max_lag_steps=1000)
    rng = random.Random(2)
    period = step_ns * factor.denominator // factor.numerator
    while p.steps_done < 100_000 - 50:
        clock.advance(period + rng.randrange(-period // 3, period // 3 + 1))
        pace = p.poll()
        assert pace.lag_steps == 0 and pace.sim_ns == p.steps_done * step_ns
    total_wall = 100_000 * step_ns * factor.denominator / factor.numerator  # exact rational, for the boundary
    boundary = -(-(100_000 * step_ns * factor.denominator) // factor.numerator)  # first ns with 10^5 steps due
    assert boundary >= total_wall
    clock.now = boundary - 1
    while p.poll().steps:
        pass
    assert p.steps_done == 99_999
    clock.now = boundary
    assert p.poll().steps == 1 and p.steps_done == 100_000 and p.slipped_steps == 0
    assert clock.now - p.anchor_ns == boundary and p.next_due_wall_ns() > boundary


def test_float_rtf_is_taken_at_its_decimal_value() -> None:
    assert exact_factor(0.1) == Fraction(1, 10) and exact_factor(2.5) == Fraction(5, 2)
    clock = FakeClock(0)
    p = RealTimePacer(0.1, 100 * MS, clock)  # one step per wall second
    clock.now = 10**6 * S  # 11.6 days of wall: 10^6 steps owed, exactly
    assert p.scheduled_steps(clock.now) == 10**6 and p.scheduled_steps(clock.now - 1) == 10**6 - 1


@pytest.mark.parametrize("rtf", [0.0, -1.0, float("nan"), float("inf"), True, "1"])
def test_bad_rtf_refused(rtf) -> None:
    with pytest.raises(ValueError):
        RealTimePacer(rtf, 100 * MS, FakeClock())


@pytest.mark.parametrize("kwargs", [{"step_ns": 0}, {"max_steps_per_tick": 0}, {"max_lag_steps": -1},
                                    {"step_ns": 0.1}])
def test_bad_limits_refused(kwargs) -> None:
    args = {"rtf": 1.0, "step_ns": 100 * MS, "clock": FakeClock(), **kwargs}
    with pytest.raises(ValueError):
        RealTimePacer(**args)

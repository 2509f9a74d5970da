"""Real-time pacer of the free-running simulator and its loop-following limit, on a fake wall clock (no sleeps)."""

from __future__ import annotations

import random
from fractions import Fraction

import pytest

from auv_dynamics.pacing import LoopLead, RealTimePacer, exact_factor

pytestmark = pytest.mark.unit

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


# ---------------------------------------------------------------- following the loop (LoopLead + poll(limit))

STEP = 100 * MS


def test_a_held_poll_keeps_one_step_owed_and_slips_the_rest() -> None:
    clock = FakeClock()
    p = RealTimePacer(4.0, STEP, clock)
    clock.advance(25 * MS)
    pace = p.poll(limit=0)  # due, but the loop has not answered
    assert (pace.steps, pace.lag_steps, pace.slipped_steps, pace.held) == (0, 1, 0, True)
    clock.advance(100 * MS)  # 5 due in all, the loop still silent: one stays owed, 4 slip
    pace = p.poll(limit=0)
    assert (pace.steps, pace.lag_steps, pace.slipped_steps) == (0, 1, 4)
    invariant(p, pace)
    pace = p.poll(limit=3)  # the answer came: the owed step at once, no burst
    assert (pace.steps, pace.lag_steps, pace.held) == (1, 0, False)
    clock.advance(25 * MS)  # and from there RTF 4 again
    assert p.poll(limit=5).steps == 1
    assert p.poll(limit=5).steps == 0
    assert p.steps_done * STEP / (clock.now - p.anchor_ns) == pytest.approx(200 / 150)  # achieved RTF < 4


def test_a_limit_above_the_schedule_changes_nothing() -> None:
    clock, free_clock = FakeClock(), FakeClock()
    limited, free = RealTimePacer(4.0, STEP, clock), RealTimePacer(4.0, STEP, free_clock)
    for dt in (25, 75, 10, 50, 25):
        clock.advance(dt * MS)
        free_clock.advance(dt * MS)
        a, b = limited.poll(limit=4), free.poll()
        assert (a.steps, a.lag_steps, a.slipped_steps, a.held) == (b.steps, b.lag_steps, b.slipped_steps, False)
    assert limited.poll(limit=0).held is False  # nothing due: a zero limit holds nothing


@pytest.mark.parametrize("limit", [-1, 1.0, True])
def test_bad_limit_refused(limit) -> None:
    with pytest.raises(ValueError):
        RealTimePacer(1.0, STEP, FakeClock()).poll(limit)


def test_lead_zero_lets_the_step_from_t_go_once_every_stream_answered_t() -> None:
    lead = LoopLead(("actuators", "reference"), STEP, max_lead_ns=0)
    assert lead.limit(0) == 1  # the first step: nothing to answer yet (both count as stamped at the start)
    assert lead.limit(STEP) == 0
    assert lead.heard("actuators", STEP) and lead.limit(STEP) == 0  # the reference still owes t = 0.1 s
    assert lead.slowest() == ("reference", 0)
    assert lead.heard("reference", 3 * STEP) and lead.limit(STEP) == 1  # the slowest counts
    assert not lead.heard("reference", 2 * STEP)  # an older answer is not news
    lead.heard("actuators", 3 * STEP)
    assert lead.limit(STEP) == 3 and lead.limit(3 * STEP) == 1 and lead.limit(4 * STEP) == 0


def test_a_lead_lets_the_world_run_that_far_ahead() -> None:
    lead = LoopLead(("actuators",), STEP, max_lead_ns=2 * STEP, start_ns=5 * S)
    assert lead.limit(5 * S) == 3  # from 5.0, 5.1 and 5.2 s
    assert lead.limit(5 * S + 250 * MS) == 0
    lead.heard("actuators", 5 * S + 50 * MS)  # between steps: the floor
    assert lead.limit(5 * S + 200 * MS) == 1


def test_a_wait_is_measured_on_the_wall_clock_and_a_silent_stream_is_given_up() -> None:
    lead = LoopLead(("actuators", "reference"), STEP, max_lead_ns=0, max_wait_ns=1 * S)
    lead.heard("actuators", STEP)
    assert lead.held(STEP, wall_ns=10 * S) == [] and lead.waits == 1
    assert lead.held(STEP, wall_ns=10 * S + 999 * MS) == []
    assert lead.waiting_ns(10 * S + 500 * MS) == 500 * MS
    assert lead.held(STEP, wall_ns=11 * S) == ["reference"]  # silent 1 s wall: an outage, not scheduling
    assert lead.give_ups == ["reference"] and lead.waited_ns == 1 * S and lead.waiting_since is None
    assert lead.limit(STEP) == 1  # only the actuators are followed now
    lead.heard("actuators", 5 * STEP)
    assert lead.limit(2 * STEP) == 4
    assert lead.heard("reference", 2 * STEP)  # heard again: followed again, and it is the slowest
    assert lead.limit(2 * STEP) == 1 and lead.limit(3 * STEP) == 0


def test_every_stream_given_up_means_no_limit_and_a_short_wait_is_released() -> None:
    lead = LoopLead(("actuators",), STEP, max_lead_ns=0, max_wait_ns=200 * MS)
    lead.held(STEP, 0)
    lead.released(50 * MS)  # answered in time
    assert lead.waited_ns == 50 * MS and lead.give_ups == []
    lead.held(STEP, 1 * S)
    assert lead.held(STEP, 1 * S + 200 * MS) == ["actuators"] and lead.limit(STEP) is None


@pytest.mark.parametrize("kwargs", [{"streams": ()}, {"streams": ("a", "a")}, {"step_ns": 0}, {"max_lead_ns": -1},
                                    {"max_wait_ns": 0}, {"max_lead_ns": 0.5}])
def test_bad_loop_lead_refused(kwargs) -> None:
    args = {"streams": ("actuators",), "step_ns": STEP, "max_lead_ns": 0, **kwargs}
    with pytest.raises(ValueError):
        LoopLead(**args)

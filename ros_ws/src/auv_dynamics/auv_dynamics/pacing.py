"""The simulator's real-time pacer for the free-running mode: how many control steps are due now.

Free-running, the simulator steps on a timer so that sim time = RTF x wall time since the start.
Counting steps per timer callback would drift with every late callback; instead the pacer derives
the number of steps due from the wall clock alone, in integers: the real-time factor is held as an
exact fraction (of its shortest decimal form, so 0.1 is 1/10) and step k is due once
elapsed_wall_ns * num >= k * step_ns * den. No float is ever accumulated, so after 10^5 or 10^9
steps the schedule is still exact to the nanosecond.

Falling behind: at most `max_steps_per_tick` steps are handed out per call (a slow machine must
not freeze the node's executor in one burst); what is still owed is reported as `lag_steps`. A lag
beyond `max_lag_steps` (a stall, a debugger pause) is not caught up at all: the excess is dropped
from the schedule (`slipped_steps`, cumulative) and pacing resumes from there, so a long stall
costs sim time, reported, never a long burst afterwards. At every call:
    floor(RTF * elapsed / step) == steps_done + lag_steps + slipped_steps   (all integers)
The wall clock is injected (integer ns, monotonic); a clock that stands still hands out nothing,
one that goes backwards is taken as standing still (counted).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

NS_PER_S = 1_000_000_000
DEFAULT_MAX_STEPS_PER_TICK = 4  # a timer callback absorbs three missed periods at once
DEFAULT_MAX_LAG_STEPS = 20  # 2 s at 10 Hz kept owed; a longer stall slips the schedule


def exact_factor(rtf: float) -> Fraction:
    """The real-time factor as an exact fraction of its shortest decimal form; > 0 and finite."""
    if isinstance(rtf, bool) or not isinstance(rtf, int | float | Fraction):
        raise ValueError(f"real-time factor must be a number, got {rtf!r}")
    if isinstance(rtf, Fraction):
        factor = rtf
    else:
        if not math.isfinite(rtf):
            raise ValueError(f"real-time factor must be finite, got {rtf!r}")
        factor = Fraction(repr(float(rtf)))
    if factor <= 0:
        raise ValueError(f"real-time factor must be > 0, got {rtf!r}")
    return factor


@dataclass(frozen=True)
class Pace:
    """One poll: run `steps` control steps now."""

    steps: int
    lag_steps: int  # still owed after these steps (0 when keeping up)
    slipped_steps: int  # dropped from the schedule so far, cumulative
    sim_ns: int  # sim time once these steps are done
    wall_ns: int  # elapsed wall time of this poll

    @property
    def behind(self) -> bool:
        return self.lag_steps > 0


class RealTimePacer:
    """Control steps of `step_ns` paced at `rtf` x the injected wall clock; anchored at construction."""

    def __init__(self, rtf: float, step_ns: int, clock: Callable[[], int],
                 max_steps_per_tick: int = DEFAULT_MAX_STEPS_PER_TICK,
                 max_lag_steps: int = DEFAULT_MAX_LAG_STEPS) -> None:
        self.factor = exact_factor(rtf)
        for name, v, low in (("step_ns", step_ns, 1), ("max_steps_per_tick", max_steps_per_tick, 1),
                             ("max_lag_steps", max_lag_steps, 0)):
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")
        self.step_ns = step_ns
        self.max_steps_per_tick = max_steps_per_tick
        self.max_lag_steps = max_lag_steps
        self.clock = clock
        self.anchor_ns = int(clock())
        self.steps_done = 0
        self.slipped_steps = 0
        self.clock_regressions = 0
        self._last_wall = 0

    def scheduled_steps(self, wall_ns: int) -> int:
        """floor(RTF * wall / step): the steps the schedule asks for by elapsed wall time wall_ns."""
        return (wall_ns * self.factor.numerator) // (self.factor.denominator * self.step_ns)

    def poll(self) -> Pace:
        """Steps to run now (and the caller must run exactly that many before the next poll)."""
        wall = int(self.clock()) - self.anchor_ns
        if wall < self._last_wall:
            self.clock_regressions += 1
            wall = self._last_wall
        self._last_wall = wall
        owed = self.scheduled_steps(wall) - self.slipped_steps - self.steps_done
        steps = min(owed, self.max_steps_per_tick)
        lag = owed - steps
        if lag > self.max_lag_steps:
            self.slipped_steps += lag - self.max_lag_steps
            lag = self.max_lag_steps
        self.steps_done += steps
        return Pace(steps, lag, self.slipped_steps, self.steps_done * self.step_ns, wall)

    def next_due_wall_ns(self) -> int:
        """Absolute clock time at which the next step falls due (for a one-shot timer)."""
        k = self.steps_done + self.slipped_steps + 1
        num, den = self.factor.numerator, self.factor.denominator
        return self.anchor_ns + -(-(k * self.step_ns * den) // num)  # ceil: the first wall ns it is due

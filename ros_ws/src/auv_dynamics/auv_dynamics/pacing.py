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

Following the loop (`LoopLead`): on a loaded machine an autopilot process can get no CPU for a
few hundred ms of wall time, which at RTF 4 is a second of sim time: the pacer alone would run the
world on while the estimate froze, and the controller would rightly hold on a stale input. So the
caller may cap a poll (`poll(limit)`): the step from sim time t is taken only once every followed
stream (actuator state, guidance reference) has answered t - `max_lead` (0: answered t itself).
While capped, at most one step stays owed (taken the moment the loop answers) and the rest of
the schedule slips: a late graph lowers the achieved real-time factor, it does not starve the
controller. A stream silent for `max_wait` of wall time is a real outage, not scheduling: it is
given up (no longer followed until it is heard again with a newer stamp), the world runs on and
the autopilot's own staleness checks report it.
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
    held: bool = False  # the caller's limit gave fewer steps than the schedule asked for

    @property
    def behind(self) -> bool:
        return self.lag_steps > 0

    @property
    def achieved_factor(self) -> float | None:
        """Sim time over wall time since the anchor (None before any wall time passed)."""
        return self.sim_ns / self.wall_ns if self.wall_ns > 0 else None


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

    def poll(self, limit: int | None = None) -> Pace:
        """Steps to run now (and the caller must run exactly that many before the next poll).

        `limit` (>= 0, None = no limit) caps the steps the caller may take now (`LoopLead`): when
        it cuts the schedule's steps, one step stays owed and the rest slips (`held`).
        """
        if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 0):
            raise ValueError(f"limit must be None or an integer >= 0, got {limit!r}")
        wall = int(self.clock()) - self.anchor_ns
        if wall < self._last_wall:
            self.clock_regressions += 1
            wall = self._last_wall
        self._last_wall = wall
        owed = self.scheduled_steps(wall) - self.slipped_steps - self.steps_done
        steps = min(owed, self.max_steps_per_tick)
        held = limit is not None and limit < steps
        if held:
            steps = limit  # type: ignore[assignment]
        lag = owed - steps
        keep = min(1, self.max_lag_steps) if held else self.max_lag_steps
        if lag > keep:
            self.slipped_steps += lag - keep
            lag = keep
        self.steps_done += steps
        return Pace(steps, lag, self.slipped_steps, self.steps_done * self.step_ns, wall, held)

    def next_due_wall_ns(self) -> int:
        """Absolute clock time at which the next step falls due (for a one-shot timer)."""
        k = self.steps_done + self.slipped_steps + 1
        num, den = self.factor.numerator, self.factor.denominator
        return self.anchor_ns + -(-(k * self.step_ns * den) // num)  # ceil: the first wall ns it is due


DEFAULT_MAX_WAIT_NS = NS_PER_S  # 1 s of wall time without an answer: an outage, not scheduling


class LoopLead:
    """How many steps the simulator may take now: never more than `max_lead_ns` ahead of the loop.

    `streams` are the followed outputs of the autopilot (each answers a step with its stamp);
    `heard` records the newest stamp of each, a stream not heard yet counts as stamped at
    `start_ns`. The step from sim time t is allowed while slowest + max_lead >= t (`limit`). The
    caller reports whether the pacer was held by that limit (`held` / `released`, on the injected
    wall clock): a wait that reaches `max_wait_ns` gives up the streams that hold the world, until
    each is heard again with a newer stamp.
    """

    def __init__(self, streams: tuple[str, ...], step_ns: int, max_lead_ns: int,
                 max_wait_ns: int = DEFAULT_MAX_WAIT_NS, start_ns: int = 0) -> None:
        if not streams or len(set(streams)) != len(streams):
            raise ValueError(f"streams must be distinct names, at least one, got {streams!r}")
        for name, v, low in (("step_ns", step_ns, 1), ("max_lead_ns", max_lead_ns, 0), ("max_wait_ns", max_wait_ns, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")
        self.streams = tuple(streams)
        self.step_ns = step_ns
        self.max_lead_ns = max_lead_ns
        self.max_wait_ns = max_wait_ns
        self.newest: dict[str, int] = dict.fromkeys(self.streams, start_ns)
        self.given_up: set[str] = set()
        self.waiting_since: int | None = None
        self.waits = 0  # times a due step waited for the loop
        self.waited_ns = 0  # wall time of the completed waits
        self.give_ups: list[str] = []  # streams given up, in order (an outage each)

    def heard(self, stream: str, stamp_ns: int) -> bool:
        """Record an answer; True when it is newer than the stream's newest (it may release a wait)."""
        if stamp_ns <= self.newest[stream]:
            return False
        self.newest[stream] = stamp_ns
        self.given_up.discard(stream)
        return True

    def slowest(self) -> tuple[str, int] | None:
        """(stream, stamp) of the followed stream furthest behind; None when every stream is given up."""
        followed = [(self.newest[s], s) for s in self.streams if s not in self.given_up]
        if not followed:
            return None
        stamp, stream = min(followed)
        return stream, stamp

    def limit(self, sim_ns: int) -> int | None:
        """Steps the simulator may take from sim time sim_ns (None: no limit, nothing followed)."""
        slowest = self.slowest()
        if slowest is None:
            return None
        return max((slowest[1] + self.max_lead_ns - sim_ns) // self.step_ns + 1, 0)

    def held(self, sim_ns: int, wall_ns: int) -> list[str]:
        """A due step was refused at sim_ns: wait on; the streams given up now (after max_wait), if any."""
        if self.waiting_since is None:
            self.waiting_since = wall_ns
            self.waits += 1
            return []
        if wall_ns - self.waiting_since < self.max_wait_ns:
            return []
        late = [s for s in self.streams if s not in self.given_up and self.newest[s] + self.max_lead_ns < sim_ns]
        self.given_up.update(late)
        self.give_ups.extend(late)
        self.released(wall_ns)
        return late

    def released(self, wall_ns: int) -> None:
        """The pacer was not held: a wait in progress is over."""
        if self.waiting_since is not None:
            self.waited_ns += max(wall_ns - self.waiting_since, 0)
            self.waiting_since = None

    def waiting_ns(self, wall_ns: int) -> int:
        """Wall time waited so far, the current wait included."""
        current = 0 if self.waiting_since is None else max(wall_ns - self.waiting_since, 0)
        return self.waited_ns + current

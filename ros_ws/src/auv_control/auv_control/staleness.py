"""The controller's free-running input policy: latest estimate and reference, each with an age limit.

Lockstep, the controller answers one step with that step's inputs. Free-running it ticks at its
control rate on whatever came last, so it must know when "last" is too old to fly on: an estimate
or reference older than `max_age_ns` at the tick (age > max_age; exactly max_age is still fresh)
makes the tick a hold (zero wrench) with a reason naming the input and its age, ERROR level. It
recovers by itself on the first tick whose inputs are fresh again, and says so (`resumed`), so the
node can reset the law: its integrators saw none of the hold.

Refused on arrival (each with a reason for /diagnostics): a non-finite value, a stamp more than
`future_tolerance_ns` ahead of the clock (the sender's clock and ours disagree: trusting it would
make a frozen input look fresh), a stamp not newer than the one held (a duplicate or a reordered
older message: the latest must stay the latest).

The law's dt is the time since its previous compute on the tick clock, bounded to [min_dt, max_dt]:
timer jitter must not hand the derivative a near-zero dt nor the integrator a long gap; the first
compute and the first after a hold get the nominal period. All times are integer ns on the clock
the node passes in, which must be the stamps' time base.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

NS_PER_S = 1_000_000_000
OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels, without importing ROS

ESTIMATE = "estimate"
REFERENCE = "reference"


def _fmt(t_ns: int) -> str:
    return f"{t_ns / NS_PER_S:.3f} s"


def non_finite(value: object) -> list[str]:
    """Paths of non-finite numbers in a float, array, sequence or (nested) dataclass."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return []
    if isinstance(value, float | int | np.floating | np.integer):
        return [] if math.isfinite(float(value)) else ["value"]
    if isinstance(value, np.ndarray):
        return [] if value.dtype.kind not in "fc" or np.all(np.isfinite(value)) else ["value"]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [f.name if p == "value" else f"{f.name}.{p}"
                for f in dataclasses.fields(value) for p in non_finite(getattr(value, f.name))]
    if isinstance(value, list | tuple):
        return [f"[{i}]" for i, v in enumerate(value) if non_finite(v)]
    return []


@dataclass(frozen=True)
class Tick:
    """What one control tick does: compute the law on (state, reference, dt), or hold zero wrench."""

    compute: bool
    state: object | None
    reference: object | None
    dt: float  # seconds for the law (compute only; 0.0 on a hold)
    level: int  # OK, WARN (not started: no input yet), ERROR (an input went stale, or the clock jumped)
    reason: str  # '' when computing; else what is missing or stale, and by how much
    resumed: bool = False  # first compute after a hold: reset the law before using it


@dataclass
class _Held:
    stamp_ns: int
    value: object


class StalenessGate:
    """Latest estimate and reference with their stamps; `tick(now)` decides compute or hold."""

    def __init__(self, control_period_ns: int, max_age_ns: int, future_tolerance_ns: int = 0,
                 min_dt_ns: int | None = None, max_dt_ns: int | None = None) -> None:
        """Defaults: dt bounded to [period / 2, 2 period]."""
        for name, v in (("control_period_ns", control_period_ns), ("max_age_ns", max_age_ns)):
            if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
                raise ValueError(f"{name} must be an integer > 0, got {v!r}")
        if isinstance(future_tolerance_ns, bool) or not isinstance(future_tolerance_ns, int) or future_tolerance_ns < 0:
            raise ValueError(f"future_tolerance_ns must be an integer >= 0, got {future_tolerance_ns!r}")
        self.period_ns = control_period_ns
        self.max_age_ns = max_age_ns
        self.future_tolerance_ns = future_tolerance_ns
        self.min_dt_ns = control_period_ns // 2 if min_dt_ns is None else min_dt_ns
        self.max_dt_ns = 2 * control_period_ns if max_dt_ns is None else max_dt_ns
        if not 0 < self.min_dt_ns <= control_period_ns <= self.max_dt_ns:
            raise ValueError(f"need 0 < min_dt {self.min_dt_ns} <= period {control_period_ns} <= max_dt "
                             f"{self.max_dt_ns} (ns)")
        self._inputs: dict[str, _Held | None] = {ESTIMATE: None, REFERENCE: None}
        self.last_tick_ns: int | None = None
        self.last_compute_ns: int | None = None
        self.holding = True
        self.refused: dict[str, int] = {ESTIMATE: 0, REFERENCE: 0}

    # ------------------------------------------------------------------ inputs
    def offer_estimate(self, stamp_ns: int, state: object, now_ns: int) -> str:
        """'' when it is now the latest estimate, else why it was refused."""
        return self._offer(ESTIMATE, stamp_ns, state, now_ns)

    def offer_reference(self, stamp_ns: int, reference: object, now_ns: int) -> str:
        """'' when it is now the latest reference, else why it was refused."""
        return self._offer(REFERENCE, stamp_ns, reference, now_ns)

    def _offer(self, name: str, stamp_ns: int, value: object, now_ns: int) -> str:
        reason = self._refusal(name, stamp_ns, value, now_ns)
        if reason:
            self.refused[name] += 1
            return reason
        self._inputs[name] = _Held(stamp_ns, value)
        return ""

    def _refusal(self, name: str, stamp_ns: int, value: object, now_ns: int) -> str:
        if isinstance(stamp_ns, bool) or not isinstance(stamp_ns, int):
            return f"{name}: stamp {stamp_ns!r} is not integer nanoseconds"
        bad = non_finite(value)
        if bad:
            return f"{name}: non-finite {', '.join(bad[:3])}"
        if stamp_ns > now_ns + self.future_tolerance_ns:
            return (f"{name}: stamp {_fmt(stamp_ns)} is {(stamp_ns - now_ns) / NS_PER_S:.3f} s ahead of the clock "
                    f"{_fmt(now_ns)} (tolerance {self.future_tolerance_ns / NS_PER_S:.3f} s): clock mismatch")
        held = self._inputs[name]
        if held is not None and stamp_ns <= held.stamp_ns:
            kind = "duplicate" if stamp_ns == held.stamp_ns else "older than the held one"
            return f"{name}: stamp {_fmt(stamp_ns)} {kind} ({_fmt(held.stamp_ns)})"
        return ""

    def age_s(self, name: str, now_ns: int) -> float | None:
        held = self._inputs[name]
        return None if held is None else (now_ns - held.stamp_ns) / NS_PER_S

    # ------------------------------------------------------------------ tick
    def tick(self, now_ns: int) -> Tick:
        """The decision for the control tick at clock now_ns."""
        if self.last_tick_ns is not None and now_ns < self.last_tick_ns:
            # the clock jumped back (a restarted sim clock): what we hold is from its future
            back = (self.last_tick_ns - now_ns) / NS_PER_S
            self._inputs = {ESTIMATE: None, REFERENCE: None}
            self.last_tick_ns = now_ns
            self.last_compute_ns = None
            self.holding = True
            return Tick(False, None, None, 0.0, ERROR, f"clock jumped back {back:.3f} s: inputs dropped, holding")
        self.last_tick_ns = now_ns
        missing, stale = [], []
        for name, held in self._inputs.items():
            if held is None:
                missing.append(f"no {name} yet")
            elif now_ns - held.stamp_ns > self.max_age_ns:
                stale.append(f"{name} stale: {(now_ns - held.stamp_ns) / NS_PER_S:.3f} s old "
                             f"(max {self.max_age_ns / NS_PER_S:.3f} s)")
        if missing or stale:
            self.holding = True
            self.last_compute_ns = None
            level = ERROR if stale else WARN
            return Tick(False, None, None, 0.0, level, "; ".join(stale + missing) + ": zero wrench")
        resumed = self.holding
        self.holding = False
        if self.last_compute_ns is None:
            dt_ns = self.period_ns
        else:
            dt_ns = min(max(now_ns - self.last_compute_ns, self.min_dt_ns), self.max_dt_ns)
        self.last_compute_ns = now_ns
        est, ref = self._inputs[ESTIMATE], self._inputs[REFERENCE]
        return Tick(True, est.value, ref.value, dt_ns / NS_PER_S, OK, "", resumed)  # type: ignore[union-attr]


DEFAULT_MAX_AGE_PERIODS = 3  # free_running.max_age unset: three control periods


def default_max_age_ns(control_period_ns: int) -> int:
    """The age limit when the parameter is unset: three control periods."""
    return DEFAULT_MAX_AGE_PERIODS * control_period_ns

"""Command watchdog on sim time: no valid wrench for `timeout` seconds -> zero thrust.

In the lockstep graph a wrench arrives every step, so silence is not the failure to catch: a
controller that keeps publishing NaN (rejected, last good value held) would otherwise hold an
old thrust forever. The watchdog therefore counts from the last *valid* wrench, and it is driven
by the message stamps (integer ns of sim time), never a wall timer, so a run replays identically.
It trips when the age reaches the timeout (age >= timeout), and resets on the next valid wrench.
Before any valid wrench it is tripped (there is nothing to hold). A stamp older than the last
valid one (a restarted simulation) counts as age 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Watchdog", "WatchdogState"]

from auv_common.stamps import NS_PER_S


@dataclass(frozen=True)
class WatchdogState:
    """tripped: thrust must be zero. age_s: since the last valid wrench (None: never had one)."""

    tripped: bool
    age_s: float | None

    @property
    def message(self) -> str:
        if not self.tripped:
            return "ok"
        if self.age_s is None:
            return "no valid wrench received yet; thrust zero"
        return f"no valid wrench for {self.age_s:.3g} s; thrust zero"


class Watchdog:
    """Feed it every wrench's stamp and validity; it says whether thrust must be cut."""

    def __init__(self, timeout_s: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f"watchdog timeout must be a finite number of seconds > 0, got {timeout_s!r}")
        self.timeout_ns = int(round(timeout_s * NS_PER_S))
        self.last_valid_ns: int | None = None

    def update(self, t_ns: int, valid: bool) -> WatchdogState:
        if valid:
            self.last_valid_ns = t_ns
        if self.last_valid_ns is None:
            return WatchdogState(tripped=True, age_s=None)
        age_ns = max(0, t_ns - self.last_valid_ns)
        return WatchdogState(tripped=age_ns >= self.timeout_ns, age_s=age_ns / NS_PER_S)

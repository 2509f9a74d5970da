"""Free-running input policy shared by the nodes: accept a message only if its stamp moves forward.

Lockstep, each node waits for one awaited stamp. Free-running, a node acts on each message as it
arrives, so the only rule left is order: a stamp older than the last accepted one (a reordered or
replayed message) is refused, and so is a non-finite message. `strict` (planner, thruster node:
one answer per stamp) also refuses an equal stamp; the simulator's actuator input is not strict (a
re-sent state for the same stamp simply replaces the held one). Pure: no rclpy.
"""

from __future__ import annotations

from auv_common.stamps import NS_PER_S


class ForwardStamps:
    """The last accepted stamp of one input; `offer` says why a message is refused ('' = accepted)."""

    def __init__(self, name: str, strict: bool = True) -> None:
        self.name = name
        self.strict = strict
        self.last_ns: int | None = None
        self.accepted = 0
        self.refused = 0

    def offer(self, stamp_ns: int, problem: str = "") -> str:
        """'' when the message is accepted (and its stamp becomes the last), else the refusal reason."""
        reason = problem or self._order(stamp_ns)
        if reason:
            self.refused += 1
            return reason
        self.last_ns = stamp_ns
        self.accepted += 1
        return ""

    def _order(self, stamp_ns: int) -> str:
        if isinstance(stamp_ns, bool) or not isinstance(stamp_ns, int):
            return f"{self.name}: stamp {stamp_ns!r} is not integer nanoseconds"
        last = self.last_ns
        if last is None or stamp_ns > last or (stamp_ns == last and not self.strict):
            return ""
        kind = "duplicate of" if stamp_ns == last else "older than"
        return f"{self.name}: stamp {stamp_ns / NS_PER_S:.3f} s {kind} the last accepted ({last / NS_PER_S:.3f} s)"

"""The run's events, read off /diagnostics: what a person watching the run would want to be told.

Every node reports through `auv_common.ros.diagnostics.Diagnostics`: each /diagnostics message holds
the node's own status first, then the one-off statuses queued since its last tick (a fault, a law
swap, a pause, a monitor trip, a refused input). So an event is

* every status after the first of a message (an explicit event; refused inputs are grouped by
  what was refused, since one forged stream can bring thousands), and
* every change of a node's own status level (OK -> WARN "tracking; dvl silent 2.1 s" -> OK), which
  is how a sensor timeout or a recovery shows.

The same log serves the terminal (live, as messages arrive), the summary and the report (from the
bag), so all three say the same thing. Pure module: works on rclpy and rosbags messages alike.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

from auv_common.stamps import header_ns

LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
REJECTED = ": input rejected"
MAX_EVENTS = 500  # kept in a summary; more are counted, not listed


def level_name(level: object) -> str:
    """A DiagnosticStatus level (an int, or a byte as rclpy gives it) as its name."""
    value = level[0] if isinstance(level, bytes | bytearray) else int(level)
    return LEVELS.get(value, str(value))


@dataclass(frozen=True)
class Event:
    t: float  # sim time, s (the stamp of the /diagnostics message that carried it)
    node: str
    level: str
    message: str
    count: int = 1  # refused inputs of one kind: how many (the first is the one listed)

    def line(self) -> str:
        """One terminal line: '[  30.000 s] WARN  thrusters: failed thrusters: T3'."""
        more = f" (x{self.count})" if self.count > 1 else ""
        return f"[{self.t:9.3f} s] {self.level:<5} {self.node}: {self.message}{more}"

    def as_dict(self) -> dict:
        return asdict(self)


class EventLog:
    """Events in the order their /diagnostics messages are offered (stamp order from a bag)."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self.dropped = 0
        self._levels: dict[str, str] = {}  # node -> level of its last own status
        self._rejections: dict[tuple[str, str], int] = {}  # (node, what) -> index in events

    def offer(self, msg: object) -> list[Event]:
        """The new events one /diagnostics message brings (a refusal of a kind already seen only counts)."""
        t = round(header_ns(msg) / 1e9, 3)
        statuses = list(msg.status)
        if not statuses:
            return []
        new: list[Event] = []
        own = statuses[0]
        level = level_name(own.level)
        before = self._levels.get(own.name)
        self._levels[own.name] = level
        # A level change is an event unless the node says why in the same message (a pause, a trip).
        explained = any((st.hardware_id or st.name) == own.name for st in statuses[1:])
        if before is not None and before != level and not explained:
            new.append(Event(t, own.name, level, f"status {before} -> {level}: {own.message}"))
            self._append(new[-1])
        for status in statuses[1:]:
            node = status.hardware_id or status.name
            if status.name.endswith(REJECTED):
                key = (node, status.message.split(":", 1)[0])  # the refused topic or input
                index = self._rejections.get(key)
                if index is not None:
                    if index >= 0:
                        old = self.events[index]
                        self.events[index] = Event(old.t, old.node, old.level, old.message, old.count + 1)
                    continue
                new.append(Event(t, node, level_name(status.level), f"refused {status.message}"))
                self._rejections[key] = self._append(new[-1])
            else:
                new.append(Event(t, node, level_name(status.level), status.message))
                self._append(new[-1])
        return new

    def _append(self, event: Event) -> int:
        """Keep `event` (its index) unless MAX_EVENTS are kept already (then -1: only counted)."""
        if len(self.events) >= MAX_EVENTS:
            self.dropped += 1
            return -1
        self.events.append(event)
        return len(self.events) - 1

    def summary(self) -> list[dict]:
        return [e.as_dict() for e in self.events]


def events_from_messages(messages: Iterable[object]) -> EventLog:
    """The event log of /diagnostics messages in recorded order."""
    log = EventLog()
    for msg in messages:
        log.offer(msg)
    return log

"""Bounded reorder buffer: sensor samples arriving out of order come out in (stamp, topic rank) order.

Free-running, nothing tells the estimator that a stamp is complete, so it waits a short window
instead. A sample is held until the horizon (newest stamp seen, or the receiver's clock when one
is given, minus `window_ns`) passes it, then released in (stamp, rank) order, rank being the
topic's place in `topics` (the lockstep's tie-break, `SENSOR_KEYS`). Guarantee: a sample whose
arrival lags the horizon source (the newest stamp seen or the clock) by at most the window is
never refused as late. Anything stamped before the watermark (the highest horizon released up
to) is refused as late, so released stamps never go backwards and the filter never has to fuse
into the past.

Order equal to the lockstep's: the lockstep estimator fuses each step's delivered samples sorted
by (stamp, rank), the steps in order; this buffer releases everything in (stamp, rank) order.
The two agree exactly when no sample is delivered in a later step than a sample with a larger
(stamp, rank), i.e. every delayed sample is stamped inside or on the start of the step that
delivers it (a USBL pinging on the control grid with a delay of at most one control period), and
every arrival lags by at most the window. With a longer delay the lockstep fuses the fix late
into the current state while this buffer (with a window covering the delay) fuses it at its own
stamp, which is the better estimate, not a reproduction.

Bounds: at most `max_held` samples wait; beyond that the oldest is released early (counted in
`overflow_released`), so a flood of non-monotonic stamps costs bounded memory and never blocks
the stream. Duplicates of a held or recently released (topic, stamp) are refused. Every refusal
comes back as a reason for the node to count on /diagnostics.
"""

from __future__ import annotations

import heapq
import itertools
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from auv_common.stamps import NS_PER_S

DEFAULT_WINDOW_NS = 50_000_000  # 0.05 s: covers DDS jitter and the cross-topic order of one physics step
DEFAULT_MAX_HELD = 1_000  # > 0.05 s of every sensor at its maximum rate, far below any memory concern


def _fmt(t_ns: int) -> str:
    return f"{t_ns / NS_PER_S:.3f} s"


@dataclass(frozen=True, slots=True)
class Released:
    """One sample leaving the buffer, in release order."""

    stamp_ns: int
    topic: str
    sample: object


class ReorderBuffer:
    """Hold samples for `window_ns` of stamp time (or up to `max_held`), release in (stamp, rank) order."""

    def __init__(self, topics: Sequence[str], window_ns: int = DEFAULT_WINDOW_NS, max_held: int = DEFAULT_MAX_HELD,
                 future_tolerance_ns: int | None = None) -> None:
        """future_tolerance_ns: with a clock passed to offer(), stamps beyond now + this are refused."""
        if len(set(topics)) != len(topics) or not topics:
            raise ValueError(f"topics must be distinct and non-empty, got {tuple(topics)}")
        if isinstance(window_ns, bool) or not isinstance(window_ns, int) or window_ns < 0:
            raise ValueError(f"window must be an integer >= 0 ns, got {window_ns!r}")
        if isinstance(max_held, bool) or not isinstance(max_held, int) or max_held < 1:
            raise ValueError(f"max_held must be an integer >= 1, got {max_held!r}")
        if future_tolerance_ns is not None and (not isinstance(future_tolerance_ns, int) or future_tolerance_ns < 0):
            raise ValueError(f"future tolerance must be an integer >= 0 ns or None, got {future_tolerance_ns!r}")
        self.topics = tuple(topics)
        self.rank = {topic: i for i, topic in enumerate(self.topics)}
        self.window_ns = window_ns
        self.max_held = max_held
        self.future_tolerance_ns = future_tolerance_ns
        self._heap: list[tuple[int, int, int, str, object]] = []  # (stamp, rank, seq, topic, sample)
        self._held_keys: set[tuple[str, int]] = set()
        self._recent: deque[tuple[str, int]] = deque(maxlen=max_held)  # released keys, to name duplicates
        self._recent_set: set[tuple[str, int]] = set()
        self._seq = itertools.count()
        self.newest_ns: int | None = None
        self.watermark_ns: int | None = None  # stamps below are late
        self.last_released_ns: int | None = None
        self.overflow_released = 0
        self.refused: dict[str, int] = {"late": 0, "duplicate": 0, "future": 0, "invalid": 0}

    # ------------------------------------------------------------------ queries
    def __len__(self) -> int:
        return len(self._heap)

    @property
    def oldest_held_ns(self) -> int | None:
        return self._heap[0][0] if self._heap else None

    @property
    def safe_ns(self) -> int | None:
        """No sample stamped before this can be released from now on: the filter may be predicted to it."""
        floor = self.watermark_ns
        oldest = self.oldest_held_ns
        if floor is None or oldest is None:
            return floor
        return min(floor, oldest)

    # ------------------------------------------------------------------ input
    def offer(self, topic: str, stamp_ns: int, sample: object, now_ns: int | None = None,
              problem: str = "") -> tuple[str, list[Released]]:
        """(refusal reason or '', samples released by this arrival in order). `problem`: caller's validation."""
        if topic not in self.rank:
            raise KeyError(f"'{topic}' is not a topic of this buffer ({self.topics})")
        if isinstance(stamp_ns, bool) or not isinstance(stamp_ns, int):
            self.refused["invalid"] += 1
            return f"stamp {stamp_ns!r} is not integer nanoseconds", []
        if problem:  # refused before it can occupy its (topic, stamp): a NaN never blocks the genuine sample
            self.refused["invalid"] += 1
            return problem, []
        if now_ns is not None and self.future_tolerance_ns is not None and stamp_ns > now_ns + self.future_tolerance_ns:
            self.refused["future"] += 1
            return (f"stamp {_fmt(stamp_ns)} is {(stamp_ns - now_ns) / NS_PER_S:.3f} s ahead of the clock "
                    f"{_fmt(now_ns)} (tolerance {self.future_tolerance_ns / NS_PER_S:.3f} s): clock mismatch"), []
        key = (topic, stamp_ns)
        if key in self._held_keys or key in self._recent_set:
            self.refused["duplicate"] += 1
            return f"duplicate sample at {_fmt(stamp_ns)}", []
        if self.watermark_ns is not None and stamp_ns < self.watermark_ns:
            self.refused["late"] += 1
            return (f"late: stamp {_fmt(stamp_ns)} is {(self.watermark_ns - stamp_ns) / NS_PER_S:.3f} s before "
                    f"samples already released (window {self.window_ns / NS_PER_S:.3f} s)"), []
        heapq.heappush(self._heap, (stamp_ns, self.rank[topic], next(self._seq), topic, sample))
        self._held_keys.add(key)
        if self.newest_ns is None or stamp_ns > self.newest_ns:
            self.newest_ns = stamp_ns
        out = self._release_until(self._horizon(now_ns))
        while len(self._heap) > self.max_held:
            self.overflow_released += 1
            out.append(self._pop())
            self._raise_watermark(self.last_released_ns + 1)  # type: ignore[operator]
        return "", out

    def release_due(self, now_ns: int | None = None) -> list[Released]:
        """Release what the horizon has passed; with a clock, a quiet stream still drains."""
        return self._release_until(self._horizon(now_ns))

    def flush(self) -> list[Released]:
        """Release everything held (end of a run); later samples at or before the last one are late."""
        out = [self._pop() for _ in range(len(self._heap))]
        if self.last_released_ns is not None:
            self._raise_watermark(self.last_released_ns + 1)
        return out

    # ------------------------------------------------------------------ internals
    def _horizon(self, now_ns: int | None) -> int | None:
        sources = [t for t in (self.newest_ns, now_ns) if t is not None]
        return max(sources) - self.window_ns if sources else None

    def _release_until(self, horizon: int | None) -> list[Released]:
        if horizon is None:
            return []
        out = []
        while self._heap and self._heap[0][0] < horizon:
            out.append(self._pop())
        self._raise_watermark(horizon)
        return out

    def _raise_watermark(self, t_ns: int) -> None:
        if self.watermark_ns is None or t_ns > self.watermark_ns:
            self.watermark_ns = t_ns

    def _pop(self) -> Released:
        stamp, _rank, _seq, topic, sample = heapq.heappop(self._heap)
        key = (topic, stamp)
        self._held_keys.discard(key)
        if len(self._recent) == self._recent.maxlen:
            self._recent_set.discard(self._recent[0])
        self._recent.append(key)
        self._recent_set.add(key)
        self.last_released_ns = stamp
        return Released(stamp, topic, sample)

"""Bag messages paced by their log time (sim time) divided by a rate: one rule for every replay (DDS, Foxglove)."""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from typing import Any


def paced(messages: Iterable[tuple[Any, int, Any]], rate: float) -> Iterator[tuple[Any, int, Any]]:
    """(connection, log time ns, raw) as rosbags yields them, each released at its log time / rate after the
    first (rate 0: as fast as possible)."""
    start_wall, start_log = time.monotonic(), None
    for conn, t_ns, raw in messages:
        if start_log is None:
            start_log = t_ns
        if rate > 0:
            delay = start_wall + (t_ns - start_log) / 1e9 / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        yield conn, t_ns, raw

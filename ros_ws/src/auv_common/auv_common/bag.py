"""Reading recorded runs (rosbag2 MCAP bags) with rosbags, no rclpy: the one bag reader of the graph.

Used by the run report, the offline re-estimation and the tests; messages come decoded as rosbags
dataclasses (same field names as the rclpy messages, so the duck-typed conversions take both).

A run's summary and report ask the same bag for its topics several times (analyse_bag, read_series,
message_counts, once per vehicle of a fleet). The most recent bag is therefore read once per process:
one open of its metadata, one pass over its messages keeping the raw CDR of every topic, each topic
decoded on its first request (with one type store per process, so each type's decoder is generated
once). The cache is keyed by the bag's resolved path and the name, size, mtime, ctime and inode of
every file in it, so a bag rewritten at the same path is read afresh; a bag larger than
CACHE_LIMIT_BYTES is not cached (read per call, as before), and cache=False bypasses it. Callers get
fresh lists and dicts; the decoded messages themselves are shared and must be treated as read-only.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames
from auv_common.gc_pause import gc_paused
from auv_common.stamps import header_ns

CACHE_LIMIT_BYTES = 256 * 1024 * 1024  # bag files above this total size are read per call, never cached


@dataclass
class _CachedBag:
    key: tuple
    counts: dict[str, int]
    raw: dict[str, list[tuple[str, bytes]]]  # topic -> (msgtype, CDR bytes), in the bag's read order
    decoded: dict[str, list] = field(default_factory=dict)


_lock = threading.Lock()
_cached: _CachedBag | None = None


def _signature(bag: Path) -> tuple[tuple, int]:
    """(cache key, total bytes): the resolved path and (name, size, mtime, ctime, inode) of every file in it."""
    path = bag.resolve()
    if path.is_dir():
        entries = sorted((e.name, e.stat()) for e in os.scandir(path) if e.is_file())
    else:
        entries = [(path.name, path.stat())]
    files = tuple((name, st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino) for name, st in entries)
    return (str(path), files), sum(f[1] for f in files)




@functools.cache
def _typestore():
    """The Jazzy type store, one per process: rosbags generates each type's decoder once per store
    (get_typestore builds a new store on every call, so a store per read paid that again each time)."""
    return get_typestore(Stores.ROS2_JAZZY)


def _counts(reader: Reader) -> dict[str, int]:
    return {c.topic: c.msgcount for c in reader.connections}


def _load(bag: Path, key: tuple) -> _CachedBag:
    """One open, one pass: the counts and the raw messages of every topic."""
    raw: dict[str, list[tuple[str, bytes]]] = {}
    with gc_paused(), Reader(bag) as reader:
        counts = _counts(reader)
        for conn, _t, data in reader.messages():
            raw.setdefault(conn.topic, []).append((conn.msgtype, data))
    return _CachedBag(key, counts, raw)


def _entry(bag: Path) -> _CachedBag | None:
    """The cached bag (loaded if it is not the cached one, or changed since); None for a bag too large to cache."""
    global _cached
    try:
        key, size = _signature(bag)
    except OSError:  # no such bag: the uncached read raises rosbags' own error
        return None
    if size > CACHE_LIMIT_BYTES:
        return None
    if _cached is None or _cached.key != key:
        _cached = None  # release the previous bag before reading the next
        _cached = _load(bag, key)
    return _cached


def clear_cache() -> None:
    """Forget the cached bag (the next read opens it again)."""
    global _cached
    with _lock:
        _cached = None


def _decode(entry: _CachedBag, topic: str) -> list:
    if topic not in entry.decoded:
        typestore = _typestore()
        with gc_paused():
            entry.decoded[topic] = [typestore.deserialize_cdr(data, msgtype)
                                    for msgtype, data in entry.raw.get(topic, [])]
        entry.raw.pop(topic, None)  # decoded once: the CDR is no longer needed
    return entry.decoded[topic]


def _read_uncached(bag: Path, wanted: tuple[str, ...]) -> dict[str, list]:
    typestore = _typestore()
    out: dict[str, list] = {t: [] for t in wanted}
    with gc_paused(), Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic in wanted]
        for conn, _t, raw in reader.messages(connections=connections):
            out[conn.topic].append(typestore.deserialize_cdr(raw, conn.msgtype))
    return out


def read_messages(bag_dir: str | Path, topics: Iterable[str], cache: bool = True) -> dict[str, list]:
    """Decoded messages per topic (every asked topic is a key), each in log-time (= recorded) order.

    cache=False reads the bag afresh (one pass over the asked topics), bypassing and leaving the cache.
    """
    wanted = tuple(topics)
    bag = Path(bag_dir)
    if cache:
        with _lock:
            entry = _entry(bag)
            if entry is not None:
                return {t: list(_decode(entry, t)) for t in wanted}
    return _read_uncached(bag, wanted)


def message_counts(bag_dir: str | Path, cache: bool = True) -> dict[str, int]:
    """Messages recorded per topic (as the bag's metadata counts them)."""
    bag = Path(bag_dir)
    if cache:
        with _lock:
            entry = _entry(bag)
            if entry is not None:
                return dict(entry.counts)
    with Reader(bag) as reader:
        return _counts(reader)


def positions_ned(messages: Iterable) -> dict[int, np.ndarray]:
    """{stamp ns: position NED} of Odometry messages (map ENU on the wire); the last of a stamp is kept."""
    out: dict[int, np.ndarray] = {}
    for m in messages:
        p = m.pose.pose.position
        out[header_ns(m)] = frames.enu_to_ned(np.array([p.x, p.y, p.z], dtype=float))
    return out

"""Reading recorded runs (rosbag2 MCAP bags) with rosbags, no rclpy: the one bag reader of the graph.

Used by the run report, the offline re-estimation and the tests; messages come decoded as rosbags
dataclasses (same field names as the rclpy messages, so the duck-typed conversions take both).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_common import frames
from auv_common.stamps import header_ns


def read_messages(bag_dir: str | Path, topics: Iterable[str]) -> dict[str, list]:
    """Decoded messages per topic (every asked topic is a key), each in log-time (= recorded) order."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    wanted = tuple(topics)
    out: dict[str, list] = {t: [] for t in wanted}
    with Reader(Path(bag_dir)) as reader:
        connections = [c for c in reader.connections if c.topic in wanted]
        for conn, _t, raw in reader.messages(connections=connections):
            out[conn.topic].append(typestore.deserialize_cdr(raw, conn.msgtype))
    return out


def message_counts(bag_dir: str | Path) -> dict[str, int]:
    """Messages recorded per topic."""
    with Reader(Path(bag_dir)) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def positions_ned(messages: Iterable) -> dict[int, np.ndarray]:
    """{stamp ns: position NED} of Odometry messages (map ENU on the wire); the last of a stamp is kept."""
    out: dict[int, np.ndarray] = {}
    for m in messages:
        p = m.pose.pose.position
        out[header_ns(m)] = frames.enu_to_ned(np.array([p.x, p.y, p.z], dtype=float))
    return out

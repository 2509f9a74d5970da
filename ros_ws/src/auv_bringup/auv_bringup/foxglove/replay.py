"""`auv bag play --foxglove`: a bag served to Foxglove clients as a live run is (auv_bringup.foxglove.server).

Each connection of the bag is a channel with the bag's schema, each message goes out with its recorded
bytes and log time, paced by log time / rate (0: as fast as possible), and the server's time follows
the bag's log time, so the layout that opens the bag (and a live run) works unchanged. Before the first
message it waits (up to `wait` s) for a client to subscribe; at the end it sends what is still queued.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from auv_bringup.foxglove.address import parse_address
from auv_bringup.foxglove.server import FoxgloveServer
from auv_bringup.pacing import paced

SETTLE_S = 0.5  # after the first subscription: the client's other panels subscribe too
DRAIN_TIMEOUT_S = 10.0


def _topics_in(bag: Path) -> list[str]:
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        return [c.topic for c in reader.connections]


def serve_bag(bag: Path, topics: list[str] | None, rate: float, wait: float, address: str,
              allow_remote: bool = False, on_ready=None) -> dict[str, int]:  # noqa: ANN001
    """Serve the bag's messages; returns the number sent per topic. on_ready(server) is called once listening."""
    from rosbags.rosbag2 import Reader

    host, port = parse_address(address, allow_remote)
    server = FoxgloveServer(host, port, name=f"auv bag play {bag}",
                            latched=[t for t in _topics_in(bag) if t.endswith(("/mission/path", "/mission/markers"))])
    sent: dict[str, int] = {}
    try:
        print(f"replay: foxglove: serving {bag} on {server.url} (Foxglove: Open connection > Foxglove WebSocket)",
              file=sys.stderr)
        with Reader(bag) as reader:
            connections = [c for c in reader.connections if topics is None or c.topic in topics]
            for conn in connections:
                server.connection(conn)
                sent[conn.topic] = 0
            if on_ready is not None:
                on_ready(server)
            deadline = time.monotonic() + wait
            while time.monotonic() < deadline and not any(server.subscribers(c.topic) for c in connections):
                time.sleep(0.05)
            time.sleep(SETTLE_S if wait > 0 else 0.0)
            for conn, t_ns, raw in paced(reader.messages(connections=connections), rate):
                server.message(conn.topic, t_ns, bytes(raw))
                server.broadcast_time(t_ns)
                sent[conn.topic] += 1
        server.drain(DRAIN_TIMEOUT_S)
    finally:
        server.stop()
    return sent

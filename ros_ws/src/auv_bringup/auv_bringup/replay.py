#!/usr/bin/env python3
"""Replay a recorded bag onto live ROS 2 topics (there is no `ros2 bag play` in the pip wheels).

    python -m auv_bringup.replay runs/<name>/bag                       # real time
    python -m auv_bringup.replay runs/<name>/bag --rate 5              # five times faster
    python -m auv_bringup.replay runs/<name>/bag --rate 0 --topics /auv/imu/data /clock

Messages go out byte for byte as recorded, with each topic's recorded QoS, paced by their
log time (sim time) divided by --rate (0: as fast as possible). /clock is replayed like any
other topic, so nodes started with use_sim_time follow the bag's time. Before the first
message the script waits (up to --wait s) until every replayed topic has a subscriber, and names
on stderr each topic nobody listens to (it is published all the same). A progress bar (stderr, a
terminal only) counts the messages sent.
With --foxglove [HOST:PORT] the bag goes to Foxglove clients instead (auv_bringup.foxglove.replay: the
same channels, bytes and sim time as a live `auv run --foxglove`; no ROS_DOMAIN_ID needed).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from auv_bringup.foxglove.address import DEFAULT_ADDRESS, REMOTE_FLAG
from auv_bringup.pacing import paced


def replay(bag: Path, topics: list[str] | None, rate: float, wait: float, node=None,
           progress: bool = False) -> dict[str, int]:
    """Publish the bag; returns the number of messages sent per topic."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.rosbag2 import Reader
    from tqdm import tqdm

    from auv_common.ros.recorder import message_class

    sent: dict[str, int] = {}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        connections, missing = _publishable(connections)
        if missing:  # e.g. /tf: recorded with its tf2_msgs schema for Foxglove; no rclpy type in the wheels
            print(f"replay: not replayed (no Python message type installed): {', '.join(missing)}", file=sys.stderr)
        if not connections:
            return {}  # rosbags reads every connection when given none
        publishers = {}
        for conn in connections:
            offered = list(getattr(conn.ext, "offered_qos_profiles", []) or [])
            latched = bool(offered) and offered[0].durability.value == int(DurabilityPolicy.TRANSIENT_LOCAL)
            best_effort = bool(offered) and offered[0].reliability.value == int(ReliabilityPolicy.BEST_EFFORT)
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=1 if latched else 1000,
                reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
            publishers[conn.id] = node.create_publisher(message_class(conn.msgtype), conn.topic, qos)
            sent[conn.topic] = 0
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline and not all(p.get_subscription_count() > 0 for p in publishers.values()):
            time.sleep(0.05)
        time.sleep(0.5 if wait > 0 else 0.0)  # let endpoint matching settle
        unheard = sorted({c.topic for c in connections if publishers[c.id].get_subscription_count() == 0})
        if wait > 0 and unheard:
            print(f"replay: no subscriber on {', '.join(unheard)} (published all the same)", file=sys.stderr)
        bar = tqdm(total=sum(c.msgcount for c in connections), unit="msg", desc="replay", file=sys.stderr,
                   disable=None if progress else True, leave=False)
        for conn, _log_ns, raw in paced(reader.messages(connections=connections), rate):
            publishers[conn.id].publish(bytes(raw))
            sent[conn.topic] += 1
            bar.update(1)
        bar.close()
    return sent


def _publishable(connections: list) -> tuple[list, list[str]]:
    """The connections whose message type rclpy can import, and 'topic (type)' for the others."""
    from auv_common.ros.recorder import message_class

    kept, missing = [], []
    for conn in connections:
        try:
            message_class(conn.msgtype)
        except (ImportError, AttributeError):
            missing.append(f"{conn.topic} ({conn.msgtype})")
            continue
        kept.append(conn)
    return kept, missing


def _serve_foxglove(a: argparse.Namespace) -> int:
    from auv_bringup.foxglove.address import AddressError
    from auv_bringup.foxglove.replay import serve_bag
    from auv_bringup.foxglove.server import ServerError

    if not (a.bag / "metadata.yaml").is_file():
        print(f"replay: {a.bag} is not a rosbag2 folder (no metadata.yaml)", file=sys.stderr)
        return 2
    try:
        sent = serve_bag(a.bag, a.topics, a.rate, a.wait, a.foxglove, a.foxglove_remote)
    except (AddressError, ServerError) as exc:
        print(f"replay: --foxglove: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    for topic, count in sorted(sent.items()):
        print(f"{topic:40s} {count}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder (runs/<name>/bag)")
    parser.add_argument("--topics", nargs="+", default=None, help="only these topics (default: all)")
    parser.add_argument("--rate", type=float, default=1.0, help="speed factor; 0 = as fast as possible")
    parser.add_argument("--wait", type=float, default=5.0, help="seconds to wait for subscribers")
    parser.add_argument("--foxglove", nargs="?", const=DEFAULT_ADDRESS, default=None, metavar="HOST:PORT",
                        help=f"serve the bag to Foxglove (WebSocket) instead of DDS (default {DEFAULT_ADDRESS})")
    parser.add_argument(REMOTE_FLAG, action="store_true", help="allow a --foxglove address that is not loopback")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    if a.foxglove is not None:
        return _serve_foxglove(a)
    from auv_common.dds import apply_dds_environment

    apply_dds_environment()  # loopback only, the project's Fast DDS profile
    if "ROS_DOMAIN_ID" not in os.environ:
        print("set ROS_DOMAIN_ID to the graph's domain (bringup prints it); refusing to guess", file=sys.stderr)
        return 2
    if not (a.bag / "metadata.yaml").is_file():
        print(f"replay: {a.bag} is not a rosbag2 folder (no metadata.yaml)", file=sys.stderr)
        return 2
    import rclpy

    rclpy.init()
    node = rclpy.create_node("bag_replay", start_parameter_services=False)
    try:
        sent = replay(a.bag, a.topics, a.rate, a.wait, node, progress=not a.no_progress)
    except KeyboardInterrupt:
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    for topic, count in sorted(sent.items()):
        print(f"{topic:40s} {count}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

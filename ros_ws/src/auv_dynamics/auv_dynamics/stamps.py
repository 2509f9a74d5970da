"""Message stamps as integer nanoseconds, for rclpy messages and rosbags-decoded ones alike."""

from __future__ import annotations

NS_PER_S = 1_000_000_000


def stamp_to_ns(stamp) -> int:
    """A builtin_interfaces/Time (anything with sec and nanosec) as integer nanoseconds."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def header_ns(msg) -> int:
    """The header stamp of a message, integer nanoseconds."""
    return stamp_to_ns(msg.header.stamp)

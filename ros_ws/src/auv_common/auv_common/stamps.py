"""Message stamps as integer nanoseconds, for rclpy messages and rosbags-decoded ones alike."""

from __future__ import annotations

from decimal import Decimal, InvalidOperation

NS_PER_S = 1_000_000_000


def stamp_to_ns(stamp) -> int:
    """A builtin_interfaces/Time (anything with sec and nanosec) as integer nanoseconds."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def header_ns(msg) -> int:
    """The header stamp of a message, integer nanoseconds."""
    return stamp_to_ns(msg.header.stamp)


def seconds(t_ns: int) -> float:
    return t_ns / NS_PER_S


def ns_from_seconds(t: float) -> int:
    """Seconds to integer nanoseconds, rounded to the nearest (the grid every stamp lies on)."""
    return int(round(t * NS_PER_S))


def ns_to_text(t_ns: int) -> str:
    """Integer nanoseconds as exact decimal seconds text ('30.5'), for parameters; inverse of ns_from_text."""
    sign = "-" if t_ns < 0 else ""
    whole, frac = divmod(abs(int(t_ns)), NS_PER_S)
    return f"{sign}{whole}" + (f".{frac:09d}".rstrip("0") if frac else "")


def ns_from_text(text: str) -> int:
    """Decimal seconds text ('30.5', '1e2') to integer nanoseconds, exactly (rounded past 1 ns); ValueError."""
    try:
        value = Decimal(text.strip())
    except InvalidOperation:
        raise ValueError(f"{text!r} is not a number of seconds") from None
    if not value.is_finite():
        raise ValueError(f"{text!r} is not a finite number of seconds")
    return int((value * NS_PER_S).to_integral_value())

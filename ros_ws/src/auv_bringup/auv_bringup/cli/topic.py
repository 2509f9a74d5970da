"""`auv topic list|echo|hz`: the live graph's topics (the pip wheels have no `ros2 topic`).

A relative TOPIC is taken in the graph's namespace (`imu/data` -> /<namespace>/imu/data, as the nodes
name it); an absolute one as it is (`/diagnostics`, `/clock`). `hz` measures in sim time: the spacing of
the messages' header stamps (the graph stamps every message with the step it belongs to), else of the
/clock received with them; `--wall-time` measures arrival on the wall clock instead (a lockstep graph
runs as fast as it can, so wall rates say how fast the machine is, not what the graph publishes).
"""

from __future__ import annotations

import bisect
import contextlib
import difflib
import json
import math
import statistics
import time
from collections import deque

import click

from auv_bringup.cli.common import Failure, json_option, namespace_option, timeout_option
from auv_common import topics


@click.group(short_help="Topics of the running graph: list, echo, hz.")
def topic() -> None:
    """Topics of the running graph: list them, print their messages, measure their rate."""


def resolve_topic(name: str, namespace: str) -> str:
    return topics.resolve(name, namespace)


def topic_not_found(name: str, known: list[str]) -> str:
    """'topic '/auv/imu' not found; did you mean /auv/imu/data?' (a fleet: the same topic in other namespaces)."""
    tail = name.split("/", 2)[-1] if name.count("/") >= 2 else name.lstrip("/")
    elsewhere = [t for t in known if t != name and t.endswith("/" + tail)]
    below = [t for t in known if t.startswith(name.rstrip("/") + "/")]  # '/auv/imu' -> '/auv/imu/data'
    close = elsewhere or below or difflib.get_close_matches(name, known, n=4, cutoff=0.6)
    if close:
        hint = " — pass --namespace" if elsewhere else ""
        return f"topic '{name}' not found; did you mean {', '.join(close)}?{hint}"
    return f"topic '{name}' not found ({len(known)} topics on the graph: auv topic list)"


def _wait_for_topic(graph, name: str, timeout: float) -> str:  # noqa: ANN001 - a LiveGraph
    """The topic's type once a publisher of it is seen; Failure with close matches otherwise."""
    def published() -> bool:
        return bool(graph.node.get_publishers_info_by_topic(name))

    if not graph.spin_until(published, timeout):
        raise Failure(topic_not_found(name, sorted(graph.topic_types())))
    types = graph.topic_types().get(name) or [graph.node.get_publishers_info_by_topic(name)[0].topic_type]
    return types[0]


def _subscription_qos(graph, name: str, keep_latched: bool):  # noqa: ANN001, ANN202 - LiveGraph, QoSProfile
    """A QoS every publisher of `name` matches: reliable only if all of them are; transient local (the
    last messages of a latched topic) only when asked and all of them offer it."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    offered = [info.qos_profile for info in graph.node.get_publishers_info_by_topic(name)]
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = keep_latched and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@topic.command("list")
@click.option("--namespace", default=None, help="only the topics under /NAMESPACE/ (default: every topic)")
@click.option("-t", "--types", "show_types", is_flag=True, help="show each topic's message type")
@json_option
def list_topics(namespace: str | None, show_types: bool, as_json: bool) -> None:
    """The topics of the graph on this ROS_DOMAIN_ID."""
    from auv_bringup.cli.live import LiveGraph

    with LiveGraph("topic") as graph:
        graph.settle()
        found = graph.topic_types()
    own = {"/parameter_events", "/rosout"}
    if namespace is not None:
        prefix = "/" + topics.check_namespace(namespace) + "/"
        found = {k: v for k, v in found.items() if k.startswith(prefix)}
    found = {k: v for k, v in sorted(found.items()) if k not in own}
    if as_json:
        click.echo(json.dumps({k: v for k, v in found.items()}, indent=2))
        return
    for name, kinds in found.items():
        click.echo(f"{name} [{', '.join(kinds)}]" if show_types else name)


@topic.command("echo")
@click.argument("name", metavar="TOPIC")
@namespace_option
@click.option("--once", is_flag=True, help="print one message and exit")
@click.option("-n", "--count", type=click.IntRange(min=1), default=None, help="print N messages and exit")
@timeout_option()
@json_option
def echo(name: str, namespace: str, once: bool, count: int | None, timeout: float, as_json: bool) -> None:
    """Print TOPIC's messages as they arrive (YAML, '---' after each; --json: one JSON object a line).

    Until Ctrl-C (exit 0), or --once / -n N messages."""
    from auv_bringup.cli.live import LiveGraph
    from auv_common.ros.recorder import message_class

    full = resolve_topic(name, namespace)
    wanted = 1 if once else count
    with LiveGraph("topic") as graph:
        msg_type = _wait_for_topic(graph, full, timeout)
        received: deque = deque()
        graph.node.create_subscription(message_class(msg_type), full, lambda m: received.append(m),
                                       _subscription_qos(graph, full, keep_latched=True))
        printed = 0
        with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C ends a follow: not an error
            while wanted is None or printed < wanted:
                if not received:
                    graph.executor.spin_once(timeout_sec=0.1)
                    continue
                plain = message_to_plain(received.popleft())
                if as_json:
                    click.echo(json.dumps(plain, default=str))
                else:
                    click.echo(format_yaml(plain) + "\n---")
                printed += 1


@topic.command("hz")
@click.argument("name", metavar="TOPIC")
@namespace_option
@click.option("--window", type=click.IntRange(min=2), default=100, show_default=True,
              help="messages the rate is averaged over")
@click.option("--duration", type=click.FloatRange(min=0.0, min_open=True), default=None,
              help="wall seconds to measure, then exit (default: until Ctrl-C)")
@click.option("--wall-time", is_flag=True, help="measure arrival on the wall clock, not in sim time")
@timeout_option()
@json_option
def hz(name: str, namespace: str, window: int, duration: float | None, wall_time: bool, timeout: float,
       as_json: bool) -> None:
    """Print TOPIC's publishing rate, once a wall second, averaged over the last --window messages."""
    from auv_bringup.cli.live import LiveGraph
    from auv_common.ros.recorder import message_class

    full = resolve_topic(name, namespace)
    with LiveGraph("topic") as graph:
        msg_type = _wait_for_topic(graph, full, timeout)
        meter = RateMeter(window)
        clock = {"ns": None}
        if not wall_time:
            from rosgraph_msgs.msg import Clock

            from auv_common.stamps import stamp_to_ns

            graph.node.create_subscription(Clock, topics.CLOCK, lambda m: clock.update(ns=stamp_to_ns(m.clock)),
                                           _subscription_qos(graph, topics.CLOCK, keep_latched=False))

        def on_message(msg) -> None:  # noqa: ANN001 - any message
            meter.add(_time_of(msg, clock["ns"], wall_time))

        graph.node.create_subscription(message_class(msg_type), full, on_message,
                                       _subscription_qos(graph, full, keep_latched=False))
        end = None if duration is None else time.monotonic() + duration
        next_print = time.monotonic() + 1.0
        last: dict | None = None
        with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C ends the measurement: not an error
            while end is None or time.monotonic() < end:
                graph.executor.spin_once(timeout_sec=0.05)
                if time.monotonic() >= next_print:
                    next_print += 1.0
                    last = meter.report()
                    if last is not None and not as_json:
                        click.echo(format_rate(last, "wall time" if wall_time else meter.source))
        last = meter.report()
    if last is None:
        raise Failure(f"fewer than two messages on {full} in {duration:g} s" if duration else f"no rate on {full}")
    if as_json:
        click.echo(json.dumps({"topic": full, "clock": "wall time" if wall_time else meter.source, **last}))


def _time_of(msg, clock_ns: int | None, wall_time: bool) -> tuple[str, int]:  # noqa: ANN001 - any message
    """(which clock, ns) of one arrival: the header stamp, else the last /clock, else the wall clock."""
    if not wall_time:
        from auv_common.stamps import stamp_to_ns

        if hasattr(msg, "clock") and hasattr(msg.clock, "nanosec"):  # /clock itself
            return "/clock", stamp_to_ns(msg.clock)
        header = getattr(msg, "header", None)
        if header is not None and hasattr(header, "stamp"):
            return "header stamps", stamp_to_ns(header.stamp)
        if clock_ns is not None:
            return "/clock", clock_ns
    return "wall time", time.monotonic_ns()


class RateMeter:
    """The latest `window` distinct times of one topic and their mean rate (kept sorted: DDS may deliver a
    late joiner's history after newer messages, and a re-delivered message is not one more)."""

    def __init__(self, window: int) -> None:
        self.window = window
        self.times: list[int] = []
        self.source = "header stamps"

    def add(self, stamped: tuple[str, int]) -> None:
        self.source, t = stamped
        i = bisect.bisect_left(self.times, t)
        if i < len(self.times) and self.times[i] == t:
            return
        self.times.insert(i, t)
        del self.times[:-self.window]

    def report(self) -> dict | None:
        """{'rate_hz', 'min_s', 'max_s', 'std_s', 'window'} of the messages held, or None with fewer than two."""
        times = self.times
        if len(times) < 2:
            return None
        gaps = [(b - a) / 1e9 for a, b in zip(times, times[1:], strict=False)]
        span = (times[-1] - times[0]) / 1e9
        return {"rate_hz": len(gaps) / span if span > 0 else math.inf, "min_s": min(gaps), "max_s": max(gaps),
                "std_s": statistics.pstdev(gaps), "window": len(times)}


def format_rate(r: dict, source: str) -> str:
    return (f"average rate: {r['rate_hz']:.3f} Hz ({source})  min {r['min_s']:.4f} s  max {r['max_s']:.4f} s  "
            f"std dev {r['std_s']:.5f} s  window {r['window']}")


def message_to_plain(msg: object) -> object:
    """A ROS message as dicts, lists and numbers in field order (rclpy's byte fields as integers)."""
    fields = getattr(msg, "get_fields_and_field_types", None)
    if fields is not None:
        return {name: message_to_plain(getattr(msg, name)) for name in fields()}
    if isinstance(msg, bytes | bytearray):
        return msg[0] if len(msg) == 1 else list(msg)
    if isinstance(msg, str | bool | int | float) or msg is None:
        return msg
    if hasattr(msg, "tolist"):  # numpy arrays and scalars
        return msg.tolist()
    try:
        return [message_to_plain(v) for v in msg]  # lists, tuples, array.array
    except TypeError:
        return str(msg)


def format_yaml(plain: object) -> str:
    """Block YAML with sequences of numbers on one line, as `ros2 topic echo --flow-style` prints them."""
    import yaml

    class _Dumper(yaml.SafeDumper):
        pass

    def represent_list(dumper, data):  # noqa: ANN001, ANN202 - PyYAML's representer signature
        flow = all(not isinstance(v, dict | list) for v in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    _Dumper.add_representer(list, represent_list)
    return yaml.dump(plain, Dumper=_Dumper, sort_keys=False, width=1 << 16, allow_unicode=True).rstrip("\n")

"""One node's side of the lockstep: endpoints, readiness service, refusals, the invalid-input grace."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import Trigger

from auv_common import topics
from auv_common.ros.diagnostics import Diagnostics
from auv_common.ros.publisher_filter import PublisherFilter
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import NS_PER_S

# Accepted messages kept per topic for the re-delivery check: more than the transient-local
# history a writer can send again (LOCKSTEP_QOS depth).
ACCEPTED_MEMORY = LOCKSTEP_QOS.depth + 56


def parse_expected_subscribers(entries: Iterable[str]) -> dict[str, int]:
    """['/auv/imu/data=2', ...] -> {'/auv/imu/data': 2}; ValueError naming a malformed entry."""
    out: dict[str, int] = {}
    for entry in entries:
        topic, sep, count = str(entry).rpartition("=")
        if not sep or not topic or not count.isdigit():
            raise ValueError(f"parameter 'lockstep.expected_subscribers': entry {entry!r} is not 'topic=count'")
        out[topic] = int(count)
    return out


class LockstepPort:
    """One node's side of the step protocol: its endpoints, refusals, the invalid-input grace, status.

    * Readiness: bringup releases the simulator only when every node answers its
      `~/lockstep_status` service with success, i.e. each lockstep subscription of the node sees
      its publisher and each lockstep publisher has matched the subscribers the graph expects
      (`lockstep.expected_subscribers`, set by bringup). Each node judges its own endpoints,
      from its own side of each DDS match.
    * Publishers: with `lockstep.graph_nodes` (set by bringup) a lockstep subscription is ready
      only once one of its publishers is named as the graph's; they are judged then, and the
      node takes only the graph's publishers' messages (auv_common.ros.publisher_filter).
    * Stalls: the same service says which step the node waits for and what is missing, so a stall
      names the node, the topic and the stamp.
    * Grace: an input that arrived only invalid for the awaited step (a NaN) is waited for during
      `lockstep.invalid_grace` wall seconds; then the node answers with its hold output. A clean
      graph never publishes an invalid lockstep message, so this never decides a clean run.
    """

    def __init__(self, node: Node, diagnostics: Diagnostics) -> None:
        self._node = node
        self._diagnostics = diagnostics
        for name, default in (("control_rate", 10.0), ("lockstep.expected_subscribers", [""]),
                              ("lockstep.invalid_grace", 1.0), ("lockstep.graph_nodes", [""])):
            if not node.has_parameter(name):
                node.declare_parameter(name, default)
        rate = float(node.get_parameter("control_rate").value)
        if not (math.isfinite(rate) and rate > 0.0):
            raise ValueError(f"parameter 'control_rate' must be a finite rate > 0 Hz, got {rate!r}")
        self.step_ns = round(NS_PER_S / rate)
        entries = [e for e in node.get_parameter("lockstep.expected_subscribers").value if e]
        self.expected_subscribers = parse_expected_subscribers(entries)
        self.grace_s = float(node.get_parameter("lockstep.invalid_grace").value)
        if not (math.isfinite(self.grace_s) and self.grace_s > 0.0):
            raise ValueError(f"parameter 'lockstep.invalid_grace' must be > 0 s, got {self.grace_s!r}")
        graph_nodes = [n for n in node.get_parameter("lockstep.graph_nodes").value if n]
        if graph_nodes and getattr(node, "bus", None) is None:  # on the bus, the bus applies the allow-list
            node.publisher_filter = PublisherFilter(node, graph_nodes)
        self._filter: PublisherFilter | None = getattr(node, "publisher_filter", None)
        self._resolved: dict[str, str] = {}
        self.publishers: dict[str, object] = {}  # by resolved topic name (what expected_subscribers lists)
        self.subscriptions: dict[str, object] = {}
        self.waiting_for: Callable[[], str] = lambda: "nothing"
        self._accepted: dict[str, dict[int, object]] = {}
        self.redelivered = 0
        self._grace_timer = None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._service = node.create_service(Trigger, topics.LOCKSTEP_STATUS_SERVICE, self._on_status)
        node.add_post_set_parameters_callback(self._on_parameters)

    def _on_parameters(self, params) -> None:
        """The grace is live (validated by the node's own on-set callback against its specs)."""
        for p in params:
            if p.name == "lockstep.invalid_grace":
                self.grace_s = float(p.value)

    def resolve(self, topic: str) -> str:
        """The name a (relative) topic has on the wire: 'control/wrench' -> '/auv/control/wrench'."""
        name = self._resolved.get(topic)
        if name is None:
            name = self._resolved[topic] = self._node.resolve_topic_name(topic)
        return name

    def publisher(self, msg_type, topic: str):
        pub = self._node.create_publisher(msg_type, topic, LOCKSTEP_QOS)
        self.publishers[self.resolve(topic)] = pub
        return pub

    def subscription(self, msg_type, topic: str, callback):
        sub = self._node.create_subscription(msg_type, topic, callback, LOCKSTEP_QOS)
        self.subscriptions[self.resolve(topic)] = sub
        return sub

    def offer(self, topic: str, stamp_ns: int, message: object, offer: Callable[[], str]) -> None:
        """Offer one message to a join (`offer()` returns '' or the refusal reason) and account for it.

        An accepted message is remembered; a message equal to one already accepted for the same
        stamp is a re-delivery (transient-local history sent again after a DDS re-match, or an
        exact copy): it is dropped before the join sees it, counted in `redelivered` and logged,
        but not reported on /diagnostics, so the bag of a clean run never depends on transport
        events. Everything else refused is counted on /diagnostics.
        """
        if self.redelivery(topic, stamp_ns, message):
            return
        reason = offer()
        if reason:
            self.refuse(topic, reason)
        else:
            self.remember(topic, stamp_ns, message)

    def remember(self, topic: str, stamp_ns: int, message: object) -> None:
        """Keep an accepted message for the re-delivery check (the last ACCEPTED_MEMORY stamps per topic)."""
        kept = self._accepted.setdefault(topic, {})
        kept[stamp_ns] = message
        if len(kept) > ACCEPTED_MEMORY:
            del kept[next(iter(kept))]

    def redelivery(self, topic: str, stamp_ns: int, message: object) -> bool:
        """True (and counted) when `message` equals the one already accepted on `topic` for `stamp_ns`."""
        kept = self._accepted.get(topic, {}).get(stamp_ns)
        if kept is None or kept != message:
            return False
        self.redelivered += 1
        self._node.get_logger().debug(f"re-delivered {self.resolve(topic)} at {stamp_ns / NS_PER_S:.3f} s dropped")
        return True

    def refuse(self, topic: str, reasons: str | Iterable[str]) -> None:
        """Count each non-empty refusal reason on /diagnostics as `rejected.<resolved topic>`."""
        for reason in [reasons] if isinstance(reasons, str) else reasons:
            if reason:
                self._diagnostics.reject(self.resolve(topic), reason)

    def unmatched(self) -> list[str]:
        """Endpoints not yet matched as the graph needs them, seen from this node's side."""
        out = []
        for topic, sub in sorted(self.subscriptions.items()):
            if sub.get_publisher_count() < 1:
                out.append(f"subscription {topic}: no publisher matched")
            elif self._filter is not None and getattr(sub, "_publisher_guard", None) is not None:
                problem = self._filter.settle(topic)  # its publishers judged now: the allow-list at release
                if problem:
                    out.append(f"subscription {topic}: {problem}")
        for topic, pub in sorted(self.publishers.items()):
            need = self.expected_subscribers.get(topic, 0)
            have = pub.get_subscription_count()
            if have < need:
                out.append(f"publisher {topic}: {have} of {need} subscribers matched")
        return out

    def _on_status(self, _request, response):
        missing = self.unmatched()
        response.success = not missing
        response.message = ("unmatched: " + "; ".join(missing)) if missing else f"ready; awaits {self.waiting_for()}"
        return response

    def settle(self, join, answer: Callable[[], None]) -> None:
        """After an offer: answer the step if complete, else start the grace if an input came only invalid.

        On expiry the invalid inputs are given up (the step goes on without them, reported) and the
        step is answered once nothing else is missing.
        """
        if join.complete():
            self.disarm_grace()
            answer()
        elif join.grace_due():

            def give_up() -> None:
                given = join.give_up_invalid()
                self._diagnostics.event(
                    DiagnosticStatus.WARN,
                    f"no valid {', '.join(given)} for step {join.expected_ns / NS_PER_S:.3f} s within "
                    f"{self.grace_s:g} s; the step goes on without it",
                )
                self.settle(join, answer)

            self.arm_grace(give_up)

    def arm_grace(self, on_expire: Callable[[], None]) -> None:
        """Start the invalid-input grace (once per step); on expiry `on_expire` answers with holds."""
        if self._grace_timer is not None:
            return

        def expire() -> None:
            self.disarm_grace()
            on_expire()

        self._grace_timer = self._node.create_timer(self.grace_s, expire, clock=self._steady)

    def disarm_grace(self) -> None:
        if self._grace_timer is not None:
            self._grace_timer.cancel()
            self._node.destroy_timer(self._grace_timer)
            self._grace_timer = None

    def sensor_subscription(self, msg_type, topic: str, callback, qos):  # noqa: ANN001 - a QoS profile
        """A subscription on another QoS (free-running sensors), still checked by the readiness service."""
        sub = self._node.create_subscription(msg_type, topic, callback, qos)
        self.subscriptions[self.resolve(topic)] = sub
        return sub

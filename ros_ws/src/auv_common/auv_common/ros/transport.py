"""The graph's one transport seam: how a node's publishers, subscriptions, services and timers meet.

Every node of the graph is a `GraphNode`, and a GraphNode asks this module which transport it is
built on when it is constructed:

* none chosen (the default): DDS, through rclpy as usual. That is the multi-process graph and the
  composed one (five nodes in one process, still over DDS).
* an `InProcessBus` chosen with `use(bus)`: publishers, subscriptions, services and timers are
  plain Python objects of the bus, and a publish appends a delivery to one FIFO queue that
  `bus.spin_once()` works through on the caller's thread. No message is serialised except for raw
  subscribers (the recorder), who get canonical CDR written straight from the message
  (auv_common.ros.cdr_writer), no DDS entity exists for a topic, and nothing waits on a wall clock.

The node code is the same in every case: it converts messages, holds parameters and calls its
core, and whether a message crossed DDS or the bus cannot change what it computes, because every
lockstep input is matched by stamp, never by arrival order (auv_common.lockstep). That is why a
bag recorded on the bus is byte-identical to the multi-process graph's.

What the bus keeps of DDS semantics, because the graph relies on it:
* transient-local history: a late subscriber (the recorder, created after the nodes) receives
  the last `depth` messages of each transient-local publisher (the latched mission path);
* matched counts (`get_subscription_count`, `get_publisher_count`) for the lockstep readiness check;
* the QoS that discovery reports for a publisher (what a bag's `offered_qos_profiles` holds):
  DDS reports the policies but not the history, and infinite durations as 2^63 - 1 ns;
* publisher allow-lists: with `graph_nodes` set, a guarded subscription (a lockstep input, the
  recorder's taps) gets only the graph's publishers' messages, by the rule DDS nodes apply with
  publisher GIDs (auv_common.ros.publisher_filter); a foreign publisher is reported once.
"""

from __future__ import annotations

import contextlib
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

# How DDS discovery reports an unset (infinite) duration policy.
_INFINITE = Duration(nanoseconds=2**63 - 1)

_current: InProcessBus | None = None


def current() -> InProcessBus | None:
    """The bus nodes constructed now are built on (None: DDS through rclpy)."""
    return _current


@contextlib.contextmanager
def use(bus: InProcessBus | None) -> Iterator[InProcessBus | None]:
    """Nodes constructed inside this block are built on `bus` (None: DDS)."""
    global _current
    previous, _current = _current, bus
    try:
        yield bus
    finally:
        _current = previous


def discovered_qos(profile: QoSProfile) -> QoSProfile:
    """The profile as DDS discovery reports a publisher's offer (rmw_fastrtps, Jazzy): no history,
    system defaults resolved to Fast DDS's writer defaults, unset durations as infinite."""

    def resolved(value, default):  # noqa: ANN001, ANN202
        return default if value == type(value).SYSTEM_DEFAULT else value

    return QoSProfile(
        history=HistoryPolicy.UNKNOWN,
        depth=0,
        reliability=resolved(profile.reliability, ReliabilityPolicy.RELIABLE),
        durability=resolved(profile.durability, DurabilityPolicy.VOLATILE),
        liveliness=resolved(profile.liveliness, LivelinessPolicy.AUTOMATIC),
        deadline=_INFINITE if profile.deadline.nanoseconds == 0 else profile.deadline,
        lifespan=_INFINITE if profile.lifespan.nanoseconds == 0 else profile.lifespan,
        liveliness_lease_duration=(_INFINITE if profile.liveliness_lease_duration.nanoseconds == 0
                                   else profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


@dataclass(frozen=True)
class EndpointInfo:
    """What `get_publishers_info_by_topic` gives for a bus publisher (the fields the graph reads)."""

    node_name: str
    node_namespace: str
    topic_type: str
    qos_profile: QoSProfile


def type_name(msg_type: type) -> str:
    """nav_msgs.msg.Odometry -> 'nav_msgs/msg/Odometry'."""
    package = msg_type.__module__.split(".")[0]
    return f"{package}/msg/{msg_type.__name__}"


@dataclass(eq=False)
class _Topic:
    name: str
    type_name: str
    publishers: list[BusPublisher] = field(default_factory=list)
    subscriptions: list[BusSubscription] = field(default_factory=list)


class BusPublisher:
    """A publisher on the bus: `publish` queues one delivery per matched subscription."""

    in_process = True

    def __init__(self, bus: InProcessBus, node, topic: _Topic, qos: QoSProfile) -> None:  # noqa: ANN001
        self._bus = bus
        self.node = node
        self.topic = topic
        self.topic_name = topic.name
        self.qos_profile = qos
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        self.history: deque | None = deque(maxlen=max(qos.depth, 1)) if latched else None

    def publish(self, msg: object) -> None:
        if self.history is not None:
            self.history.append(msg)
        self._bus.deliver(self, msg)

    def get_subscription_count(self) -> int:
        return len(self.topic.subscriptions)

    def destroy(self) -> None:
        self._bus.remove_publisher(self)


class BusSubscription:
    """A subscription on the bus; a raw one receives the CDR bytes rclpy would have taken."""

    in_process = True

    def __init__(self, bus: InProcessBus, node, topic: _Topic, msg_type: type, callback: Callable,  # noqa: ANN001
                 qos: QoSProfile, raw: bool, guarded: bool = False) -> None:
        self._bus = bus
        self.node = node
        self.topic = topic
        self.topic_name = topic.name
        self.msg_type = msg_type
        self.callback = callback
        self.qos_profile = qos
        self.raw = raw
        self.canonical = raw and bus.canonical  # its bytes are canonical CDR already (no walk needed)
        self.guarded = guarded  # takes only the graph's publishers' messages (InProcessBus.graph_nodes)

    def get_publisher_count(self) -> int:
        return len(self.topic.publishers)

    def destroy(self) -> None:
        self._bus.remove_subscription(self)


class BusService:
    """A service on the bus: `bus.call(name, request)` runs its callback on the caller's thread."""

    def __init__(self, node, srv_type: type, name: str, callback: Callable) -> None:  # noqa: ANN001
        self.node = node
        self.srv_type = srv_type
        self.srv_name = name
        self.callback = callback


class BusTimer:
    """A timer on the bus. Nothing on the bus waits on a clock: the bus runs due timers only when no
    delivery is left (the lockstep start gate, an invalid input's grace), see `InProcessBus.spin`."""

    def __init__(self, bus: InProcessBus, node, period_s: float, callback: Callable) -> None:  # noqa: ANN001
        self._bus = bus
        self.node = node
        self.timer_period_ns = round(period_s * 1e9)
        self.callback = callback
        self._canceled = False

    def cancel(self) -> None:
        self._canceled = True

    def reset(self) -> None:
        self._canceled = False

    def is_canceled(self) -> bool:
        return self._canceled

    def destroy(self) -> None:
        self._canceled = True
        self._bus.remove_timer(self)


class InProcessBus:
    """Topics, services and timers of the nodes of one process, delivered in FIFO order on one thread."""

    def __init__(self, serialize: Callable[[object], bytes] | None = None) -> None:
        """serialize: the bytes a raw subscriber gets (default: canonical CDR from auv_common.ros.cdr_writer,
        the bytes the recorder would make of rclpy's anyway, so it need not walk them again)."""
        # True: raw subscribers get canonical CDR (padding zeroed, no trailing bytes), see `canonical`.
        self.canonical = serialize is None
        if serialize is None:
            from auv_common.ros.cdr_writer import canonical_bytes as serialize
        self._serialize = serialize
        self.topics: dict[str, _Topic] = {}
        self.services: dict[str, BusService] = {}
        self.timers: list[BusTimer] = []
        self._queue: deque[tuple[BusSubscription, object, dict]] = deque()
        self.delivered = 0
        self.running_node = None  # the node whose callback runs now (who crashed, when one raises)
        self.node_namespace: str | None = None  # the namespace nodes constructed now get (None: rcl's)
        self.context = None  # the rclpy Context nodes built on the bus join (None: rclpy's default)
        # Full names of the graph's nodes: guarded subscriptions take only their publishers' messages
        # (None: from every publisher, as when one node is replayed on its recorded inputs).
        self.graph_nodes: frozenset[str] | None = None
        self.on_foreign: Callable | None = None  # called once per foreign publisher (a ForeignPublisher)
        self.foreign: list = []
        self.ignored = 0
        self._verdicts: dict[BusPublisher, bool] = {}

    # ---------------------------------------------------------------- endpoints

    def _topic(self, name: str, msg_type: type) -> _Topic:
        topic = self.topics.get(name)
        if topic is None:
            topic = self.topics[name] = _Topic(name, type_name(msg_type))
        elif topic.type_name != type_name(msg_type):
            raise ValueError(f"topic '{name}' is {topic.type_name}, not {type_name(msg_type)}")
        return topic

    def publisher(self, node, msg_type: type, name: str, qos: QoSProfile) -> BusPublisher:  # noqa: ANN001
        topic = self._topic(name, msg_type)
        pub = BusPublisher(self, node, topic, qos)
        topic.publishers.append(pub)
        return pub

    def subscription(self, node, msg_type: type, name: str, callback: Callable, qos: QoSProfile,  # noqa: ANN001
                     raw: bool = False, guarded: bool = False) -> BusSubscription:
        topic = self._topic(name, msg_type)
        sub = BusSubscription(self, node, topic, msg_type, callback, qos, raw, guarded)
        topic.subscriptions.append(sub)
        if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:  # a late joiner gets the kept history
            for pub in topic.publishers:
                if guarded and not self.genuine(pub):
                    continue
                for msg in pub.history or ():
                    self._queue.append((sub, msg, {}))
        return sub

    def service(self, node, srv_type: type, name: str, callback: Callable) -> BusService:  # noqa: ANN001
        if name in self.services:
            raise ValueError(f"service '{name}' already exists on the bus")
        service = self.services[name] = BusService(node, srv_type, name, callback)
        return service

    def timer(self, node, period_s: float, callback: Callable) -> BusTimer:  # noqa: ANN001
        timer = BusTimer(self, node, period_s, callback)
        self.timers.append(timer)
        return timer

    def remove_publisher(self, pub: BusPublisher) -> None:
        with contextlib.suppress(ValueError):
            pub.topic.publishers.remove(pub)

    def remove_subscription(self, sub: BusSubscription) -> None:
        with contextlib.suppress(ValueError):
            sub.topic.subscriptions.remove(sub)
        self._queue = deque(item for item in self._queue if item[0] is not sub)

    def remove_service(self, service: BusService) -> None:
        if self.services.get(service.srv_name) is service:
            del self.services[service.srv_name]

    def remove_timer(self, timer: BusTimer) -> None:
        with contextlib.suppress(ValueError):
            self.timers.remove(timer)

    def remove_node(self, node) -> None:  # noqa: ANN001
        """Everything `node` created leaves the bus (its destroy_node)."""
        for topic in self.topics.values():
            topic.publishers = [p for p in topic.publishers if p.node is not node]
            for sub in [s for s in topic.subscriptions if s.node is node]:
                self.remove_subscription(sub)
        self.services = {n: s for n, s in self.services.items() if s.node is not node}
        self.timers = [t for t in self.timers if t.node is not node]

    # ---------------------------------------------------------------- graph queries

    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        return sorted((name, [t.type_name]) for name, t in self.topics.items() if t.publishers or t.subscriptions)

    def count_publishers(self, name: str) -> int:
        topic = self.topics.get(name)
        return len(topic.publishers) if topic else 0

    def count_subscribers(self, name: str) -> int:
        topic = self.topics.get(name)
        return len(topic.subscriptions) if topic else 0

    def publishers_info(self, name: str) -> list[EndpointInfo]:
        topic = self.topics.get(name)
        if topic is None:
            return []
        return [EndpointInfo(p.node.get_name(), p.node.get_namespace(), topic.type_name,
                             discovered_qos(p.qos_profile)) for p in topic.publishers]

    # ---------------------------------------------------------------- delivery

    def genuine(self, pub: BusPublisher) -> bool:
        """The graph's publisher (auv_common.ros.publisher_filter's rule): its node is one of `graph_nodes`
        and the only node of that name on the bus; always True while `graph_nodes` is None. Judged once;
        a foreign publisher is reported once through `on_foreign`."""
        if self.graph_nodes is None:
            return True
        verdict = self._verdicts.get(pub)
        if verdict is None:
            from auv_common.ros.publisher_filter import ForeignPublisher, full_name

            name = pub.node.get_fully_qualified_name()
            same = {id(e.node) for t in self.topics.values() for e in (*t.publishers, *t.subscriptions)
                    if e.node.get_fully_qualified_name() == name}
            verdict = self._verdicts[pub] = name in self.graph_nodes and len(same) == 1
            if not verdict:
                foreign = ForeignPublisher(pub.topic_name, full_name(pub.node.get_name(), pub.node.get_namespace()),
                                           f"in-process {id(pub):x}")
                self.foreign.append(foreign)
                if self.on_foreign is not None:
                    self.on_foreign(foreign)
        return verdict

    def deliver(self, pub: BusPublisher, msg: object) -> None:
        """Queue `msg` for every subscription of the topic (the CDR bytes made once, if anyone wants them);
        a guarded subscription gets only the graph's publishers' messages."""
        cache: dict = {}
        genuine = None
        for sub in pub.topic.subscriptions:
            if sub.guarded:
                if genuine is None:
                    genuine = self.genuine(pub)
                if not genuine:
                    self.ignored += 1
                    continue
            self._queue.append((sub, msg, cache))

    def pending(self) -> int:
        return len(self._queue)

    def spin_once(self) -> bool:
        """Deliver the oldest queued message; False when nothing was queued."""
        if not self._queue:
            return False
        sub, msg, cache = self._queue.popleft()
        self.running_node = sub.node
        if sub.raw:
            data = cache.get("cdr")
            if data is None:
                data = cache["cdr"] = self._serialize(msg)
            sub.callback(data)
        else:
            sub.callback(msg)
        self.running_node = None
        self.delivered += 1
        return True

    def run_due_timers(self) -> int:
        """With nothing left to deliver, every waiting party's timers are due: run each live one once
        (the lockstep start gate, an invalid input's grace)."""
        fired = 0
        for timer in list(self.timers):
            if not timer.is_canceled() and timer in self.timers:
                self.running_node = timer.node
                timer.callback()
                self.running_node = None
                fired += 1
        return fired

    def call(self, name: str, request: object | None = None) -> object:
        """Call a bus service by its resolved name; the response as the service's callback filled it."""
        service = self.services.get(name)
        if service is None:
            raise KeyError(f"no service '{name}' on the bus (have: {sorted(self.services)})")
        if request is None:
            request = service.srv_type.Request()
        return service.callback(request, service.srv_type.Response())

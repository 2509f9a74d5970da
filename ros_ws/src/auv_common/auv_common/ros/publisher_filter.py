"""Lockstep inputs are taken only from the graph's own publishers; a foreign one is ignored and reported once.

The lockstep rule (auv_common.lockstep) keeps the first valid message of the awaited stamp, so a
foreign node that publishes a valid message with that stamp before the genuine one would take its
place. The graph knows its own nodes: bringup gives every node the full names of the graph's nodes
(`lockstep.graph_nodes`), and the recorder the same list. A publisher is the graph's when the graph's
endpoint info (`get_publishers_info_by_topic`) names its node as one of those, and that node name is
on the domain once (a second node of a graph name is another graph, refused by bringup before
release; after release it can only be an impostor). Each publisher is judged once, by its GID, and
the judgement is kept:

* at release: each node's readiness (`LockstepPort.unmatched`) waits until one publisher of each
  of its lockstep subscriptions is named in its endpoint info as the graph's, and judges the named
  ones then, so in flight a genuine message needs no graph query;
* a publisher first seen later is judged at its first message; while its node is not named yet
  (discovery lags), its messages wait (in order, at most DEFERRED_LIMIT) and are judged again at the
  subscription's next take.

A subscription is guarded when its QoS is the lockstep QoS (what makes a topic a lockstep topic),
or when its creator says so (the recorder's taps); others (a mission replacement, a pose reset)
are external inputs and take from anyone. A node without `lockstep.graph_nodes` (a node on its
own, driven by a test) takes from anyone too. On the in-process bus (the batch engine) every
publisher is an object of the bus, which applies the same rule itself (transport.InProcessBus).

The take itself (the publisher's GID with each message) is auv_common.ros.gid_take.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from auv_common.ros import cdr_reader, gid_take

UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"  # what rmw's graph cache names a node it has not heard from yet
DEFERRED_LIMIT = 2000  # messages of unnamed publishers kept per subscription (a recorder tap's depth)


def full_name(name: str, namespace: str) -> str:
    """'/auv' + 'planner' -> '/auv/planner'."""
    return f"{namespace.rstrip('/')}/{name}"


@dataclass(frozen=True)
class ForeignPublisher:
    """A publisher that is not the graph's, as its first message found it."""

    topic: str
    node: str  # its node's full name, as the endpoint info gives it
    gid: str  # dotted hex

    def message(self) -> str:
        return f"foreign publisher {self.node} (gid {self.gid}) on {self.topic}: its messages are ignored"


class PublisherFilter:
    """Which publishers one node's guarded subscriptions take from (see the module docstring)."""

    def __init__(self, node, graph_nodes: Iterable[str],  # noqa: ANN001 - a GraphNode
                 on_foreign: Callable[[ForeignPublisher], None] | None = None) -> None:
        self._node = node
        self.graph_nodes = frozenset(graph_nodes)
        self.on_foreign = on_foreign
        self._verdicts: dict[bytes, bool] = {}
        self.foreign: list[ForeignPublisher] = []
        self.ignored = 0  # messages of foreign publishers not taken

    # ---------------------------------------------------------------- judging

    def _census(self) -> Counter:
        return Counter(full_name(n, ns) for n, ns in self._node.get_node_names_and_namespaces())

    def genuine(self, name: str, namespace: str, census: Counter) -> bool:
        node = full_name(name, namespace)
        return node in self.graph_nodes and census[node] == 1

    def judge(self, topic: str, gid: bytes) -> bool | None:
        """True: the graph's publisher; False: foreign (reported once); None: its node is not named yet."""
        verdict = self._verdicts.get(gid)
        if verdict is not None:
            return verdict
        info = next((i for i in self._node.get_publishers_info_by_topic(topic)
                     if bytes(i.endpoint_gid) == gid), None)
        if info is None or info.node_name == UNKNOWN_NODE:
            return None
        verdict = self._verdicts[gid] = self.genuine(info.node_name, info.node_namespace, self._census())
        if not verdict:
            self._report(ForeignPublisher(topic, full_name(info.node_name, info.node_namespace),
                                          gid_take.gid_text(gid)))
        return verdict

    def settle(self, topic: str) -> str:
        """Judge every publisher of `topic` now (at release); '' or what is missing for that."""
        infos = self._node.get_publishers_info_by_topic(topic)
        census = self._census()
        verdicts = {bytes(i.endpoint_gid): self.genuine(i.node_name, i.node_namespace, census) for i in infos
                    if i.node_name != UNKNOWN_NODE}
        if not any(verdicts.values()):  # (one not named yet is judged at its first message)
            return "no publisher of the graph named yet"
        for gid, verdict in verdicts.items():
            if verdict:  # a foreign one is judged (and reported) at its first message
                self._verdicts.setdefault(gid, True)
        return ""

    def offered(self, infos: list) -> list:
        """The endpoint infos of `infos` not known to be foreign (what the bag lists as offered QoS)."""
        census = self._census()
        return [i for i in infos if i.node_name == UNKNOWN_NODE or self.genuine(i.node_name, i.node_namespace, census)]

    def _report(self, foreign: ForeignPublisher) -> None:
        self.foreign.append(foreign)
        self._node.get_logger().warning(foreign.message())
        if self.on_foreign is not None:
            self.on_foreign(foreign)


# ---------------------------------------------------------------- the take


def guard(subscription, node) -> None:  # noqa: ANN001 - an rclpy Subscription, its GraphNode
    """Mark a DDS subscription as taking only from the graph's publishers (once `node` has a filter)."""
    subscription._publisher_guard = node
    subscription._deferred = []
    subscription._guard_topic = subscription.topic_name  # kept: each is a call into rclpy's C++
    subscription._guard_pointer = gid_take.handle_pointer(subscription)  # the rcl_subscription_t *, for its life


def filter_of(subscription) -> PublisherFilter | None:  # noqa: ANN001
    node = getattr(subscription, "_publisher_guard", None)
    return None if node is None else getattr(node, "publisher_filter", None)


def take_message(subscription) -> tuple | None:  # noqa: ANN001 - an rclpy Subscription
    """What `subscription.handle.take_message(msg_type, raw)` gives, from the graph's publishers only.

    A subscription GraphNode made raw for speed (`_cdr_type` set: auv_common.ros.cdr_reader) gives the
    message read from its bytes, as a typed take would have given it.

    The caller holds the handle (`with subscription.handle:`). Messages of a foreign publisher are
    taken and dropped; those of a publisher whose node is not named yet wait for the next take.
    """
    flt = filter_of(subscription)
    if flt is None:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
        cls = getattr(subscription, "_cdr_type", None)
        if taken is None or cls is None:
            return taken
        return (cdr_reader.read(taken[0], cls), *taken[1:])
    topic = subscription._guard_topic
    deferred = subscription._deferred
    i = 0
    unnamed: set[bytes] = set()  # asked once per take
    while i < len(deferred):  # waiting messages whose publisher is named now, oldest first
        gid = deferred[i][1]
        verdict = None if gid in unnamed else flt.judge(topic, gid)
        if verdict is None:
            unnamed.add(gid)
            i += 1
            continue
        message, _gid, info = deferred.pop(i)
        if verdict:
            return message, info
        flt.ignored += 1
    verdicts = flt._verdicts
    pointer = subscription._guard_pointer
    while (taken := gid_take.take_with_gid(subscription, pointer)) is not None:
        message, gid, info = taken
        verdict = verdicts.get(gid)
        if verdict is None:
            # a publisher with messages waiting keeps its order: its newer ones wait behind them
            verdict = None if any(d[1] == gid for d in deferred) else flt.judge(topic, gid)
        if verdict is None:
            if len(deferred) >= DEFERRED_LIMIT:
                flt.ignored += 1
                flt._node.get_logger().warning(f"{topic}: more than {DEFERRED_LIMIT} messages of unnamed "
                                               "publishers waiting; the oldest is dropped", throttle_duration_sec=5.0)
                deferred.pop(0)
            deferred.append((message, gid, info))
            continue
        if verdict:
            return message, info
        flt.ignored += 1
    return None

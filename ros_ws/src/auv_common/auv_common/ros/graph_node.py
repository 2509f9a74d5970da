"""The base of every node of the graph: rclpy's Node on the graph's transport, without QoS-event handlers.

Transport: a node constructed while an in-process bus is chosen (`auv_common.ros.transport.use`)
has its publishers, subscriptions, services and timers on that bus, and answers the graph queries
the bringup and the recorder make (topics, publisher counts, the publishers' QoS) from it; its
parameters, logger and clock are rclpy's as always. Otherwise everything goes through DDS.

QoS events: rclpy gives each DDS publisher and subscription two event handlers (incompatible QoS,
incompatible type) whose only job is a warning. Each is a waitable the executor visits on every
wake-up: with a dozen endpoints that is two dozen Python objects entered, counted and checked per
message, about a third of a node's cost per lockstep hop (a node with 9 publishers and 5
subscriptions answers ~45 % more round trips per second without them). The graph does not need the
warnings: every lockstep node reports through `~/lockstep_status` which of its endpoints are not
matched, and bringup waits for that before it releases the simulator. A caller that passes its own
`event_callbacks` still gets exactly those.

Messages on DDS (auv_common.ros.codec): a publisher publishes the CDR bytes written by
auv_common.ros.cdr_writer instead of handing rclpy the message to convert, and a subscription takes
the bytes and reads them with auv_common.ros.cdr_reader, whose objects equal rclpy's; nothing a node
sees changes, each hop costs less Python. AUV_CDR_CODEC=0 turns both off.

Publishers: a subscription on the lockstep QoS (or one created with `guarded=True`) takes only the
graph's publishers' messages once the node has a `publisher_filter` (set by its LockstepPort from
`lockstep.graph_nodes`; auv_common.ros.publisher_filter). On the bus the bus applies the same rule.
"""

from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node

from auv_common.ros import codec, publisher_filter, transport
from auv_common.ros.qos import LOCKSTEP_QOS


class GraphNode(Node):
    """A Node on the chosen transport whose DDS endpoints carry no default event handlers."""

    def __init__(self, node_name: str, **kwargs) -> None:  # noqa: ANN003 - rclpy Node's keywords
        # Chosen before Node.__init__, which already creates a publisher (/parameter_events).
        self._bus = transport.current()
        if self._bus is not None:
            # Nothing of this node on DDS: no parameter services, no /rosout (logs still reach stderr).
            kwargs.setdefault("start_parameter_services", False)
            kwargs.setdefault("enable_rosout", False)
            if self._bus.node_namespace is not None:
                kwargs.setdefault("namespace", self._bus.node_namespace)
            if self._bus.context is not None:
                kwargs.setdefault("context", self._bus.context)
        self.publisher_filter: publisher_filter.PublisherFilter | None = None  # None: takes from anyone
        super().__init__(node_name, **kwargs)

    @property
    def bus(self) -> transport.InProcessBus | None:
        """The in-process bus this node is built on (None: DDS)."""
        return self._bus

    def create_publisher(self, msg_type, topic, qos_profile, *, event_callbacks=None, **kwargs):  # noqa: ANN001, ANN003, ANN201
        if self._bus is not None:
            return self._bus.publisher(self, msg_type, self.resolve_topic_name(topic), _profile(qos_profile))
        if event_callbacks is None:
            event_callbacks = PublisherEventCallbacks(use_default_callbacks=False)
        pub = super().create_publisher(msg_type, topic, qos_profile, event_callbacks=event_callbacks, **kwargs)
        if codec.enabled():
            codec.publish_serialized(pub, msg_type)
        return pub

    def create_subscription(self, msg_type, topic, callback, qos_profile, *, event_callbacks=None, raw=False,  # noqa: ANN001, ANN201
                            guarded: bool | None = None, **kwargs):  # noqa: ANN003
        """guarded: take only the graph's publishers' messages (default: when the QoS is the lockstep QoS)."""
        if guarded is None:
            guarded = _profile(qos_profile) == LOCKSTEP_QOS
        if self._bus is not None:
            return self._bus.subscription(self, msg_type, self.resolve_topic_name(topic), callback,
                                          _profile(qos_profile), raw=raw, guarded=guarded)
        if event_callbacks is None:
            event_callbacks = SubscriptionEventCallbacks(use_default_callbacks=False)
        read_here = not raw and codec.enabled() and codec.readable(msg_type, callback)
        if read_here:  # a raw take read by auv_common.ros.cdr_reader: the same message, made 5-10x faster
            callback, raw = codec.reading(callback, msg_type), True
        sub = super().create_subscription(msg_type, topic, callback, qos_profile, event_callbacks=event_callbacks,
                                          raw=raw, **kwargs)
        if read_here:
            sub._cdr_type = msg_type  # publisher_filter.take_message reads what it takes
        if guarded:
            publisher_filter.guard(sub, self)
        return sub

    def create_service(self, srv_type, srv_name, callback, **kwargs):  # noqa: ANN001, ANN003, ANN201
        if self._bus is not None:
            return self._bus.service(self, srv_type, self.resolve_service_name(srv_name), callback)
        return super().create_service(srv_type, srv_name, callback, **kwargs)

    def create_timer(self, timer_period_sec, callback, callback_group=None, clock=None, **kwargs):  # noqa: ANN001, ANN003, ANN201
        if self._bus is not None:
            return self._bus.timer(self, float(timer_period_sec), callback)
        return super().create_timer(timer_period_sec, callback, callback_group, clock, **kwargs)

    def destroy_publisher(self, publisher) -> bool:  # noqa: ANN001
        if isinstance(publisher, transport.BusPublisher):
            publisher.destroy()
            return True
        return super().destroy_publisher(publisher)

    def destroy_subscription(self, subscription) -> bool:  # noqa: ANN001
        if isinstance(subscription, transport.BusSubscription):
            subscription.destroy()
            return True
        return super().destroy_subscription(subscription)

    def destroy_timer(self, timer) -> bool:  # noqa: ANN001
        if isinstance(timer, transport.BusTimer):
            timer.destroy()
            return True
        return super().destroy_timer(timer)

    def destroy_node(self) -> None:
        if self._bus is not None:
            self._bus.remove_node(self)
        super().destroy_node()

    # ---- graph queries (bringup, recorder) -------------------------------------------------

    def get_topic_names_and_types(self, no_demangle: bool = False):  # noqa: ANN201
        if self._bus is not None:
            return self._bus.topic_names_and_types()
        return super().get_topic_names_and_types(no_demangle)

    def count_publishers(self, topic_name: str) -> int:
        if self._bus is not None:
            return self._bus.count_publishers(self.resolve_topic_name(topic_name))
        return super().count_publishers(topic_name)

    def count_subscribers(self, topic_name: str) -> int:
        if self._bus is not None:
            return self._bus.count_subscribers(self.resolve_topic_name(topic_name))
        return super().count_subscribers(topic_name)

    def get_publishers_info_by_topic(self, topic_name: str, no_mangle: bool = False):  # noqa: ANN201
        if self._bus is not None:
            return self._bus.publishers_info(self.resolve_topic_name(topic_name))
        return super().get_publishers_info_by_topic(topic_name, no_mangle)


def _profile(qos) -> object:  # noqa: ANN001
    """A QoSProfile from what rclpy accepts as one (a profile, or a history depth)."""
    from rclpy.qos import QoSProfile

    return qos if isinstance(qos, QoSProfile) else QoSProfile(depth=int(qos))

"""The base of every node of the graph: rclpy's Node without the default QoS-event handlers.

rclpy gives each publisher and subscription two event handlers (incompatible QoS, incompatible
type) whose only job is a warning. Each is a waitable the executor visits on every wake-up: with a
dozen endpoints that is two dozen Python objects entered, counted and checked per message, about a
third of a node's cost per lockstep hop (a node with 9 publishers and 5 subscriptions answers
~45 % more round trips per second without them). The graph does not need the warnings: every
lockstep node reports through `~/lockstep_status` which of its endpoints are not matched, and
bringup waits for that before it releases the simulator. A caller that passes its own
`event_callbacks` still gets exactly those.
"""

from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node


class GraphNode(Node):
    """A Node whose publishers and subscriptions carry no default event handlers."""

    def create_publisher(self, msg_type, topic, qos_profile, *, event_callbacks=None, **kwargs):  # noqa: ANN001, ANN003, ANN201
        if event_callbacks is None:
            event_callbacks = PublisherEventCallbacks(use_default_callbacks=False)
        return super().create_publisher(msg_type, topic, qos_profile, event_callbacks=event_callbacks, **kwargs)

    def create_subscription(self, msg_type, topic, callback, qos_profile, *, event_callbacks=None, **kwargs):  # noqa: ANN001, ANN003, ANN201
        if event_callbacks is None:
            event_callbacks = SubscriptionEventCallbacks(use_default_callbacks=False)
        return super().create_subscription(msg_type, topic, callback, qos_profile, event_callbacks=event_callbacks,
                                           **kwargs)

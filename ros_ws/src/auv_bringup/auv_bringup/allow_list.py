"""Bringup's side of the publisher allow-lists: the graph's node names, and the one report of a foreign publisher.

Every node takes its lockstep inputs only from the graph's publishers (auv_common.ros.publisher_filter);
bringup tells each node which nodes are the graph's (`lockstep.graph_nodes`), and its recorder records
only their messages. The recorder subscribes to every topic the graph publishes, so it meets every
foreign publisher a node could: bringup reports each one once on /diagnostics, as an event of its own
(node name and GID), which the terminal, the summary and the report show. The nodes ignore the same
publisher without reporting it again (a line in their log), so one forger is one event.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

BRINGUP_NODE = "/bringup"  # bringup's own node: the recorder's markers and a stall's report come from it


def graph_node_names(processes: Iterable[tuple[str, str, str]]) -> list[str]:
    """Full names of the graph's nodes from bringup's (label, module, namespace) list, and bringup's own."""
    names = {f"{namespace.rstrip('/')}/{label.rpartition('/')[2]}" for label, _module, namespace in processes}
    return sorted(names | {BRINGUP_NODE})


class ForeignReporter:
    """Publishes one /diagnostics event per foreign publisher, from bringup's node, at the recorder's sim time.

    The publisher is created before release, so it is one of the graph's own.
    """

    def __init__(self, node, clock_ns: Callable[[], int]) -> None:  # noqa: ANN001 - bringup's GraphNode
        from diagnostic_msgs.msg import DiagnosticArray

        from auv_common import topics
        from auv_common.ros.qos import LOCKSTEP_QOS

        self._name = node.get_name()
        self._clock_ns = clock_ns
        self._pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, LOCKSTEP_QOS)
        self.reported: list = []

    def __call__(self, foreign) -> None:  # noqa: ANN001 - a publisher_filter.ForeignPublisher
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        from auv_common.ros.conversions import time_msg

        self.reported.append(foreign)
        msg = DiagnosticArray()
        msg.header.stamp = time_msg(max(self._clock_ns(), 0))
        msg.status = [
            DiagnosticStatus(level=DiagnosticStatus.OK, name=self._name, message="supervising",
                             hardware_id=self._name),
            DiagnosticStatus(level=DiagnosticStatus.WARN, name=self._name, message=foreign.message(),
                             hardware_id=self._name,
                             values=[KeyValue(key="node", value=foreign.node), KeyValue(key="gid", value=foreign.gid),
                                     KeyValue(key="topic", value=foreign.topic)]),
        ]
        self._pub.publish(msg)

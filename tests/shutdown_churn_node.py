"""A node that takes through gid_take as fast as it can, for tests/test_shutdown_faults.py.

A timer publishes to the node's own lockstep topic every millisecond and two guarded subscriptions
(typed and raw) take each message through auv_common.ros.gid_take, so a stop signal lands while a
ctypes take, a wait or a callback is under way: the moments a shutdown use-after-free would need.
It prints `taking` once both subscriptions have taken a message (the test stops it only then).
"""

from __future__ import annotations

from std_msgs.msg import Float64

from auv_common.ros.graph_node import GraphNode
from auv_common.ros.node_main import run_node
from auv_common.ros.publisher_filter import PublisherFilter
from auv_common.ros.qos import LOCKSTEP_QOS


class ChurnNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("churn")
        self.publisher_filter = PublisherFilter(self, [self.get_fully_qualified_name()])
        self._pub = self.create_publisher(Float64, "churn", LOCKSTEP_QOS)
        self._taken = {"typed": 0, "raw": 0}
        self.create_subscription(Float64, "churn", lambda _m: self._count("typed"), LOCKSTEP_QOS)
        self.create_subscription(Float64, "churn", lambda _m: self._count("raw"), LOCKSTEP_QOS, raw=True)
        self._value = 0.0
        self.create_timer(0.001, self._tick)

    def _tick(self) -> None:
        self._value += 1.0
        self._pub.publish(Float64(data=self._value))

    def _count(self, kind: str) -> None:
        first = not all(self._taken.values())
        self._taken[kind] += 1
        if first and all(self._taken.values()):
            print("taking", flush=True)


def main() -> None:
    raise SystemExit(run_node(ChurnNode))


if __name__ == "__main__":
    main()

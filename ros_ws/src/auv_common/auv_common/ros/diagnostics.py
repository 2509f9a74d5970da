"""/diagnostics of one node, published on sim time (driven by the lockstep, never a wall timer)."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from auv_common import topics
from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import ns_from_seconds


def key_values(values: dict[str, object]) -> list[KeyValue]:
    return [KeyValue(key=str(k), value=_format_value(v)) for k, v in values.items()]


def _format_value(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


class Diagnostics:
    """Collects one node's health and publishes /diagnostics on sim time, deterministically.

    Publication is driven by the lockstep (`tick` with the step stamp), never by a wall timer,
    so the bag holds the same diagnostics in every run with the same seed.
    """

    def __init__(self, node: Node, period_s: float = 1.0) -> None:
        self._node = node
        self._pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, LOCKSTEP_QOS)
        self._period_ns = ns_from_seconds(period_s)
        self._next_ns = 0
        self._name = f"{node.get_name()}"
        self._level = DiagnosticStatus.OK
        self._message = "starting"
        self._values: dict[str, object] = {}
        self._events: list[DiagnosticStatus] = []
        self.rejected: dict[str, int] = {}
        self._health_pub = None

    def publish_health(self, publisher) -> None:  # noqa: ANN001 - an rclpy Publisher of DiagnosticArray
        """Also publish the node's own status on `publisher` with every periodic /diagnostics report.

        /diagnostics is global and names the node only by its base name, so a fleet's estimators all
        report as 'estimator'; the health topic is relative (namespaced) and its status carries the
        node's full name and its namespace (auv_common.wire, estimator health). Only the periodic
        reports, without events or `rejected.*` counters: a refused foreign message forces an extra
        /diagnostics report, but leaves the health stream (and what supervision reads) as it was.
        """
        self._health_pub = publisher

    def set_status(self, level: bytes, message: str, **values: object) -> None:
        self._level = level
        self._message = message
        self._values.update(values)

    def update_values(self, **values: object) -> None:
        self._values.update(values)

    def reject(self, what: str, reason: str) -> None:
        """Record a refused input; reported at the next tick as a WARN event."""
        self.rejected[what] = self.rejected.get(what, 0) + 1
        self._events.append(
            DiagnosticStatus(
                level=DiagnosticStatus.WARN,
                name=f"{self._name}: input rejected",
                message=f"{what}: {reason}",
                hardware_id=self._name,
                values=key_values({"rejected_total": self.rejected[what]}),
            )
        )
        self._node.get_logger().warning(f"rejected {what}: {reason}", throttle_duration_sec=5.0)

    def event(self, level: bytes, message: str) -> None:
        """A one-off status (a switch, a fault) published at the next tick."""
        self._events.append(DiagnosticStatus(level=level, name=self._name, message=message, hardware_id=self._name))

    def tick(self, t_ns: int, force: bool = False) -> None:
        periodic = t_ns >= self._next_ns
        if not (force or self._events or periodic):
            return
        status = DiagnosticStatus(
            level=self._level,
            name=self._name,
            message=self._message,
            hardware_id=self._name,
            values=key_values({**self._values, **{f"rejected.{k}": v for k, v in sorted(self.rejected.items())}}),
        )
        msg = DiagnosticArray()
        msg.header.stamp = time_msg(t_ns)
        msg.status = [status, *self._events]
        self._pub.publish(msg)
        if self._health_pub is not None and periodic:
            health = DiagnosticArray()
            health.header.stamp = msg.header.stamp
            full = self._node.get_fully_qualified_name()
            health.status = [DiagnosticStatus(level=status.level, name=full, message=status.message,
                                              hardware_id=self._node.get_namespace().strip("/"),
                                              values=key_values(self._values))]
            self._health_pub.publish(health)
        self._events = []
        while self._next_ns <= t_ns:
            self._next_ns += self._period_ns



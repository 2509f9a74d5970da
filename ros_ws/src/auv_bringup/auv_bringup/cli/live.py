"""A short-lived rclpy node of the command line on the running graph's domain (as `ros2`'s daemon-less verbs).

The environment is the graph's own (auv_bringup.graph.ros_environment: loopback discovery, the project's
Fast DDS profile) on the caller's ROS_DOMAIN_ID, which bringup prints; without one the verb refuses
instead of guessing. The node has its own Context and executor, a name of its own (two `auv` calls at
once never clash) and no parameter services, so it never shows in `auv param` listings.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from auv_bringup.cli.common import Failure, usage

DISCOVERY_SETTLE_S = 1.5  # a fresh participant's first view of the graph is partial for about a second


def apply_graph_environment() -> None:
    """This process's environment as the graph's (before rclpy starts); exit 2 without a usable domain."""
    if "ROS_DOMAIN_ID" not in os.environ:
        raise usage("set ROS_DOMAIN_ID to the graph's domain (auv run prints it); refusing to guess")
    from auv_bringup.graph import GraphError, check_domain_id, ros_environment
    from auv_common.dds import PROFILE_VARIABLES

    try:
        check_domain_id()
    except GraphError as exc:
        raise usage(str(exc)) from None
    env = ros_environment()
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION",
                                           *PROFILE_VARIABLES) if k in env})


def full_node_name(node: str, namespace: str) -> str:
    """'controller' -> '/<namespace>/controller'; a name with a leading '/' is taken as it is."""
    return node if node.startswith("/") else f"/{namespace}/{node}"


class LiveGraph:
    """The command line's node on the graph; use as a context manager."""

    def __init__(self, verb: str) -> None:
        apply_graph_environment()
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(f"auv_cli_{verb}_{os.getpid()}", context=self.context,
                                      start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.started = time.monotonic()

    def __enter__(self) -> LiveGraph:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)

    @property
    def domain(self) -> str:
        return os.environ.get("ROS_DOMAIN_ID", "?")

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spin until condition() holds (True) or `timeout` wall seconds pass (then condition() once more)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return condition()

    def settle(self) -> None:
        """Give discovery its first second, so that a listing is the whole graph, not a part."""
        remaining = DISCOVERY_SETTLE_S - (time.monotonic() - self.started)
        if remaining > 0:
            self.spin_until(lambda: False, remaining)

    def node_names(self) -> list[str]:
        """Full names of the graph's nodes (the command line's own left out)."""
        own = self.node.get_fully_qualified_name()
        names = {f"{ns.rstrip('/')}/{name}" for name, ns in self.node.get_node_names_and_namespaces()}
        return sorted(n for n in names if n != own and "/auv_cli_" not in n)

    def require_node(self, full_name: str, timeout: float) -> None:
        """Wait for `full_name` on the graph; Failure naming the nodes that do run (a fleet: which namespace)."""
        if self.spin_until(lambda: full_name in self.node_names(), timeout):
            return
        raise Failure(not_found_message(full_name, self.node_names(), self.domain))

    def topic_types(self) -> dict[str, list[str]]:
        return dict(self.node.get_topic_names_and_types())


def not_found_message(full_name: str, running: list[str], domain: str) -> str:
    """'node '/auv/controller' not found; running: /auv1/controller, /auv2/controller — pass --namespace'."""
    if not running:
        return f"node '{full_name}' not found: no node of a graph runs on ROS_DOMAIN_ID={domain}"
    base = full_name.rpartition("/")[2]
    same = [n for n in running if n.rpartition("/")[2] == base]
    if same:
        return f"node '{full_name}' not found; running: {', '.join(same)} — pass --namespace or the full name"
    return f"node '{full_name}' not found on ROS_DOMAIN_ID={domain}; running: {', '.join(running)}"

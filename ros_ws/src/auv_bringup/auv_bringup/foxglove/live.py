"""The Foxglove server of a live run: what GraphRun calls (start, attach, poll, close).

The server starts before the graph (a client may connect while the nodes start), takes the recorder's
tap, so the client sees the bag's own messages as the recorder holds them, and once the graph is up
gets a GraphAccess on the run's transport. It only reads what the recorder already made and never
waits, so a lockstep run is the same byte for byte with or without it, with or without a client
(tests/test_foxglove_identical.py); steering from a client changes the run as `auv param set` and
`auv mission ...` do.
"""

from __future__ import annotations

import sys

from auv_bringup.foxglove.address import parse_address
from auv_bringup.foxglove.server import FoxgloveServer

PLANNER_COMMANDS = ("pause", "resume", "abort")
ESTIMATOR_RESET = "estimator/reset"
MISSION_REPLACE = "mission/replace"
SET_POSE = "set_pose"


def node_names(processes: list[tuple[str, str, str]]) -> list[str]:
    """bringup's (label, module, namespace) -> the nodes' full names ('/auv/controller')."""
    return [f"{namespace.rstrip('/')}/{label.rpartition('/')[2]}" for label, _module, namespace in processes]


def graph_services(namespaces: list[str]) -> list[str]:
    return [f"/{ns}/planner/{cmd}" for ns in namespaces for cmd in PLANNER_COMMANDS] + [
        f"/{ns}/{ESTIMATOR_RESET}" for ns in namespaces]


def latched_topics(namespaces: list[str]) -> list[str]:
    """Published once and kept for late joiners: the mission path and the markers drawn from it."""
    return [f"/{ns}/{topic}" for ns in namespaces for topic in ("mission/path", "mission/markers")]


def graph_inputs(namespaces: list[str]) -> dict[str, str]:
    out = {}
    for ns in namespaces:
        out[f"/{ns}/{MISSION_REPLACE}"] = "nav_msgs/msg/Path"
        out[f"/{ns}/{SET_POSE}"] = "geometry_msgs/msg/PoseWithCovarianceStamped"
    return out


class _Unavailable:
    """A GraphAccess that is not there: the graph is still starting, or the run has ended."""

    nodes: list[str] = []  # noqa: RUF012

    def __init__(self, reason: str) -> None:
        self.reason = reason

    def poll(self) -> None:
        """Nothing queued."""

    def __getattr__(self, name: str):  # noqa: ANN204
        from auv_bringup.foxglove.access import AccessError

        def refuse(*_args, **_kwargs):  # noqa: ANN002, ANN003, ANN202
            raise AccessError(self.reason)

        return refuse


class LiveSession:
    """One run's server, its GraphAccess once the graph is up."""

    def __init__(self, address: str, allow_remote: bool, name: str, processes: list, namespaces: list[str],
                 announce: bool = True) -> None:
        host, port = parse_address(address, allow_remote)
        self._processes = processes
        self._namespaces = namespaces
        self.server = FoxgloveServer(host, port, name=f"auv run {name}",
                                     access=_Unavailable("the graph is still starting"),
                                     services=graph_services(namespaces), inputs=graph_inputs(namespaces),
                                     latched=latched_topics(namespaces))
        self.access = None
        if announce:
            print(f"bringup: foxglove: serving the run on {self.server.url} (Foxglove: Open connection > "
                  f"Foxglove WebSocket)", file=sys.stderr)

    def attach_recorder(self, recorder) -> None:  # noqa: ANN001 - a BagRecorder, before its first add_topic
        recorder.tap = self.server

    def attach_dds(self, context) -> None:  # noqa: ANN001 - bringup's rclpy Context
        from auv_bringup.foxglove.access import DdsAccess

        self._use(DdsAccess(context, node_names(self._processes), self._service_names(), self._input_classes(),
                            self.server.parameters_changed))

    def attach_bus(self, graph) -> None:  # noqa: ANN001 - the BatchGraph
        from auv_bringup.foxglove.access import BusAccess

        nodes = {f"{n.node.get_namespace().rstrip('/')}/{n.node.get_name()}": n.node for n in graph.nodes}
        self._use(BusAccess(graph, nodes, self._service_names(), self._input_classes(),
                            self.server.parameters_changed))

    def _use(self, access) -> None:  # noqa: ANN001
        self.access = self.server.access = access

    def _service_names(self) -> list[str]:
        return graph_services(self._namespaces)

    def _input_classes(self) -> dict[str, type]:
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Path

        classes = {"nav_msgs/msg/Path": Path, "geometry_msgs/msg/PoseWithCovarianceStamped": PoseWithCovarianceStamped}
        return {topic: classes[kind] for topic, kind in self.server.inputs.items()}

    def poll(self) -> None:
        """The batch engine's requests, run on the run's thread (between slices)."""
        if self.access is not None:
            self.access.poll()

    def close(self) -> None:
        if self.access is not None:
            self.access.close()
        self.server.access = _Unavailable("the run has ended")
        self.server.stop()


def start(options, processes: list, namespaces: list[str]) -> LiveSession | None:  # noqa: ANN001 - RunOptions
    """The run's server when --foxglove was given, else None."""
    from auv_bringup.foxglove.address import AddressError
    from auv_bringup.foxglove.server import ServerError
    from auv_bringup.graph import GraphError

    if options.foxglove is None:
        return None
    try:
        return LiveSession(options.foxglove, options.foxglove_remote, options.name, processes, namespaces,
                           announce=options.print_events)
    except (AddressError, ServerError) as exc:
        raise GraphError(f"--foxglove: {exc}") from None

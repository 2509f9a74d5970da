"""GraphAccess: what the Foxglove server asks of the graph's nodes, on the graph's own transport.

Parameters are the nodes' ROS parameters, changed through the same path `auv param set` takes: the
parameter's type is asked first (an integer for a double is sent as a double), then set_parameters
reaches the node's guard (auv_common.ros.parameters.guard_live_parameters), which checks the value,
refuses it with the reason or accepts it, and puts the event on /diagnostics. Services are the
planner's and the estimator's std_srvs/Trigger services; a client's message is published on the
graph's topic like `auv mission replace` does, so the planner validates it as usual.

DdsAccess (processes, composed engines): a node of its own in bringup's rclpy context, spun by its own
executor thread; a request waits for the node's answer. The Foxglove server calls from its threads.
BusAccess (batch engine): the bus has one thread, the run's; a request is queued and run there between
two slices of deliveries (`poll`), and the server's thread waits for it.
Both report parameter changes (any node's /parameter_events) to `on_change(node, [(name, value)])`.
"""

from __future__ import annotations

import contextlib
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future

ANSWER_TIMEOUT_S = 10.0  # wall seconds a node has to answer (a busy machine)
REPLACE_QOS_DEPTH = 10  # as auv_bringup.mission_control publishes


class AccessError(RuntimeError):
    """A request the graph could not answer (no such node or service, no answer, the run has ended)."""


class DdsAccess:
    """The graph over DDS, from a node of bringup's context with its own executor thread."""

    def __init__(self, context, nodes: list[str], services: list[str], topics: dict[str, type],  # noqa: ANN001
                 on_change: Callable[[str, list], None]) -> None:
        from rcl_interfaces.msg import ParameterEvent
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter_client import AsyncParameterClient
        from std_srvs.srv import Trigger

        from auv_common.ros.graph_node import GraphNode

        self.node = GraphNode("foxglove_server", context=context, start_parameter_services=False)
        self.nodes = list(nodes)
        self._parameters = {name: AsyncParameterClient(self.node, name) for name in nodes}
        self._services = {name: self.node.create_client(Trigger, name) for name in services}
        self._publishers = {topic: self.node.create_publisher(cls, topic, REPLACE_QOS_DEPTH)
                            for topic, cls in topics.items()}
        self.node.create_subscription(
            ParameterEvent, "/parameter_events",
            lambda e: on_change(e.node, [(p.name, p.value) for p in (*e.new_parameters, *e.changed_parameters)]),
            100)
        self._executor = SingleThreadedExecutor(context=context)
        self._executor.add_node(self.node)
        self._closed = False
        self._thread = threading.Thread(target=self._spin, name="foxglove_dds", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        with contextlib.suppress(Exception):  # the context shut down under it at the end of the run
            while not self._closed:
                self._executor.spin_once(timeout_sec=0.1)

    def _answer(self, future, what: str):  # noqa: ANN001, ANN202
        done = threading.Event()
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(ANSWER_TIMEOUT_S) or future.result() is None:
            raise AccessError(f"{what}: no answer in {ANSWER_TIMEOUT_S:g} s")
        return future.result()

    def _client(self, node: str):  # noqa: ANN202
        if self._closed:
            raise AccessError("the run has ended")
        client = self._parameters.get(node)
        if client is None:
            raise AccessError(f"no node '{node}' in this graph (nodes: {', '.join(self.nodes)})")
        if not client.services_are_ready():
            raise AccessError(f"{node}: parameter services not available")
        return client

    def list_parameters(self, node: str) -> list[str]:
        return list(self._answer(self._client(node).list_parameters(), node).result.names)

    def get_parameters(self, node: str, names: list[str]) -> list:
        """ParameterValue messages, one per name (NOT_SET for one the node does not have a value of)."""
        from rcl_interfaces.msg import ParameterValue

        client = self._client(node)
        values = list(self._answer(client.get_parameters(names), node).values)
        if len(values) == len(names):
            return values
        # rclpy answers a request holding an unset (or unknown) name with nothing: ask one by one
        out = []
        for name in names:
            one = list(self._answer(client.get_parameters([name]), node).values)
            out.append(one[0] if one else ParameterValue())
        return out

    def parameter_type(self, node: str, name: str) -> int:
        types = list(self._answer(self._client(node).get_parameter_types([name]), node).types)
        return types[0] if types else 0

    def set_parameter(self, node: str, parameter) -> tuple[bool, str]:  # noqa: ANN001 - rclpy Parameter
        result = self._answer(self._client(node).set_parameters([parameter]), node).results[0]
        return (result.successful, result.reason)

    def call_trigger(self, service: str):  # noqa: ANN201 - std_srvs/Trigger.Response
        from std_srvs.srv import Trigger

        client = self._services.get(service)
        if client is None or self._closed:
            raise AccessError(f"no service '{service}'" if client is None else "the run has ended")
        if not client.service_is_ready():
            raise AccessError(f"{service}: service not available")
        return self._answer(client.call_async(Trigger.Request()), service)

    def publish(self, topic: str, msg) -> None:  # noqa: ANN001
        if not self._closed:
            self._publishers[topic].publish(msg)

    def poll(self) -> None:
        """Nothing to do on the run's thread: the executor thread answers."""

    def close(self) -> None:
        self._closed = True
        self._thread.join(timeout=5.0)
        self._executor.shutdown()
        self.node.destroy_node()


class BusAccess:
    """The batch engine's bus: every request runs on the run's thread, at `poll` between slices."""

    def __init__(self, graph, nodes: dict[str, object], services: list[str], topics: dict[str, type],  # noqa: ANN001
                 on_change: Callable[[str, list], None]) -> None:
        """graph: the BatchGraph (its bus, make_node); nodes: full name -> the node object."""
        from rcl_interfaces.msg import ParameterEvent

        self._graph = graph
        self._nodes = nodes
        self.nodes = list(nodes)
        self._services = list(services)
        self.node = graph.make_node("foxglove_server")
        self._publishers = {topic: self.node.create_publisher(cls, topic, REPLACE_QOS_DEPTH)
                            for topic, cls in topics.items()}
        self.node.create_subscription(
            ParameterEvent, "/parameter_events",
            lambda e: on_change(e.node, [(p.name, p.value) for p in (*e.new_parameters, *e.changed_parameters)]),
            100)
        self._requests: queue.SimpleQueue = queue.SimpleQueue()
        self._closed = False

    def _on_run_thread(self, job: Callable[[], object]) -> object:
        """Run `job` at the run's next poll and wait for it."""
        if self._closed:
            raise AccessError("the run has ended")
        future: Future = Future()
        self._requests.put((job, future))
        try:
            return future.result(timeout=ANSWER_TIMEOUT_S)
        except TimeoutError:
            raise AccessError(f"no answer in {ANSWER_TIMEOUT_S:g} s (the run has ended?)") from None

    def poll(self) -> None:
        """Run the queued requests (the batch loop calls this between slices, on the run's thread)."""
        while True:
            try:
                job, future = self._requests.get_nowait()
            except queue.Empty:
                return
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(job())
            except Exception as exc:  # noqa: BLE001 - handed to the waiting request
                future.set_exception(exc)

    def _node(self, name: str):  # noqa: ANN202
        node = self._nodes.get(name)
        if node is None:
            raise AccessError(f"no node '{name}' in this graph (nodes: {', '.join(self.nodes)})")
        return node

    def list_parameters(self, node: str) -> list[str]:
        target = self._node(node)
        return self._on_run_thread(lambda: list(target.list_parameters([], 0).names))

    def get_parameters(self, node: str, names: list[str]) -> list:
        """As rclpy's GetParameters service answers, but a value per name (NOT_SET where it has none)."""
        from rcl_interfaces.msg import ParameterValue
        from rclpy.exceptions import ParameterNotDeclaredException, ParameterUninitializedException

        target = self._node(node)

        def get() -> list:
            out = []
            for name in names:
                try:
                    out.append(target.get_parameter(name).get_parameter_value())
                except (ParameterNotDeclaredException, ParameterUninitializedException):
                    out.append(ParameterValue())
            return out

        return self._on_run_thread(get)

    def parameter_type(self, node: str, name: str) -> int:
        from rclpy.exceptions import ParameterNotDeclaredException

        target = self._node(node)

        def get() -> int:
            try:
                return int(target.get_parameter_type(name))
            except ParameterNotDeclaredException:
                return 0

        return self._on_run_thread(get)

    def set_parameter(self, node: str, parameter) -> tuple[bool, str]:  # noqa: ANN001
        """As rclpy's SetParameters service does it: set_parameters_atomically, an undeclared name answered."""
        from rclpy.exceptions import ParameterNotDeclaredException

        target = self._node(node)

        def set_() -> tuple[bool, str]:
            try:
                result = target.set_parameters_atomically([parameter])
            except ParameterNotDeclaredException as exc:
                return (False, str(exc))
            return (result.successful, result.reason)

        return self._on_run_thread(set_)

    def call_trigger(self, service: str):  # noqa: ANN201
        if service not in self._services:
            raise AccessError(f"no service '{service}'")
        return self._on_run_thread(lambda: self._graph.bus.call(service))

    def publish(self, topic: str, msg) -> None:  # noqa: ANN001
        """Queued for the run's thread (the bus is not thread-safe); nobody waits for it."""
        if not self._closed:
            self._requests.put((lambda: self._publishers[topic].publish(msg), Future()))

    def close(self) -> None:
        """The run is over: what is still queued is answered 'the run has ended'."""
        self._closed = True
        while True:
            try:
                _job, future = self._requests.get_nowait()
            except queue.Empty:
                break
            if future.set_running_or_notify_cancel():
                future.set_exception(AccessError("the run has ended"))
        with contextlib.suppress(Exception):  # the bus goes with the run
            self.node.destroy_node()

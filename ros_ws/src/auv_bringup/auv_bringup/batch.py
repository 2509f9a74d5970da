"""The batch engine: every node of the graph in this process on an in-process bus, no DDS.

The same node classes as the multi-process graph, with the same parameters files, names and
namespaces, are built on an `auv_common.ros.transport.InProcessBus`; the recorder subscribes on
the bus too. Releasing the simulator queues step 0, and working through the bus's FIFO queue flies
the run: each delivery calls a node's callback, whose outputs queue the next deliveries, until the
simulator has answered its last step and nothing is left. Nothing waits on a wall clock, so a run
goes at the speed of its cores and their message conversion, and since every lockstep input is
matched by stamp, the bag is byte-identical to the multi-process graph's for the same scenario and
seed (tests/test_batch_engine.py).

Used by GraphRun (`bringup --engine batch`), by campaign workers and by tests.
"""

from __future__ import annotations

import contextlib
import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

# module -> (the node's default name, which bringup keys its parameters by; its class), for every node
# module bringup starts (auv_bringup.graph.NODES; a fleet hosts its vehicles in the one simulator node)
NODE_MODULES = {
    "auv_dynamics.simulator_node": ("simulator", "SimulatorNode"),
    "auv_control.thruster_node": ("thrusters", "ThrusterNode"),
    "auv_estimation.estimator_node": ("estimator", "EstimatorNode"),
    "auv_guidance.planner_node": ("planner", "PlannerNode"),
    "auv_control.controller_node": ("controller", "ControllerNode"),
}
# Deliveries between two looks at the clock, the stop flag and the progress bar (about one step).
DELIVERIES_PER_SLICE = 64


class BatchStallError(RuntimeError):
    """Nothing is left to deliver and no timer is due, but the run has not reached its end."""


class NodeCrashError(RuntimeError):
    """A node's callback raised: the batch run's crash, named by the node."""

    def __init__(self, node: str, exc: BaseException) -> None:
        super().__init__(f"node '{node}' crashed: {type(exc).__name__}: {exc}")
        self.node = node
        self.original = exc


@dataclass
class BatchNode:
    label: str  # bringup's label ('thrusters', 'auv1/planner')
    node: object


def node_class(module: str) -> type:
    return getattr(importlib.import_module(module), NODE_MODULES[module][1])


class BatchGraph:
    """Build the graph's nodes on a bus, release the simulator, deliver until the run is done."""

    def __init__(self, processes: list[tuple[str, str, str]], params_files: list[Path],
                 log_dir: Path | None = None) -> None:
        """processes: bringup's (label, module, namespace) per node, in start order."""
        self.processes = processes
        self.params_files = params_files
        self.log_dir = log_dir
        self.nodes: list[BatchNode] = []
        self.bus = None
        self.context = None

    # ---------------------------------------------------------------- build

    def start_rclpy(self) -> None:
        """One rclpy context holding the params files (rcl matches them by the nodes' full names)."""
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        if self.log_dir is not None and "ROS_LOG_DIR" not in os.environ:
            os.environ["ROS_LOG_DIR"] = str(self.log_dir)
        args = ["auv_bringup.batch", "--ros-args", "--disable-stdout-logs"]
        for f in self.params_files:
            args += ["--params-file", str(f)]
        self.context = Context()
        rclpy.init(context=self.context, args=args, signal_handler_options=SignalHandlerOptions.NO)

    def build(self) -> None:
        """Every node, in bringup's order, on a fresh bus (a configuration error raises ValueError)."""
        from auv_common.ros import transport

        self.bus = transport.InProcessBus()
        self.bus.context = self.context
        for label, module, namespace in self.processes:
            cls = node_class(module)
            self.bus.node_namespace = namespace
            with transport.use(self.bus):
                self.nodes.append(BatchNode(label, cls()))
        self.bus.node_namespace = None

    def make_node(self, name: str, namespace: str = "/"):  # noqa: ANN201 - a GraphNode
        """A further node on the bus (bringup's own, the recorder's)."""
        from auv_common.ros import transport
        from auv_common.ros.graph_node import GraphNode

        with transport.use(self.bus):
            return GraphNode(name, namespace=namespace, context=self.context, use_global_arguments=False)

    def node(self, label: str):  # noqa: ANN201
        return next(n.node for n in self.nodes if n.label == label)

    # ---------------------------------------------------------------- run

    def release(self, simulator_label: str = "simulator") -> None:
        """paused:=false on the simulator (as bringup's parameter client does), then its start gate."""
        from rclpy.parameter import Parameter

        sim = self.node(simulator_label)
        result = sim.set_parameters([Parameter("paused", Parameter.Type.BOOL, False)])[0]
        if not result.successful:
            raise RuntimeError(f"simulator refused to start: {result.reason}")
        self._run_timers()

    def deliver(self, max_deliveries: int = DELIVERIES_PER_SLICE) -> int:
        """Up to `max_deliveries` deliveries; a callback's exception becomes a NodeCrashError naming its node."""
        n = 0
        try:
            while n < max_deliveries and self.bus.spin_once():
                n += 1
        except Exception as exc:  # noqa: BLE001 - a node's crash, reported with its name
            raise NodeCrashError(self._label_of(self.bus.running_node), exc) from exc
        return n

    def step_idle(self) -> bool:
        """Nothing to deliver: run the due timers (the start gate, a grace); True if any delivery follows."""
        self._run_timers()
        return self.bus.pending() > 0

    def _run_timers(self) -> None:
        try:
            self.bus.run_due_timers()
        except Exception as exc:  # noqa: BLE001
            raise NodeCrashError(self._label_of(self.bus.running_node), exc) from exc

    def _label_of(self, node) -> str:  # noqa: ANN001
        for n in self.nodes:
            if n.node is node:
                return n.label
        return node.get_name() if node is not None else "?"

    def waits(self) -> dict[str, str]:
        """What each node waits for (its lockstep status), for a stall's message."""
        out = {}
        for n in self.nodes:
            port = getattr(n.node, "port", None)
            if port is not None:
                unmatched = port.unmatched()
                out[n.label] = ("unmatched: " + "; ".join(unmatched)) if unmatched else port.waiting_for()
        return out

    def run(self, done: Callable[[], bool], on_slice: Callable[[], None] = lambda: None) -> None:
        """Deliver until `done()`, calling `on_slice` between slices (progress, stop requests).

        Raises BatchStallError when nothing is left to deliver and no timer starts anything before `done`.
        """
        while not done():
            if self.deliver() == 0 and not self.step_idle():
                if done():
                    break
                raise BatchStallError("; ".join(f"{label} waits for {w}" for label, w in self.waits().items()))
            on_slice()
        while self.deliver():  # what the last step still queued (final diagnostics)
            pass

    # ---------------------------------------------------------------- stop

    def shutdown(self, extra_nodes: tuple = ()) -> None:
        import rclpy

        for node in [*extra_nodes, *(n.node for n in reversed(self.nodes))]:
            with contextlib.suppress(Exception):  # a node half-built by a failed start-up
                node.destroy_node()
        self.nodes = []
        if self.context is not None:
            rclpy.try_shutdown(context=self.context)
            self.context = None


# ---------------------------------------------------------------- one node on recorded inputs

def run_node_parameters(run_dir: Path, node: str) -> tuple[str, dict]:
    """(namespace, parameters) bringup gave node `node` ('controller') of a run: its params.yaml, then
    params/*.yaml in order, as rcl applied them. FileNotFoundError when the folder has none."""
    import yaml

    values: dict = {}
    namespace = None
    for path in [run_dir / "params.yaml", *sorted((run_dir / "params").glob("*.yaml"))]:
        if not path.is_file():
            continue
        for key, entry in (yaml.safe_load(path.read_text()) or {}).items():
            if str(key).endswith(f"/{node}"):
                namespace = namespace or str(key).removesuffix(f"/{node}").strip("/")
                values.update((entry or {}).get("ros__parameters", {}))
    if not values:
        raise FileNotFoundError(f"{run_dir / 'params.yaml'}: no {node} parameters (not a bringup run folder?)")
    return namespace or "auv", values


def recorded_messages(bag_dir: Path, topics: list[str]) -> list[tuple[str, object]]:
    """(topic, rclpy message) of every recorded message on `topics`, in the bag's (log time) order."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader

    from auv_common.ros.recorder import message_class

    with Reader(Path(bag_dir)) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        types = {c.topic: message_class(c.msgtype) for c in connections}
        return [(conn.topic, deserialize_message(bytes(raw), types[conn.topic]))
                for conn, _t, raw in reader.messages(connections=connections)]


def replay_node(module: str, namespace: str, parameters: dict, messages: list[tuple[str, object]],
                outputs: dict[str, type]) -> dict[str, list]:
    """What the node of `module` publishes on `outputs` ({topic: message class}) when fed `messages`.

    The node is the graph's own class, alone on a bus in its own rclpy context, with `parameters` as
    its ROS parameters (as bringup gives them); each (topic, message) is published to it in the order
    given and delivered before the next. So the offline re-runs (another law, other EKF parameters)
    run exactly the code that flew, and with the recorded parameters and the messages in the order
    the graph sent them they reproduce the recorded outputs bit for bit. Topics are absolute.
    No timer runs: an input that was invalid when recorded is refused as it was live, but the
    wall-clock grace that let a live step go on without it does not fire here.
    """
    import tempfile

    import yaml

    from auv_common.ros.qos import LOCKSTEP_QOS

    name = NODE_MODULES[module][0]
    full_name = f"{namespace.rstrip('/')}/{name}" if namespace.strip("/") else f"/{name}"
    values = {k: v for k, v in parameters.items() if v != []}  # an empty list has no type for rcl
    source = None
    with tempfile.TemporaryDirectory(prefix="auv_replay_") as tmp:
        params_file = Path(tmp) / "params.yaml"
        params_file.write_text(yaml.safe_dump({full_name: {"ros__parameters": values}}))
        graph = BatchGraph([(name, module, namespace)], [params_file])
        graph.start_rclpy()
        try:
            graph.build()
            source = graph.make_node("replay")
            got: dict[str, list] = {topic: [] for topic in outputs}
            for topic, cls in outputs.items():
                source.create_subscription(cls, topic, got[topic].append, LOCKSTEP_QOS)
            publishers: dict[str, object] = {}
            for topic, msg in messages:
                if topic not in publishers:
                    publishers[topic] = source.create_publisher(type(msg), topic, LOCKSTEP_QOS)
                publishers[topic].publish(msg)
                while graph.deliver():
                    pass
            return got
        finally:
            graph.shutdown(extra_nodes=(source,) if source is not None else ())

"""Lockstep inputs come only from the graph's own publishers (auv_common.ros.publisher_filter).

* The GID take (auv_common.ros.gid_take) names each message's publisher with the GID the endpoint
  info gives for it: two publishers in another process, each message matched to its own.
* A filter that knows only one of them takes that one's messages, ignores the other's and reports
  it once; release needs a publisher of the graph, and a graph node's name seen twice on the
  domain (an impostor) makes neither the graph's. The in-process bus applies the same rule to its
  own publishers.
* A forger on the domain publishes valid messages with the awaited stamp before the genuine ones
  (a wrench for the thrusters and an actuator state for the simulator: step 0's latched before
  release, then one of each for every step as its /clock comes, a hop ahead of the genuine ones):
  the bag holds exactly the messages of a same-seed run without it, /diagnostics plus one bringup
  event per forged publisher (node name and GID), which the summary lists. The same forger
  trusted by the graph does change the flight, so the forged messages would have counted.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.ros import gid_take, transport
from auv_common.ros.conversions import time_msg
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.publisher_filter import PublisherFilter, take_message
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns

pytestmark = pytest.mark.graph

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
SIM_TIME = 10.0
WRENCH = "/auv/control/wrench"
ACTUATOR_STATE = "/auv/actuators/state"
FORGED_FORCE = 40.0  # N surge: a genuine hover/survey wrench of the first steps is far from it
# Two publisher nodes in a process of their own (argv: topic, two node names); each publishes its own
# name, 20 times. Each test has names of its own: a killed process's nodes stay in the graph a while.
PUBLISHERS = textwrap.dedent("""
    import sys, time, rclpy
    from rclpy.node import Node
    from std_msgs.msg import String
    from auv_common.ros.qos import LOCKSTEP_QOS
    rclpy.init(args=[])
    nodes = [Node(name) for name in sys.argv[2:]]
    pubs = [n.create_publisher(String, sys.argv[1], LOCKSTEP_QOS) for n in nodes]
    for i in range(20):
        for n, p in zip(nodes, pubs):
            p.publish(String(data=f"{n.get_name()} {i}"))
    time.sleep(60)
""")


def _wait(condition, what: str, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def _unique(name: str) -> str:
    """A node name no earlier run on this domain used (a killed process's nodes stay in the graph a while)."""
    return f"{name}_{os.getpid()}"


@contextlib.contextmanager
def _probe(topic: str, names: tuple[str, str], processes: int = 1):
    procs = [subprocess.Popen([sys.executable, "-c", PUBLISHERS, topic, *map(_unique, names)])
             for _ in range(processes)]
    context = rclpy.Context()
    rclpy.init(context=context)
    node = GraphNode("allow_list_probe", context=context, start_parameter_services=False)
    try:
        yield node
    finally:
        for proc in procs:  # SIGINT: rclpy leaves the domain cleanly, so its nodes go at once
            proc.send_signal(signal.SIGINT)
        for proc in procs:
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        node.destroy_node()
        rclpy.try_shutdown(context=context)




def _take_all(sub, take, expected: int) -> list:
    got: list = []

    def enough() -> bool:
        with sub.handle:
            while (taken := take(sub)) is not None:
                got.append(taken)
        return len(got) >= expected

    _wait(enough, f"{expected} messages")
    return got


def test_the_gid_taken_with_each_message_is_its_publishers_endpoint_gid() -> None:
    with _probe("/allow_list_gid", ("alpha", "beta")) as node:
        _check_gids(node, "/allow_list_gid")


def _check_gids(node, topic: str) -> None:  # noqa: ANN001
    sub = node.create_subscription(String, topic, lambda _m: None, LOCKSTEP_QOS)
    # both endpoints AND their nodes' names: Fast DDS may announce an endpoint before the ROS discovery
    # info that names its node (the name reads _NODE_NAME_UNKNOWN_ meanwhile; the filter waits for it too)
    _wait(lambda: [i.node_name for i in node.get_publishers_info_by_topic(topic)].count("_NODE_NAME_UNKNOWN_") == 0
          and len(node.get_publishers_info_by_topic(topic)) == 2, "both publishers, named")
    infos = {bytes(i.endpoint_gid): i.node_name for i in node.get_publishers_info_by_topic(topic)}
    assert len(infos) == 2 and all(len(g) == gid_take.RMW_GID_STORAGE_SIZE for g in infos)
    taken = _take_all(sub, gid_take.take_with_gid, 40)
    assert len(taken) == 40
    for msg, gid, info in taken:
        text = msg.data
        assert infos[gid] == text.split()[0], f"{text!r} came with the GID of {infos.get(gid)}"
        assert info["publication_sequence_number"] == int(text.split()[1]) + 1  # per publisher, from 1
    assert {infos[g] for _d, g, _i in taken} == {_unique("alpha"), _unique("beta")}


def test_a_filter_takes_only_the_graphs_publisher_and_reports_the_other_once() -> None:
    with _probe("/allow_list_probe", ("gamma", "delta")) as node:
        _check_filter(node)


def _check_filter(node) -> None:  # noqa: ANN001
    reported = []
    node.publisher_filter = PublisherFilter(node, ["/" + _unique("gamma")], on_foreign=reported.append)
    sub = node.create_subscription(String, "/allow_list_probe", lambda _m: None, LOCKSTEP_QOS)
    _wait(lambda: len(node.get_publishers_info_by_topic("/allow_list_probe")) == 2, "both publishers")
    taken = _take_all(sub, take_message, 20)
    time.sleep(1.0)
    with sub.handle:
        while (more := take_message(sub)) is not None:
            taken.append(more)
    assert [m.data for m, _info in taken] == [f"{_unique('gamma')} {i}" for i in range(20)]
    assert node.publisher_filter.ignored == 20
    assert len(reported) == 1 and reported[0].node == "/" + _unique("delta")
    assert reported[0].topic == "/allow_list_probe"
    delta = next(i for i in node.get_publishers_info_by_topic("/allow_list_probe") if i.node_name == _unique("delta"))
    assert reported[0].gid == gid_take.gid_text(delta.endpoint_gid)
    # not guarded (not the lockstep QoS): an external input takes from anyone
    external = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    open_sub = node.create_subscription(String, "/allow_list_probe", lambda _m: None, external)
    assert len(_take_all(open_sub, take_message, 40)) == 40


def test_release_needs_a_publisher_of_the_graph_and_a_graph_name_seen_twice_is_nobodys() -> None:
    topic = "/allow_list_twice"
    with _probe(topic, ("epsilon", "zeta"), processes=2) as node:  # two processes, each with both nodes
        _wait(lambda: len([i for i in node.get_publishers_info_by_topic(topic)
                           if i.node_name != "_NODE_NAME_UNKNOWN_"]) == 4, "four publishers, named")
        epsilon, zeta = _unique("epsilon"), _unique("zeta")
        _wait(lambda: sorted(n for n, _ns in node.get_node_names_and_namespaces() if n in (epsilon, zeta))
              == [epsilon, epsilon, zeta, zeta], "both processes' nodes named")
        impostors = PublisherFilter(node, ["/" + epsilon])
        assert impostors.settle(topic) == "no publisher of the graph named yet"
        gids = [bytes(i.endpoint_gid) for i in node.get_publishers_info_by_topic(topic)]
        assert [impostors.judge(topic, g) for g in gids] == [False] * 4
        assert sorted(f.node for f in impostors.foreign) == ["/" + epsilon] * 2 + ["/" + zeta] * 2
    topic = "/allow_list_once"
    with _probe(topic, ("eta", "theta")) as node:
        _wait(lambda: len([i for i in node.get_publishers_info_by_topic(topic)
                           if i.node_name != "_NODE_NAME_UNKNOWN_"]) == 2, "both publishers, named")
        _wait(lambda: {(_unique("eta"), "/"), (_unique("theta"), "/")} <= set(node.get_node_names_and_namespaces()),
              "both named")
        assert PublisherFilter(node, ["/" + _unique("iota")]).settle(topic) == "no publisher of the graph named yet"
        ours = PublisherFilter(node, ["/" + _unique("eta")])
        assert ours.settle(topic) == ""
        assert not ours.foreign  # judged at release without a report: theta is reported at its first message


def test_the_bus_delivers_guarded_subscriptions_only_the_graphs_publishers() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    bus = transport.InProcessBus()
    bus.context = context
    reported = []
    bus.graph_nodes, bus.on_foreign = frozenset({"/alpha", "/sink"}), reported.append
    try:
        with transport.use(bus):
            alpha, forger, sink = (GraphNode(n, context=context) for n in ("alpha", "forger", "sink"))
        guarded, open_ = [], []
        sink.create_subscription(String, "/t", guarded.append, LOCKSTEP_QOS)
        sink.create_subscription(String, "/t", open_.append, 10)
        pubs = [n.create_publisher(String, "/t", LOCKSTEP_QOS) for n in (alpha, forger)]
        for i in range(3):
            for pub in pubs:
                pub.publish(String(data=f"{pub.node.get_name()} {i}"))
        while bus.spin_once():
            pass
        assert [m.data for m in guarded] == ["alpha 0", "alpha 1", "alpha 2"]
        assert len(open_) == 6
        assert [(r.node, r.topic) for r in reported] == [("/forger", "/t")] and bus.ignored == 3
        # a late guarded subscriber gets the latched history of the graph's publisher only
        late = []
        sink.create_subscription(String, "/t", late.append, LOCKSTEP_QOS)
        while bus.spin_once():
            pass
        assert [m.data for m in late] == ["alpha 0", "alpha 1", "alpha 2"]
        for n in (alpha, forger, sink):
            n.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


# --------------------------------------------------------------------------- the forger in a flight


class Forger:
    """A foreign node with valid messages for the awaited stamps, ahead of the genuine ones."""

    def __init__(self, latch_first: bool) -> None:
        """latch_first: step 0's messages are published at once (transient local: they reach the graph's
        nodes as they match, before release). A graph that trusted them would answer step 0 before the
        simulator runs and stall; the control run (trusted) forges only in flight."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("forger", context=self.context)
        self.wrench = self.node.create_publisher(WrenchStamped, WRENCH, LOCKSTEP_QOS)
        self.state = self.node.create_publisher(JointState, ACTUATOR_STATE, LOCKSTEP_QOS)
        self.sent = 0
        if latch_first:
            self._forge(0)
        self.node.create_subscription(Clock, "/clock", self._on_clock, LOCKSTEP_QOS)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _forge(self, t_ns: int) -> None:
        wrench = WrenchStamped()
        wrench.header.stamp = time_msg(t_ns)
        wrench.header.frame_id = "base_link"
        wrench.wrench.force.x = FORGED_FORCE
        self.wrench.publish(wrench)
        state = JointState()
        state.header.stamp = time_msg(t_ns)
        state.name = [f"T{i}" for i in range(1, 8)]  # the iBubble's seven thrusters, 20 N each
        state.effort = [20.0] * 7
        self.state.publish(state)
        self.sent += 2

    def _on_clock(self, msg: Clock) -> None:  # step k is out: its wrench and actuator state are awaited now
        self._forge(stamp_to_ns(msg.clock))

    def _spin(self) -> None:
        while not self.stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _fly(tmp: Path, name: str, engine: str, **options) -> dict:
    return GraphRun(RunOptions(name=name, seed=3, sim_time=SIM_TIME, runs_dir=tmp, progress=False, engine=engine,
                               print_events=False, **options)).execute()


def _streams(summary: dict) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(Path(summary["bag"])) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def _is_foreign_report(raw: bytes) -> bool:
    msg = TYPESTORE.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray")
    return any(s.message.startswith("foreign publisher ") for s in msg.status)


def _flown_with(forger_trusted: bool, tmp: Path, name: str) -> dict:
    forger = Forger(latch_first=not forger_trusted)
    try:
        return _fly(tmp, name, "processes", trusted_nodes=("/forger",) if forger_trusted else ())
    finally:
        forger.close()


def test_a_forged_message_with_the_awaited_stamp_before_the_genuine_one_does_not_change_the_bag(tmp_path) -> None:
    clean = _fly(tmp_path, "clean", "batch")  # the batch engine's bag is the processes graph's, byte for byte
    forged = _flown_with(False, tmp_path, "forged")
    assert clean["error"] is None and forged["error"] is None, (clean["error"], forged["error"])
    ours, theirs = _streams(clean), _streams(forged)
    assert set(ours) == set(theirs)
    for topic, messages in ours.items():
        if topic != "/diagnostics":
            assert theirs[topic] == messages, f"{topic} differs from the run without the forger"
    reports = [(t, raw) for t, raw in theirs["/diagnostics"] if _is_foreign_report(raw)]
    assert [m for m in theirs["/diagnostics"] if m not in reports] == ours["/diagnostics"]
    # one report per forged publisher, naming the node and its GID; the summary lists each once
    events = [e for e in forged["events"] if e["message"].startswith("foreign publisher ")]
    assert sorted(e["message"].split(" on ")[1].split(":")[0] for e in events) == sorted([ACTUATOR_STATE, WRENCH])
    assert all(e["node"] == "bringup" and e["message"].startswith("foreign publisher /forger (gid ") for e in events)
    assert len(reports) == 2
    assert [e for e in forged["events"] if e not in events] == clean["events"]


def test_the_same_forger_trusted_by_the_graph_changes_the_flight(tmp_path) -> None:
    """Control: the forged messages are valid and carry the awaited stamps, so without the allow-list they
    take the genuine ones' place (the thrusters obey the forged wrench, the simulator the forged state)."""
    clean = _fly(tmp_path, "clean", "batch")
    trusted = _flown_with(True, tmp_path, "trusted")
    assert trusted["error"] is None, trusted["error"]
    assert not any(e["message"].startswith("foreign publisher ") for e in trusted["events"])
    ours, theirs = _streams(clean), _streams(trusted)
    forged_wrenches = [raw for _t, raw in theirs[WRENCH]
                       if TYPESTORE.deserialize_cdr(raw, "geometry_msgs/msg/WrenchStamped").wrench.force.x
                       == FORGED_FORCE]
    assert forged_wrenches, "the trusted forger's wrench was not recorded"
    assert theirs["/auv/ground_truth/odometry"] != ours["/auv/ground_truth/odometry"]


class _Info:
    def __init__(self, gid: bytes, name: str) -> None:
        self.endpoint_gid, self.node_name, self.node_namespace = list(gid), name, "/"


class _Graph:
    """The graph queries a PublisherFilter makes, answered from a list (a node whose name comes late)."""

    def __init__(self) -> None:
        self.infos: list[_Info] = []
        self.queries = 0

    def get_publishers_info_by_topic(self, _topic: str) -> list[_Info]:
        self.queries += 1
        return list(self.infos)

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return [(i.node_name, "/") for i in self.infos]

    def get_logger(self):  # noqa: ANN201
        return rclpy.logging.get_logger("allow_list_test")


def test_a_publisher_not_named_yet_waits_in_order_and_a_foreign_one_is_dropped(monkeypatch) -> None:
    graph = _Graph()
    a, g, f = b"a" * 16, b"g" * 16, b"f" * 16
    graph.infos = [_Info(a, "_NODE_NAME_UNKNOWN_"), _Info(g, "ours"), _Info(f, "forger")]
    reported = []
    graph.publisher_filter = PublisherFilter(graph, ["/ours", "/late"], on_foreign=reported.append)
    queue = [("A1", a), ("G1", g), ("A2", a), ("F1", f), ("F2", f)]
    monkeypatch.setattr(gid_take, "take_with_gid",
                        lambda _sub, _pointer=None: (lambda m: (m[0], m[1], {}))(queue.pop(0)) if queue else None)

    class Sub:
        topic_name, raw, msg_type = "/t", True, String
        _publisher_guard, _deferred, _guard_topic, _guard_pointer = graph, [], "/t", 0

    def take() -> str | None:
        taken = take_message(Sub)
        return None if taken is None else taken[0]

    assert take() == "G1"  # A1 waits for its node's name
    assert take() is None  # A2 waits behind A1; F1 and F2 dropped, the forger reported once
    assert [r.node for r in reported] == ["/forger"] and graph.publisher_filter.ignored == 2
    assert [m for m, _g, _i in Sub._deferred] == ["A1", "A2"]
    graph.infos[0] = _Info(a, "late")  # the late node is named now: its messages come, in order
    assert [take(), take(), take()] == ["A1", "A2", None]
    before = graph.queries
    queue.extend([("G2", g), ("A3", a)])
    assert [take(), take(), take()] == ["G2", "A3", None]
    assert graph.queries == before  # judged publishers need no graph query

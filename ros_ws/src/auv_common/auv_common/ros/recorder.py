"""Records live topics to a rosbag2 MCAP bag (metadata.yaml + .mcap) without rosbag2.

Subscriptions are raw (CDR bytes as sent), written with the `rosbags` writer, which stores
schemas, the publishers' offered QoS and RIHS01 type hashes, so `ros2 bag`, Foxglove and
`rosbags` all open the result. The log time of a message is its own header stamp (sim time),
not the arrival time, so two runs with the same seed produce the same bag content. Messages
are held for a short sim-time window and written sorted by (stamp, topic, bytes): messages of
one stamp from several publishers (e.g. /diagnostics) land in the same order in every run.
Payloads are stored in canonical CDR (padding zeroed by `auv_common.cdr_canonical`, the bytes a
`rosbags` decode and re-encode gives): the DDS serializer leaves whatever was in memory in alignment
padding, which would make equal messages differ.
Only /clock wakes the recorder: every other topic is subscribed on a tap node no executor spins,
and what it queued is taken when /clock moves (and at every `poll`). An executor rebuilds its wait
set on each wake-up, so one wake-up per step instead of one per message is most of the recorder's
cost gone; nothing is lost, since each tap keeps 2000 messages and a step brings a handful. The
/clock subscription has a node of its own, which `spin_once` serves with a LeanExecutor.
A message equal to one already recorded (same topic, stamp and canonical bytes: a transient-local
re-delivery after a re-match, or an exact copy) is written once.
For viewers the bag also gets messages derived from recorded ones (auv_common.ros.visuals): /tf
(map -> base_link from the ground truth, map -> base_link_estimated from the estimate: one message
per stamp holding both, written once both came, so its content does not depend on arrival order)
and /<ns>/mission/markers from the mission path, which is also published live.
The bag is written with auv_common.ros.bag_storage (unbuffered, a chunk per second of sim time,
fsync at intervals): after a SIGKILL or a power cut `python -m auv_bringup.recover_bag` rebuilds it. A write
that fails (disk full, read-only file system) does not raise into the executor: the recorder stops
recording, abandons the file (recoverable up to its last complete chunk) and keeps the cause in
`failure` ("no space left on device (bag.mcap)") for the run loop to stop the run with.
A `tap` (set before the first add_topic) sees every connection as it is added and every message as it
is held for the bag, with the bag's own canonical bytes and log time: a live viewer served from it
(auv_bringup.foxglove) shows exactly what the bag will hold, and nothing it does reaches the bag.
"""

from __future__ import annotations

import hashlib
import heapq
import importlib
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.typesys import Stores, get_typestore

from auv_common import topics as _topics
from auv_common.cdr_canonical import canonical_cdr, compile_plan
from auv_common.ros import cdr_reader, visuals
from auv_common.ros.bag_storage import BagWriter
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lean_executor import LeanExecutor
from auv_common.ros.qos import LATCHED_QOS, take_queued
from auv_common.stamps import NS_PER_S

EXCLUDED_TOPICS = ("/rosout", "/parameter_events")
STAMPED_FIRST_FIELDS = ("std_msgs/Header", "builtin_interfaces/Time")
# A lockstep graph publishes nothing older than a few control steps behind /clock.
REORDER_WINDOW_NS = 2_000_000_000
# How far behind /clock an exact copy of a recorded message is still recognised and dropped.
DUPLICATE_HORIZON_NS = 30_000_000_000
# /tf as tf2_ros publishes it (reliable, volatile, keep last 100)
TF_QOS = Qos(history=QosHistory.KEEP_LAST, depth=100, reliability=QosReliability.RELIABLE,
             durability=QosDurability.VOLATILE, deadline=QosTime(sec=0, nsec=0), lifespan=QosTime(sec=0, nsec=0),
             liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=QosTime(sec=0, nsec=0),
             avoid_ros_namespace_conventions=False)


def message_class(type_name: str):
    """'nav_msgs/msg/Odometry' -> the rclpy message class."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def describe_os_error(exc: OSError) -> str:
    """'no space left on device (bag.mcap)': the cause, lower case, and the file's name."""
    cause = (exc.strerror or str(exc)).lower()
    return f"{cause} ({Path(exc.filename).name})" if exc.filename else cause


def _qos_time(duration) -> QosTime:
    ns = int(duration.nanoseconds)
    return QosTime(sec=ns // NS_PER_S, nsec=ns % NS_PER_S)


def to_bag_qos(profile: QoSProfile) -> Qos:
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def subscription_qos(offered: list[QoSProfile]) -> QoSProfile:
    """A QoS that matches every publisher and loses nothing they keep (what rosbag2 does)."""
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=2000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def cdr_stamp_ns(data: bytes) -> int:
    """Stamp of a CDR message whose first field is a Header or a Time (sec int32, nanosec uint32)."""
    endian = "<" if data[1] == 1 else ">"
    sec, nanosec = struct.unpack_from(endian + "iI", data, 4)
    return sec * NS_PER_S + nanosec


class RecorderTap(Protocol):
    """What a live viewer of the recording implements (auv_bringup.foxglove); called on the recorder's thread."""

    def connection(self, connection) -> None:  # noqa: ANN001 - a rosbags Connection (topic, msgtype, msgdef)
        """A topic the bag records (or derives), with its schema as the bag stores it."""

    def message(self, topic: str, t_ns: int, data: bytes) -> None:
        """A message held for the bag: its log time and canonical CDR bytes."""


@dataclass
class TopicRecord:
    topic: str
    type_name: str
    stamped: bool
    connection: object
    count: int = 0
    last_ns: int = -1
    subscription: object = field(default=None, repr=False)
    plan: tuple | None = field(default=None, repr=False)  # the canonical-CDR walk (None: decode, re-encode)
    canonical: bool = False  # its subscription delivers canonical CDR already (the in-process bus's)
    cls: type | None = field(default=None, repr=False)  # the rclpy message class


class BagRecorder:
    """Owns one bag; topics are added once their publishers (and QoS) are known."""

    def __init__(self, node: Node, bag_dir: Path, prefix_frames: bool = False, map_frame: str = "map",
                 publisher_filter=None) -> None:  # noqa: ANN001 - a PublisherFilter
        """prefix_frames: several vehicles in one bag; their /tf child frames become '<ns>/base_link'.
        map_frame: the graph's map frame id; /tf comes only from odometry stamped in it.
        publisher_filter: record only the graph's publishers' messages (auv_common.ros.publisher_filter;
        on the bus, the bus's `graph_nodes` do it)."""
        self.node = node
        self.map_frame = map_frame
        self.prefix_frames = prefix_frames
        self._derived: dict[str, object] = {}  # derived topic -> bag connection
        self._tf_children: dict[str, str] = {}  # odometry topic -> /tf child frame suffix
        # One /tf message per stamp, written once every odometry of the stamp came (order-free):
        self._tf_parts: dict[int, dict[str, object]] = {}  # stamp -> odometry topic -> transform
        self._tf_written: dict[int, None] = {}  # stamps whose /tf is out (within the duplicate horizon)
        self._marker_publishers: dict[str, object] = {}
        self.bag_dir = Path(bag_dir)
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.failure: str | None = None  # why recording stopped (a failed write), None while it works
        self.writer = BagWriter(self.bag_dir)
        try:
            self.writer.open()
        except OSError as exc:
            self.writer.abort()
            raise OSError(exc.errno, exc.strerror, exc.filename or str(self.bag_dir)) from exc
        # The taps: subscriptions nobody spins (drained on /clock); same context as the node.
        self._taps = GraphNode(f"{node.get_name()}_recorder", namespace=node.get_namespace(),
                               context=node.context, start_parameter_services=False)
        self._clock_node = GraphNode(f"{node.get_name()}_recorder_clock", namespace=node.get_namespace(),
                                     context=node.context, start_parameter_services=False)
        self.publisher_filter = publisher_filter
        self._taps.publisher_filter = self._clock_node.publisher_filter = publisher_filter
        self._executor = LeanExecutor(context=node.context)
        self._executor.add_node(self._clock_node)
        self.topics: dict[str, TopicRecord] = {}
        self.clock_ns = 0
        self.closed = False
        self._pending: list[tuple[int, str, bytes]] = []  # a heap: popped in (stamp, topic, bytes) order
        self._seen: dict[tuple[int, str, bytes], None] = {}
        self._seen_by_stamp: list[tuple[int, str, bytes]] = []  # a heap of the same keys: pruned oldest first
        self.duplicates = 0
        self.tap: RecorderTap | None = None

    def _hold(self, t_ns: int, topic: str, data: bytes) -> None:
        """A message for the bag (written at the next flush past its stamp), shown to the tap at once."""
        heapq.heappush(self._pending, (t_ns, topic, data))
        if self.tap is not None:
            self.tap.message(topic, t_ns, data)

    def add_topic(self, topic: str, type_name: str) -> None:
        if topic in self.topics or topic in EXCLUDED_TOPICS:
            return
        infos = self.node.get_publishers_info_by_topic(topic)
        if self.publisher_filter is not None:
            infos = self.publisher_filter.offered(infos)
        elif getattr(self.node, "bus", None) is not None and self.node.bus.graph_nodes is not None:
            infos = [i for i, p in zip(infos, self.node.bus.topics[topic].publishers, strict=True)
                     if self.node.bus.genuine(p)]
        offered = [info.qos_profile for info in infos]
        connection = self.writer.add_connection(
            topic,
            type_name,
            typestore=self.typestore,
            serialization_format="cdr",
            offered_qos_profiles=[to_bag_qos(p) for p in offered],
        )
        if self.tap is not None:
            self.tap.connection(connection)
        cls = message_class(type_name)
        first_type = next(iter(cls.get_fields_and_field_types().values()), "")
        record = TopicRecord(topic, type_name, first_type in STAMPED_FIRST_FIELDS, connection,
                             plan=compile_plan(self.typestore, type_name), cls=cls)
        host = self._clock_node if topic == "/clock" else self._taps
        record.subscription = host.create_subscription(
            cls, topic, lambda data, r=record: self._on_message(r, data), subscription_qos(offered), raw=True,
            guarded=True)
        record.canonical = bool(getattr(record.subscription, "canonical", False))
        self.topics[topic] = record
        self._add_derived(topic)

    def _add_derived(self, topic: str) -> None:
        """Connections for what the bag derives from `topic`: /tf from odometry, markers from the path."""
        for relative, suffix in ((_topics.GROUND_TRUTH, ""), (_topics.ESTIMATE, visuals.ESTIMATED_SUFFIX)):
            if topic.endswith("/" + relative):
                self._tf_children[topic] = suffix
                self._derived_connection(visuals.TF_TOPIC, visuals.TF_TYPE, [TF_QOS])
        if topic.endswith("/" + _topics.MISSION_PATH):
            markers = topic[: -len(_topics.MISSION_PATH)] + visuals.MARKERS
            self._derived_connection(markers, visuals.MARKERS_TYPE, [to_bag_qos(LATCHED_QOS)])
            self._marker_publishers[topic] = self.node.create_publisher(
                message_class(visuals.MARKERS_TYPE), markers, LATCHED_QOS)

    def _write_tf(self, t_ns: int) -> None:
        """Hold the /tf of one stamp (every odometry's transform that came) for the bag."""
        parts = self._tf_parts.pop(t_ns)
        self._tf_written[t_ns] = None
        self._hold(t_ns, visuals.TF_TOPIC, visuals.tf_message(self.typestore, parts.values()))

    def _derived_connection(self, topic: str, type_name: str, offered: list[Qos]) -> None:
        if topic not in self._derived:
            self._derived[topic] = self.writer.add_connection(
                topic, type_name, typestore=self.typestore, serialization_format="cdr", offered_qos_profiles=offered)
            if self.tap is not None:
                self.tap.connection(self._derived[topic])

    def _derive(self, record: TopicRecord, t_ns: int, decoded) -> None:
        """Held (like recorded messages) for the bag: the /tf or markers this recorded message gives."""
        if record.topic in self._tf_children:
            if not visuals.is_vehicle_pose(decoded, self.map_frame):
                return  # a foreign or malformed message (the nodes refuse it too) moves no frame
            child = decoded.child_frame_id + self._tf_children[record.topic]
            if self.prefix_frames:
                relative = _topics.GROUND_TRUTH if not self._tf_children[record.topic] else _topics.ESTIMATE
                child = f"{record.topic[1:-len(relative) - 1]}/{child}"
            if t_ns in self._tf_written:
                return  # this stamp's /tf is out already
            parts = self._tf_parts.setdefault(t_ns, {})
            parts.setdefault(record.topic, visuals.transform_stamped(self.typestore, decoded, child))
            if len(parts) == len(self._tf_children):
                self._write_tf(t_ns)
        elif record.topic in self._marker_publishers:
            from rclpy.serialization import serialize_message

            namespace = record.topic[1:-len(_topics.MISSION_PATH) - 1]
            markers = visuals.mission_markers(decoded, namespace)
            self._marker_publishers[record.topic].publish(markers)
            topic = record.topic[: -len(_topics.MISSION_PATH)] + visuals.MARKERS
            wire = self.typestore.deserialize_cdr(serialize_message(markers), visuals.MARKERS_TYPE)
            canonical = bytes(self.typestore.serialize_cdr(wire, visuals.MARKERS_TYPE))
            self._hold(t_ns, topic, canonical)

    def _on_message(self, record: TopicRecord, data: bytes) -> None:
        if self.closed:
            return
        self._store(record, data)
        for more in take_queued(record.subscription):
            self._store(record, more)

    def _store(self, record: TopicRecord, data: bytes) -> None:
        # A bag's log time cannot be negative; a (foreign) message stamped before 0 is logged at 0.
        t_ns = max(cdr_stamp_ns(data), 0) if record.stamped else self.clock_ns
        decoded = None
        if record.canonical:
            canonical = data
        elif record.plan is None:
            decoded = self.typestore.deserialize_cdr(data, record.type_name)
            canonical = bytes(self.typestore.serialize_cdr(decoded, record.type_name))
        else:
            canonical = canonical_cdr(record.plan, data)
        key = (t_ns, record.topic, hashlib.blake2b(canonical, digest_size=16).digest())
        if key in self._seen:
            self.duplicates += 1
            return
        self._seen[key] = None
        heapq.heappush(self._seen_by_stamp, key)
        self._hold(t_ns, record.topic, canonical)
        if record.topic in self._tf_children or record.topic in self._marker_publishers:
            self._derive(record, t_ns, decoded or cdr_reader.read(canonical, record.cls))
        record.count += 1
        record.last_ns = max(record.last_ns, t_ns)
        if record.topic == "/clock" and t_ns > self.clock_ns:
            self.clock_ns = t_ns
            self._drain_all()
            self._flush(self.clock_ns - REORDER_WINDOW_NS)

    def spin_once(self, timeout_sec: float) -> None:
        """Wait up to `timeout_sec` for /clock (the recorder's one wake-up), then take what the taps hold."""
        self._executor.spin_once(timeout_sec=timeout_sec)
        self.poll()

    def poll(self) -> None:
        """Take what the taps queued (the run loop calls this after each executor pass)."""
        if not self.closed:
            self._drain_all()

    def _drain_all(self) -> None:
        """Take what every tap has queued, before a flush.

        On a starved recorder /clock can run far ahead of another topic's backlog, and a flush would
        then write that backlog's messages after later ones (same-seed bags once differed in the order
        of /diagnostics under load for this reason). Whatever DDS delivered before this /clock sample
        is taken now, so the flush window only has to cover messages still in flight, which the
        lockstep bounds to a step or two.
        """
        for record in list(self.topics.values()):
            if record.topic != "/clock":
                for data in take_queued(record.subscription):
                    self._store(record, data)

    def _flush(self, up_to_ns: int | None = None) -> None:
        """Write held messages stamped <= up_to_ns (all if None) in deterministic order."""
        if up_to_ns is None:
            ready, self._pending = sorted(self._pending), []
        else:
            ready = []
            while self._pending and self._pending[0][0] <= up_to_ns:
                ready.append(heapq.heappop(self._pending))
        if self.failure is None:
            try:
                for t_ns, topic, data in ready:
                    connection = self._derived[topic] if topic in self._derived else self.topics[topic].connection
                    self.writer.write(connection, t_ns, data)
            except OSError as exc:
                self._fail(exc)
        if up_to_ns is not None:
            horizon = self.clock_ns - DUPLICATE_HORIZON_NS
            if self._seen and next(iter(self._seen))[0] <= horizon - REORDER_WINDOW_NS:
                # every key stamped <= horizon goes (popped from the heap, not a rebuild of the whole dict)
                seen, by_stamp = self._seen, self._seen_by_stamp
                while by_stamp and by_stamp[0][0] <= horizon:
                    del seen[heapq.heappop(by_stamp)]
                self._tf_written = {t: None for t in self._tf_written if t > horizon}
            for t_ns in [t for t in self._tf_parts if t <= horizon]:  # an odometry that never came
                self._write_tf(t_ns)

    def _fail(self, exc: OSError) -> None:
        """A write failed: record nothing more, leave the file as it is (complete chunks recoverable)."""
        self.failure = describe_os_error(exc)
        self.writer.abort()

    def matched(self) -> bool:
        """Every recorded topic's subscription sees at least one publisher."""
        return all(r.subscription.get_publisher_count() >= 1 for r in self.topics.values())

    def total(self) -> int:
        return sum(r.count for r in self.topics.values())

    def close(self) -> None:
        if self.closed:
            return
        self._drain_all()
        self.closed = True
        for record in self.topics.values():
            host = self._clock_node if record.topic == "/clock" else self._taps
            host.destroy_subscription(record.subscription)
        self._executor.shutdown()
        self._taps.destroy_node()
        self._clock_node.destroy_node()
        for t_ns in sorted(self._tf_parts):  # stamps whose other odometry never came (a node stopped first)
            self._write_tf(t_ns)
        self._flush()
        if self.failure is None:
            try:
                self.writer.close()
            except OSError as exc:
                self._fail(exc)

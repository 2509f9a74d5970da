"""The lockstep graph on a busy machine and under injected traffic.

* Several short graphs in a row with every core busy: each reaches its end time, and runs of
  the same seed give the same bag, message for message. Nothing here measures speed.
* Extra, duplicate and NaN messages published by another node on every lockstep input during a
  run: the bag holds exactly the clean run's messages plus the injected ones, and /diagnostics
  differs only by the rejection counts and events. The injector is one the graph trusts
  (`trusted_nodes`): a foreign node's messages never reach the stamp rules at all
  (tests/test_publisher_allow_list.py), which are the second line behind the allow-list.
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.executors import SingleThreadedExecutor
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns

pytestmark = pytest.mark.graph

SIM_TIME = 15.0
STEP_NS = 100_000_000
END_NS = round(SIM_TIME * 1e9)
INJECTED = "injected"
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _nan_pose() -> PoseStamped:
    pose = PoseStamped()
    pose.pose.position.x = math.nan
    return pose


# The lockstep inputs a node consumes, with a way to make each message non-finite.
INPUTS = {
    "/auv/imu/data": (Imu, lambda m: setattr(m.angular_velocity, "x", math.nan)),
    "/auv/dvl/twist": (TwistWithCovarianceStamped, lambda m: setattr(m.twist.twist.linear, "x", math.nan)),
    "/auv/pressure": (FluidPressure, lambda m: setattr(m, "fluid_pressure", math.nan)),
    "/auv/usbl/pose": (PoseWithCovarianceStamped, lambda m: setattr(m.pose.pose.position, "x", math.nan)),
    "/auv/sim/step": (DiagnosticArray, None),
    "/auv/odometry/filtered": (Odometry, lambda m: setattr(m.pose.pose.position, "y", math.nan)),
    "/auv/guidance/reference": (Odometry, lambda m: setattr(m.pose.pose.position, "y", math.nan)),
    "/auv/guidance/leg": (PathMsg, lambda m: m.poses.extend([_nan_pose(), PoseStamped()])),
    "/auv/control/wrench": (WrenchStamped, lambda m: setattr(m.wrench.force, "x", math.nan)),
    "/auv/actuators/state": (JointState, lambda m: setattr(m, "effort", [math.nan] * 7)),
}


def _run(tmp: Path, name: str, seed: int, trusted_nodes: tuple[str, ...] = ()) -> dict:
    options = RunOptions(name=name, seed=seed, sim_time=SIM_TIME, runs_dir=tmp, progress=False,
                         extra_parameters={n: {"lockstep.invalid_grace": 5.0} for n in
                                           ("simulator", "thrusters", "estimator", "planner", "controller")},
                         trusted_nodes=trusted_nodes)
    return GraphRun(options).execute()


def _bag(summary: dict) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(Path(summary["bag"])) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


@contextlib.contextmanager
def _busy_cores():
    """One busy loop per core while the block runs; ended by PID afterwards."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_loaded_short_graphs_reach_their_end_and_same_seed_bags_are_identical(tmp_path) -> None:
    seeds = [1, 1, 2, 1, 2]
    with _busy_cores():
        summaries = [_run(tmp_path, f"loaded{i}_seed{seed}", seed) for i, seed in enumerate(seeds)]
    for s in summaries:
        assert s["error"] is None, s["error"]
        assert s["sim_time"] == pytest.approx(SIM_TIME)
        assert s["message_counts"]["/auv/actuators/state"] == round(SIM_TIME * 10) + 1
        assert not s["crashed_nodes"]
    bags = [_bag(s) for s in summaries]
    for i, seed in enumerate(seeds):
        first = seeds.index(seed)
        assert bags[i] == bags[first], f"run {i} (seed {seed}) differs from run {first}"
    assert bags[seeds.index(2)]["/auv/imu/data"] != bags[0]["/auv/imu/data"]  # the seed does matter


class Injector:
    """A node the graph trusts (not one of its own): for every step it sees on /clock, on every
    lockstep input, a NaN message with the awaited stamp, a valid-looking one off the step grid
    and a stale one (both marked `frame_id: injected`), and an exact copy of the last genuine message."""

    def __init__(self) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("injector", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pubs = {t: self.node.create_publisher(cls, t, LOCKSTEP_QOS) for t, (cls, _) in INPUTS.items()}
        self.last: dict[str, object] = {}
        self.sent = 0
        for topic, (cls, _) in INPUTS.items():
            self.node.create_subscription(cls, topic, lambda m, t=topic: self.last.__setitem__(t, m), LOCKSTEP_QOS)
        self.node.create_subscription(Clock, "/clock", self._on_clock, LOCKSTEP_QOS)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self.stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def _message(self, topic: str, t_ns: int, marked: bool):
        cls, make_nan = INPUTS[topic]
        msg = cls()
        msg.header.stamp = time_msg(t_ns)
        if topic == "/auv/sim/step":
            msg.status = [DiagnosticStatus(name="sim_step", values=[KeyValue(key="imu", value="1 x")])]
        elif topic == "/auv/actuators/state":
            msg.name = [f"T{i}" for i in range(1, 8)]
            msg.effort = [1.0] * 7
        if marked:
            msg.header.frame_id = INJECTED
        elif make_nan is not None:
            make_nan(msg)
        else:
            msg.header.frame_id = INJECTED  # a malformed manifest: nothing in it can be NaN
        return msg

    def _on_clock(self, msg: Clock) -> None:
        t_ns = stamp_to_ns(msg.clock)
        if t_ns == 0 or t_ns >= END_NS or (t_ns // STEP_NS) % 2:
            return
        for topic, pub in self.pubs.items():
            pub.publish(self._message(topic, t_ns, marked=False))  # NaN (or malformed) for the awaited step
            pub.publish(self._message(topic, t_ns + STEP_NS // 2, marked=True))  # off the step grid
            pub.publish(self._message(topic, t_ns - 10 * STEP_NS, marked=True))  # stale
            if topic in self.last:
                pub.publish(copy.deepcopy(self.last[topic]))  # exact duplicate of a genuine message
            self.sent += 4

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _decoded(topic: str, raw: bytes):
    return TYPESTORE.deserialize_cdr(raw, TYPESTORE_TYPES[topic])


TYPESTORE_TYPES = {
    "/auv/imu/data": "sensor_msgs/msg/Imu",
    "/auv/dvl/twist": "geometry_msgs/msg/TwistWithCovarianceStamped",
    "/auv/pressure": "sensor_msgs/msg/FluidPressure",
    "/auv/usbl/pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "/auv/sim/step": "diagnostic_msgs/msg/DiagnosticArray",
    "/auv/odometry/filtered": "nav_msgs/msg/Odometry",
    "/auv/guidance/reference": "nav_msgs/msg/Odometry",
    "/auv/guidance/leg": "nav_msgs/msg/Path",
    "/auv/control/wrench": "geometry_msgs/msg/WrenchStamped",
    "/auv/actuators/state": "sensor_msgs/msg/JointState",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def _has_nan(value) -> bool:
    if isinstance(value, float):
        return math.isnan(value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "f" and bool(np.isnan(value).any())
    if isinstance(value, list | tuple):
        return any(_has_nan(v) for v in value)
    fields = getattr(value, "__dataclass_fields__", None)
    return bool(fields) and any(_has_nan(getattr(value, f)) for f in fields)


def _is_injected(topic: str, raw: bytes) -> bool:
    msg = _decoded(topic, raw)
    return msg.header.frame_id == INJECTED or _has_nan(msg)


def _diagnostics_without_rejections(raw: bytes) -> tuple:
    msg = _decoded("/diagnostics", raw)
    kept = tuple(
        (s.name, s.level, s.message, tuple((kv.key, kv.value) for kv in s.values if not kv.key.startswith("rejected.")))
        for s in msg.status if not s.name.endswith(": input rejected")
    )
    return (msg.header.stamp.sec, msg.header.stamp.nanosec, kept)


def test_injected_extra_duplicate_and_nan_messages_change_nothing_but_rejection_counts(tmp_path) -> None:
    clean = _bag(_run(tmp_path, "clean", 1))
    injector = Injector()
    try:
        summary = _run(tmp_path, "injected", 1, trusted_nodes=("/injector",))
    finally:
        injector.close()
    assert summary["error"] is None, summary["error"]
    assert injector.sent > 1000
    dirty = _bag(summary)
    for topic, messages in clean.items():
        if topic == "/diagnostics":
            continue
        if topic in INPUTS:
            # An exact copy is indistinguishable from its original: count it once (the recorder
            # drops such copies within its duplicate horizon, a late one may still be logged).
            genuine = list(dict.fromkeys((t, raw) for t, raw in dirty[topic] if not _is_injected(topic, raw)))
            assert len(genuine) < len(dirty[topic]), f"nothing injected on {topic} reached the bag"
        else:
            genuine = dirty[topic]
        assert genuine == messages, f"{topic} differs from the clean run"
    clean_diag = [_diagnostics_without_rejections(raw) for _t, raw in clean["/diagnostics"]]
    dirty_diag = [_diagnostics_without_rejections(raw) for _t, raw in dirty["/diagnostics"]]
    remaining = list(dirty_diag)
    for entry in clean_diag:
        assert entry in remaining, f"clean diagnostics entry missing or changed: {entry}"
        remaining.remove(entry)
    # What is left was published only because of rejections: no grace expired, nothing was held.
    assert all("goes on without" not in str(entry) for entry in dirty_diag)
    rejected: dict[str, int] = {}
    for _t, raw in dirty["/diagnostics"]:
        for s in _decoded("/diagnostics", raw).status:
            for kv in s.values:
                if kv.key.startswith("rejected."):
                    rejected[kv.key] = max(rejected.get(kv.key, 0), int(kv.value))
    for topic in INPUTS:
        assert rejected.get(f"rejected.{topic}", 0) > 0, f"no rejection counted for {topic}: {rejected}"


def test_a_stall_names_who_waits_for_what_and_the_bag_stays_readable(tmp_path) -> None:
    """Freeze the controller mid-run: bringup ends the run (exit status 1 via ok: false), says which
    node waits for which topic and stamp, records that on /diagnostics and keeps the bag readable."""
    import signal
    import time

    run = GraphRun(RunOptions(name="stall", sim_time=60.0, runs_dir=tmp_path, progress=False, stall_timeout=4.0))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.sim_time_ns < 2_000_000_000:
        thread.join(timeout=0.1)
    controller = run.children["controller"]
    controller.send_signal(signal.SIGSTOP)
    try:
        thread.join(timeout=120)
    finally:
        with contextlib.suppress(ProcessLookupError):
            controller.send_signal(signal.SIGCONT)
    assert not thread.is_alive()
    assert summary["ok"] is False
    assert "stalled" in summary["error"]
    waits = summary["stall"]
    assert "/auv/control/wrench" in waits["thrusters"], waits
    assert "/auv/actuators/state" in waits["simulator"], waits
    assert waits["controller"] == "no answer"
    stalled_at = float(summary["error"].split("at sim time ")[1].split(" s")[0])
    assert 2.0 <= stalled_at < 60.0
    found = []
    with Reader(run.bag_dir) as reader:
        diag = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, _t, raw in reader.messages(connections=diag):
            for s in TYPESTORE.deserialize_cdr(raw, conn.msgtype).status:
                if s.name == "bringup":
                    found.append({kv.key: kv.value for kv in s.values})
    assert found and "/auv/control/wrench" in found[0]["thrusters"]

"""Watching and steering a running graph from a Foxglove client (foxglove.websocket.v1), no ROS install.

A real protocol client (tests/foxglove_client.py) connects to `--foxglove` on the processes engine
(DDS) and on the batch engine (in-process bus): odometry arrives as decodable CDR at the control rate,
stamped with its log time; the planner's pause/resume and the estimator's reset are services; a gain
change and a law swap go through the controller's own checks and are events on /diagnostics, seen
live and in the bag; a bad value is refused with the node's reason and the value stays; a replacement
mission published by the client goes through the planner's validation (a wrong frame is refused). The
channels the shipped Foxglove layout uses are all served, with the bag's types.
"""

from __future__ import annotations

import json
import signal
import threading
import time
from pathlib import Path

import pytest
from foxglove_client import FoxgloveClient
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

TYPES = get_typestore(Stores.ROS2_JAZZY)
LAYOUT = Path(__file__).resolve().parents[1] / "ros_ws/src/auv_common/config/foxglove/auv_layout.json"
CONTROL_RATE = 10.0  # Hz, bringup's default: the estimate's rate
KP = "/auv/controller.pid.surge.kp"
LAW = "/auv/controller.controller"


def _trigger(client: FoxgloveClient, service: str) -> tuple[bool, str]:
    """Call a std_srvs/Trigger service; the response decoded from the schema the server advertised."""
    from mcap_ros2._dynamic import generate_dynamic
    from rclpy.serialization import serialize_message
    from std_srvs.srv import Trigger

    ok, payload = client.call_service(service, serialize_message(Trigger.Request()))
    assert ok, payload
    advertised = client.services[service]
    assert advertised["type"] == "std_srvs/srv/Trigger" and advertised["response"]["encoding"] == "cdr"
    name = advertised["response"]["schemaName"]
    response = generate_dynamic(name, advertised["response"]["schema"])[name](payload)
    return response.success, response.message


def _path_cdr(frame: str, points: list[tuple[float, float, float]]) -> bytes:
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg
    from rclpy.serialization import serialize_message

    msg = PathMsg()
    msg.header.frame_id = frame
    for x, y, z in points:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return serialize_message(msg)


def _diagnostic_messages(client: FoxgloveClient, sub: int) -> list[str]:
    out = []
    for _t, payload in client.received(sub):
        array = TYPES.deserialize_cdr(payload, "diagnostic_msgs/msg/DiagnosticArray")
        out += [f"{s.name}: {s.message}" for s in array.status]
    return out


def _layout_topics() -> set[str]:
    layout = json.loads(LAYOUT.read_text())
    topics = set()
    for panel in layout["configById"].values():
        topics |= set(panel.get("topics", {}))
        topics |= {p["value"].split(".")[0] for p in panel.get("paths", [])}
    return topics


@pytest.mark.parametrize("engine", ["batch", "processes"])
def test_a_client_watches_odometry_and_steers_the_graph(tmp_path, engine):
    run = GraphRun(RunOptions(name=f"steer_{engine}", runs_dir=tmp_path, progress=False, engine=engine,
                              sim_time=3600.0, foxglove="127.0.0.1:0"))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    try:
        deadline = time.monotonic() + 300
        while run.live is None and thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.01)
        client = FoxgloveClient(run.live.server.url)
        assert client.ws.subprotocol == "foxglove.websocket.v1"
        assert set(client.server_info["capabilities"]) >= {"time", "parameters", "parametersSubscribe", "services",
                                                           "clientPublish"}
        odometry = client.subscribe("/auv/odometry/filtered")
        diagnostics = client.subscribe("/diagnostics")
        client.wait(lambda: len(client.received(odometry)) >= 30, what="30 estimates")
        layout_channels = {c["topic"]: c["schemaName"] for c in client.channels.values()}

        paused = _trigger(client, "/auv/planner/pause")  # the mission holds: it cannot end under the test
        client.subscribe_parameters([LAW, KP])
        before = client.get_parameters([LAW, KP])
        gain = client.set_parameters({KP: 3.0})
        law = client.set_parameters({LAW: "roc"})
        statuses_before_bad = len(client.statuses)
        bad_gain = client.set_parameters({KP: -1.0})
        bad_law = client.set_parameters({LAW: "bogus"})
        refusals = [s["message"] for s in client.statuses[statuses_before_bad:]]
        reset = _trigger(client, "/auv/estimator/reset")
        replace = client.advertise("/auv/mission/replace", "nav_msgs/msg/Path")
        client.publish(replace, _path_cdr("odom", [(0.0, 5.0, -2.0), (5.0, 5.0, -2.0)]))
        resumed = _trigger(client, "/auv/planner/resume")
        wanted = ["parameter pid.surge.kp = 3.0 accepted", "parameter controller = 'roc' accepted",
                  "control law changed from 'pid' to 'roc'", "mission replacement refused", "filter reset at"]
        client.wait(lambda: all(any(w in m for m in _diagnostic_messages(client, diagnostics)) for w in wanted),
                    what=f"{wanted} on /diagnostics")
        everything = client.get_parameters([])
        client.close()
    finally:
        run.request_stop(signal.SIGINT)
        thread.join(timeout=300)
    assert summary["error"] == "stopped by SIGINT", summary["error"]
    assert not summary["crashed_nodes"]

    # odometry: decodable CDR, log time = header stamp, one per control step (sim rate), in order
    stamps = []
    for log_time, payload in client.received(odometry):
        msg = TYPES.deserialize_cdr(payload, "nav_msgs/msg/Odometry")
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        assert stamp == log_time and msg.header.frame_id == "map" and msg.child_frame_id == "base_link"
        stamps.append(stamp)
    assert {b - a for a, b in zip(stamps, stamps[1:], strict=False)} == {round(1e9 / CONTROL_RATE)}

    assert paused == (True, "pause queued for the next step")
    assert resumed == (True, "resume queued for the next step")
    assert reset == (True, "filter reset at the next step")
    assert before == {LAW: "pid", KP: 100.0}
    assert gain == {KP: 3.0} and law == {LAW: "roc"}
    assert bad_gain == {KP: 3.0} and bad_law == {LAW: "roc"}  # refused: the node's value stays
    assert any("pid.surge.kp = -1.0 refused" in r and "out of range" in r for r in refusals), refusals
    assert any("controller = 'bogus' refused" in r and "one of" in r for r in refusals), refusals
    # parameter updates reached the subscribed client (the nodes' /parameter_events)
    updates = [p for m in client.parameter_values if "id" not in m for p in m["parameters"]]
    assert {"name": LAW, "value": "roc"} in updates and {"name": KP, "value": 3.0, "type": "float64"} in updates
    assert everything[LAW] == "roc" and everything["/auv/simulator.seed"] == 1 and len(everything) > 100

    # what the client saw on /diagnostics is in the bag: the node's own audit trail of each change
    live = _diagnostic_messages(client, diagnostics)
    with Reader(run.bag_dir) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        in_bag = [f"{s.name}: {s.message}" for c, _t, raw in reader.messages(connections=conns)
                  for s in TYPES.deserialize_cdr(raw, c.msgtype).status]
    assert set(live) <= set(in_bag)
    assert any(m.startswith("controller: input rejected") and "parameter pid.surge.kp: " in m and "range" in m
               for m in in_bag)
    assert any("mission replacement refused" in m and "header.frame_id" in m for m in live)

    # the shipped layout's topics are all served, with the bag's types
    with Reader(run.bag_dir) as reader:
        bag_types = {c.topic: c.msgtype for c in reader.connections}
    for topic in _layout_topics():
        assert layout_channels.get(topic) == bag_types[topic], topic

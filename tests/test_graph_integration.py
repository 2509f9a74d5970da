"""The whole five-node graph, flown for a fixed sim time on the default mission, recorded.

These are the foundation's acceptance figures: mission completed, cross-track RMS on straight
legs <= 0.3 m, estimator horizontal RMS <= 0.5 m and depth RMS <= 0.1 m against the ground
truth, a bag every reader opens, and bit-identical bags for the same seed.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader

from auv_bringup.graph import CONTRACT_TOPICS, GraphRun, RunOptions

pytestmark = pytest.mark.graph

SIM_TIME = 160.0


def _run(tmp: Path, name: str, seed: int, engine: str = "batch") -> dict:
    options = RunOptions(name=name, seed=seed, sim_time=SIM_TIME, runs_dir=tmp, progress=False, engine=engine)
    return GraphRun(options).execute()


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, dict]:
    tmp = tmp_path_factory.mktemp("runs")
    return {
        "a": _run(tmp, "seed1_a", 1, engine="processes"),  # the multi-process graph over DDS
        "b": _run(tmp, "seed1_b", 1),  # the same seed on the batch engine: the same bag
        "c": _run(tmp, "seed2", 2),
    }


def _topic_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(bag) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def test_mission_completes_with_the_published_accuracy(runs):
    s = runs["a"]
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed"
    assert s["ok"] is True
    assert s["sim_time"] == pytest.approx(SIM_TIME)
    assert s["cross_track_rms_straight"] <= 0.3
    assert s["estimator_horizontal_rms"] <= 0.5
    assert s["estimator_depth_rms"] <= 0.1
    assert not s["crashed_nodes"]


def test_bag_opens_with_rosbags_and_mcap_and_holds_every_contract_topic(runs):
    bag = Path(runs["a"]["bag"])
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    recorded = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    for topic in CONTRACT_TOPICS:
        assert topic in recorded, f"{topic} missing from the bag"
        assert recorded[topic]["message_count"] > 0, f"{topic} recorded no message"
        assert recorded[topic]["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
        assert recorded[topic]["topic_metadata"]["offered_qos_profiles"]
    # 10 Hz lockstep for 160 s: steps 0..1600 on every per-step topic.
    assert recorded["/auv/odometry/filtered"]["message_count"] == 1601
    assert recorded["/auv/actuators/state"]["message_count"] == 1601

    (mcap_file,) = bag.glob("*.mcap")
    seen: set[str] = set()
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            seen.add(channel.topic)
            assert decoded is not None
    assert set(CONTRACT_TOPICS) <= seen


def test_same_seed_gives_identical_bags(runs):
    a = _topic_messages(Path(runs["a"]["bag"]))
    b = _topic_messages(Path(runs["b"]["bag"]))
    assert set(a) == set(b)
    for topic in a:
        assert len(a[topic]) == len(b[topic]), topic
        assert a[topic] == b[topic], f"{topic} differs between two runs of the same seed"


def test_different_seed_gives_different_noise(runs):
    a = _topic_messages(Path(runs["a"]["bag"]))
    c = _topic_messages(Path(runs["c"]["bag"]))
    for topic in ("/auv/imu/data", "/auv/dvl/twist", "/auv/pressure", "/auv/usbl/pose"):
        assert [t for t, _ in a[topic]] == [t for t, _ in c[topic]], f"{topic} schedule must not depend on the seed"
        assert a[topic] != c[topic], f"{topic} noise did not change with the seed"
    assert runs["c"]["mission_status"] == "completed"


def test_recorded_bag_rerun_through_the_estimator_node_reproduces_the_live_estimate(runs):
    """The estimator node, alone on a bus and fed the multi-process run's recorded inputs, publishes the
    live estimate to the byte; with other EKF parameters the same data gives another estimate."""
    from rclpy.serialization import serialize_message
    from rosbags.typesys import Stores, get_typestore

    from auv_bringup.reestimate import estimator_parameters, reestimate
    from auv_common.bag import positions_ned, read_messages
    from auv_common.cdr_canonical import canonical_cdr, compile_plan

    bag = Path(runs["a"]["bag"])
    namespace, values = estimator_parameters(bag.parent)
    again = reestimate(bag, namespace, values)
    live = {t: raw for t, raw in _topic_messages(bag)["/auv/odometry/filtered"]}
    assert len(again) == len(live) == 1601
    plan = compile_plan(get_typestore(Stores.ROS2_JAZZY), "nav_msgs/msg/Odometry")  # the recorder's canonical bytes
    for t, msg in again.items():
        assert canonical_cdr(plan, serialize_message(msg)) == live[t], f"re-estimate differs at t={t / 1e9} s"
    other = reestimate(bag, namespace, {**values, "ekf.gate_sigma": 3.0, "ekf.use_imu_acceleration": True})
    live_positions = positions_ned(read_messages(bag, ["/auv/odometry/filtered"])["/auv/odometry/filtered"])
    other_positions = positions_ned(other.values())
    assert any((other_positions[t] != live_positions[t]).any() for t in live_positions)


def test_replay_publishes_the_recorded_messages_byte_for_byte(runs):
    import subprocess
    import sys
    import time

    import rclpy
    from geometry_msgs.msg import PoseWithCovarianceStamped

    from auv_bringup.graph import ros_environment
    from auv_common.ros.qos import LOCKSTEP_QOS

    bag = Path(runs["a"]["bag"])
    recorded = [raw for _t, raw in _topic_messages(bag)["/auv/usbl/pose"]]
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("replay_probe", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    received: list[bytes] = []
    node.create_subscription(PoseWithCovarianceStamped, "/auv/usbl/pose", received.append, LOCKSTEP_QOS, raw=True)
    cmd = [sys.executable, "-m", "auv_bringup.replay", str(bag), "--topics", "/auv/usbl/pose", "--rate", "0"]
    proc = subprocess.Popen(cmd, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(received) < len(recorded):
            executor.spin_once(timeout_sec=0.05)
        assert proc.wait(timeout=30) == 0, proc.stdout.read().decode()
    finally:
        if proc.poll() is None:
            proc.kill()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert [bytes(r) for r in received] == recorded


def test_scenario_with_a_gauss_markov_cross_current_still_meets_the_tracking_figures(tmp_path):
    from auv_bringup.graph import scenario_defaults

    base = scenario_defaults("ibubble_current")
    options = RunOptions(name="current", runs_dir=tmp_path, progress=False, engine="batch", scenario=base["scenario"],
                         vehicle=base["vehicle"], mission=base["mission"], sim_time=base["sim_time"],
                         seed=base["seed"], initial_pose=base["initial_pose"])
    s = GraphRun(options).execute()
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed"
    assert s["cross_track_rms_straight"] <= 0.3
    assert s["estimator_horizontal_rms"] <= 0.5
    # The current really acted: holding the track across 0.15 m/s of current takes a sustained
    # sideways force (sway drag 591 v^2 + 10 v ~ 15 N at 0.15 m/s), which still water does not need.
    from rosbags.typesys import Stores, get_typestore

    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(Path(s["bag"])) as reader:
        conns = [c for c in reader.connections if c.topic == "/auv/control/wrench_achieved"]
        sway = [abs(typestore.deserialize_cdr(raw, c.msgtype).wrench.force.y) for c, _t, raw in reader.messages(conns)]
    assert sum(sway) / len(sway) > 5.0

"""Node-level behaviour over real ROS 2: parameter validation, NaN rejection, bad files, crashes."""

from __future__ import annotations

import math
import os
import signal
import threading
import time

import pytest
from conftest import REPO, bringup_refusal, node_name, spin_until, start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS

pytestmark = pytest.mark.graph

# A parameter service is discovered as soon as rclpy creates it, before the node has finished
# construction and started spinning; on a loaded machine the first reply can take tens of seconds.
# A deadline, not a speed figure: the wait ends as soon as the reply comes.
REPLY_DEADLINE = 120.0


@pytest.fixture
def ros_node(ros_probe):
    return ros_probe.node, ros_probe.executor


def test_controller_parameter_refuses_unknown_law_with_the_known_ones(ros_node):
    node, executor = ros_node
    proc = start_node("auv_control.controller_node", "controller")
    try:
        client = AsyncParameterClient(node, node_name("controller"))
        assert spin_until(executor, lambda: client.services_are_ready(), timeout=REPLY_DEADLINE)
        future = client.set_parameters([Parameter("controller", Parameter.Type.STRING, "no_such_law")])
        assert spin_until(executor, future.done, timeout=REPLY_DEADLINE)
        result = future.result().results[0]
        assert not result.successful
        assert "no_such_law" in result.reason and "pid" in result.reason
        future = client.set_parameters([Parameter("controller", Parameter.Type.STRING, "pid")])
        assert spin_until(executor, future.done, timeout=REPLY_DEADLINE)
        assert future.result().results[0].successful
    finally:
        stop_node(proc)


def test_thruster_node_rejects_nan_wrench_and_holds_last_good_value(ros_node):
    node, executor = ros_node
    proc = start_node("auv_control.thruster_node", "thrusters", "-p", "lockstep.invalid_grace:=0.2")
    commands: list[JointState] = []
    warnings: list[str] = []

    def on_diagnostics(msg: DiagnosticArray) -> None:
        warnings.extend(s.message for s in msg.status if "non-finite" in s.message)

    try:
        node.create_subscription(JointState, "/auv/actuators/command", commands.append, LOCKSTEP_QOS)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, LOCKSTEP_QOS)
        pub = node.create_publisher(WrenchStamped, "/auv/control/wrench", LOCKSTEP_QOS)
        assert spin_until(executor, lambda: pub.get_subscription_count() >= 1)
        assert spin_until(executor, lambda: node.count_publishers("/auv/actuators/command") >= 1)
        good = WrenchStamped()
        good.header.stamp = time_msg(0)
        good.wrench.force.x = 20.0
        pub.publish(good)
        assert spin_until(executor, lambda: len(commands) >= 1)
        bad = WrenchStamped()
        bad.header.stamp = time_msg(100_000_000)
        bad.wrench.force.x = math.nan
        bad.wrench.torque.z = math.inf
        pub.publish(bad)
        assert spin_until(executor, lambda: len(commands) >= 2 and warnings)
        first, second = commands[0], commands[1]
        assert all(math.isfinite(v) for v in second.effort)
        assert list(second.effort) == pytest.approx(list(first.effort))
        assert sum(first.effort[:4]) > 0.0  # forward surge demand drives the horizontal thrusters
        assert any("non-finite" in w for w in warnings)
    finally:
        stop_node(proc)


def test_malformed_mission_stops_startup_naming_file_and_field(tmp_path):
    mission = tmp_path / "bad_mission.yaml"
    mission.write_text(
        "name: bad\nframe: map\nacceptance_radius: 1.0\nlookahead: 3.0\nwaypoints:\n"
        "  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.5}\n"
        "  - {x: 5.0, y: 0.0, depth: -1.0, speed: 0.5}\n"
    )
    line = bringup_refusal(tmp_path / "runs", "--mission", str(mission))  # in-process: bringup's checks
    assert "bad_mission.yaml" in line and "waypoints[1].depth" in line


def test_malformed_vehicle_stops_startup_naming_file_and_field(tmp_path):
    source = (REPO / "ros_ws/src/auv_common/config/vehicles/ibubble.yaml").read_text()
    vehicle = tmp_path / "heavy.yaml"
    vehicle.write_text(source.replace("mass: 24.0", "mass: -3.0", 1))
    assert "mass: -3.0" in vehicle.read_text()
    line = bringup_refusal(tmp_path / "runs", "--vehicle", str(vehicle))  # in-process: bringup's checks
    assert "heavy.yaml" in line and "mass" in line


def test_crashed_node_stops_the_run_and_the_bag_stays_readable(tmp_path):
    run = GraphRun(RunOptions(name="crash", sim_time=200.0, runs_dir=tmp_path, progress=False))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and run.sim_time_ns < 3_000_000_000:  # a few sim seconds of flight
        thread.join(timeout=0.1)
    assert run.sim_time_ns >= 3_000_000_000, "the graph never flew"
    run.children["controller"].send_signal(signal.SIGKILL)
    thread.join(timeout=120)
    assert not thread.is_alive()
    assert summary["ok"] is False
    assert "controller" in summary["crashed_nodes"]
    assert "controller" in (summary["error"] or "")
    with Reader(run.bag_dir) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts["/auv/ground_truth/odometry"] > 10
        last = max(t for _c, t, _raw in reader.messages())
    assert 0 < last < 200e9


def test_node_killed_before_the_first_step_still_gets_a_summary(tmp_path):
    """The estimator dies while the graph starts: the run ends with a summary that names it alone as
    crashed (the others, stopped mid-start-up by bringup, are not), and nothing flew."""
    run = GraphRun(RunOptions(name="early", sim_time=200.0, runs_dir=tmp_path, progress=False))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and "estimator" not in run.children:
        thread.join(timeout=0.01)
    run.children["estimator"].send_signal(signal.SIGKILL)
    thread.join(timeout=120)
    assert not thread.is_alive()
    assert summary["ok"] is False
    assert summary["crashed_nodes"] == {"estimator": -signal.SIGKILL}
    assert "estimator" in (summary["error"] or "")
    if run.bag_dir.exists():  # the recorder starts once the graph is up: a bag, if any, holds no flight
        with Reader(run.bag_dir) as reader:
            assert all(c.topic != "/auv/odometry/filtered" or c.msgcount == 0 for c in reader.connections)


def test_second_graph_on_the_same_domain_is_refused_before_it_flies(tmp_path, ros_probe):
    """A node already holding one of the graph's names (what another bringup on this ROS_DOMAIN_ID
    leaves there) stops the run at start-up with an error that says so; nothing is flown or recorded."""
    import rclpy

    squatter = rclpy.create_node("simulator", namespace="/auv", context=ros_probe.context)
    try:
        run = GraphRun(RunOptions(name="second", sim_time=5.0, runs_dir=tmp_path, progress=False))
        summary = run.execute()
    finally:
        squatter.destroy_node()
    assert summary["ok"] is False
    assert summary["error"].startswith(f"another graph runs on ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']} ")
    assert "/auv/simulator is already there" in summary["error"]
    assert summary["crashed_nodes"] == {}
    assert not run.bag_dir.exists()


def _diagnostic_messages(node, sink: list[str]) -> None:
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: sink.extend(s.message for s in m.status),
                             LOCKSTEP_QOS)


def test_controller_rejects_nan_odometry_and_keeps_a_finite_wrench(ros_node):
    from nav_msgs.msg import Odometry, Path

    node, executor = ros_node
    proc = start_node("auv_control.controller_node", "controller", "-p", "lockstep.invalid_grace:=0.2")
    wrenches: list[WrenchStamped] = []
    messages: list[str] = []
    try:
        node.create_subscription(WrenchStamped, "/auv/control/wrench", wrenches.append, LOCKSTEP_QOS)
        _diagnostic_messages(node, messages)
        odom_pub = node.create_publisher(Odometry, "/auv/odometry/filtered", LOCKSTEP_QOS)
        ref_pub = node.create_publisher(Odometry, "/auv/guidance/reference", LOCKSTEP_QOS)
        leg_pub = node.create_publisher(Path, "/auv/guidance/leg", LOCKSTEP_QOS)
        assert spin_until(executor, lambda: min(p.get_subscription_count() for p in (odom_pub, ref_pub, leg_pub)) >= 1)
        assert spin_until(executor, lambda: node.count_publishers("/auv/control/wrench") >= 1)
        for k, bad in enumerate((False, True, True)):
            odom, ref = Odometry(), Odometry()
            odom.header.stamp = ref.header.stamp = time_msg(k * 100_000_000)
            odom.pose.pose.orientation.w = ref.pose.pose.orientation.w = 1.0
            ref.pose.pose.position.x = 2.0  # 2 m east of the vehicle: a surge/sway demand
            if bad:
                odom.pose.pose.position.y = math.nan
            leg = Path()  # no leg: the pid law steers on the reference alone
            leg.header.stamp = odom.header.stamp
            odom_pub.publish(odom)
            ref_pub.publish(ref)
            leg_pub.publish(leg)
            assert spin_until(executor, lambda n=k + 1: len(wrenches) >= n)
        assert spin_until(executor, lambda: any("non-finite" in m for m in messages))
        for w in wrenches:
            values = [w.wrench.force.x, w.wrench.force.y, w.wrench.force.z,
                      w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z]
            assert all(math.isfinite(v) for v in values)
        assert [w.header.stamp.nanosec for w in wrenches] == [0, 100_000_000, 200_000_000]
    finally:
        stop_node(proc)


def test_estimator_rejects_nan_sensor_message_and_still_publishes_a_finite_estimate(ros_node):
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import FluidPressure

    node, executor = ros_node
    proc = start_node("auv_estimation.estimator_node", "estimator", "-p", "lockstep.invalid_grace:=0.2")
    estimates: list[Odometry] = []
    messages: list[str] = []
    try:
        node.create_subscription(Odometry, "/auv/odometry/filtered", estimates.append, LOCKSTEP_QOS)
        _diagnostic_messages(node, messages)
        usbl_pub = node.create_publisher(PoseWithCovarianceStamped, "/auv/usbl/pose", LOCKSTEP_QOS)
        pressure_pub = node.create_publisher(FluidPressure, "/auv/pressure", LOCKSTEP_QOS)
        step_pub = node.create_publisher(DiagnosticArray, "/auv/sim/step", LOCKSTEP_QOS)
        assert spin_until(executor, lambda: step_pub.get_subscription_count() >= 1
                           and usbl_pub.get_subscription_count() >= 1 and pressure_pub.get_subscription_count() >= 1)
        usbl = PoseWithCovarianceStamped()
        usbl.header.stamp = time_msg(0)
        usbl.pose.pose.position.x, usbl.pose.pose.position.y, usbl.pose.pose.position.z = 3.0, 4.0, -2.0
        usbl.pose.covariance[0] = usbl.pose.covariance[7] = usbl.pose.covariance[14] = 0.01
        pressure = FluidPressure()
        pressure.header.stamp = time_msg(0)
        pressure.fluid_pressure = math.nan
        pressure.variance = 2500.0
        usbl_pub.publish(usbl)
        pressure_pub.publish(pressure)
        manifest = DiagnosticArray()
        manifest.header.stamp = time_msg(0)
        manifest.status = [DiagnosticStatus(name="sim_step", values=[
            KeyValue(key="step", value="0"), KeyValue(key="usbl", value="0"),
            KeyValue(key="pressure", value="0")])]
        step_pub.publish(manifest)
        assert spin_until(executor, lambda: estimates and any("non-finite" in m for m in messages))
        position = estimates[0].pose.pose.position
        assert [position.x, position.y, position.z] == pytest.approx([3.0, 4.0, -2.0])  # from the USBL fix only
        assert all(math.isfinite(v) for v in estimates[0].pose.covariance)
    finally:
        stop_node(proc)

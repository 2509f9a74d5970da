"""The estimator node's standard reset / set-pose interfaces (robot_localization's), over real ROS 2.

The node applies a command at the next step it fuses, so the test sends empty step manifests until
the command's /diagnostics event is out, then reads the estimate of that step.
"""

from __future__ import annotations

import pytest
from conftest import node_name, spin_until, start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from std_srvs.srv import Trigger

from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS

pytestmark = pytest.mark.node

STEP_NS = 100_000_000


def test_set_pose_then_reset_through_the_standard_topic_and_service(ros_probe):
    node, executor = ros_probe.node, ros_probe.executor
    proc = start_node("auv_estimation.estimator_node", "estimator")
    estimates: dict[int, Odometry] = {}
    events: list[tuple[int, str]] = []
    levels: dict[int, tuple[bytes, str]] = {}

    def on_diagnostics(msg: DiagnosticArray) -> None:
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if msg.status and msg.status[0].name == "estimator":
            levels[stamp] = (msg.status[0].level, msg.status[0].message)  # the node's status, then its events
            events.extend((stamp, s.message) for s in msg.status[1:])

    try:
        node.create_subscription(Odometry, "/auv/odometry/filtered",
                                 lambda m: estimates.__setitem__(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                                                                 m), LOCKSTEP_QOS)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, LOCKSTEP_QOS)
        step_pub = node.create_publisher(DiagnosticArray, "/auv/sim/step", LOCKSTEP_QOS)
        pose_pub = node.create_publisher(PoseWithCovarianceStamped, "/auv/set_pose", 10)
        reset = node.create_client(Trigger, node_name("estimator") + "/reset")
        assert spin_until(executor, lambda: step_pub.get_subscription_count() >= 1
                          and pose_pub.get_subscription_count() >= 1 and reset.service_is_ready())
        step = [0]

        def next_step() -> None:
            manifest = DiagnosticArray()
            manifest.header.stamp = time_msg(step[0] * STEP_NS)
            manifest.status = [DiagnosticStatus(name="sim_step", values=[KeyValue(key="step", value=str(step[0]))])]
            step_pub.publish(manifest)
            step[0] += 1

        def until_event(text: str) -> int:
            def done() -> bool:
                hit = [t for t, m in events if text in m]
                if hit and hit[0] in estimates:
                    return True
                if len(estimates) >= step[0]:
                    next_step()
                return False

            assert spin_until(executor, done, timeout=60.0), f"no '{text}' event"
            return next(t for t, m in events if text in m)

        def until_estimate(t_ns: int) -> None:
            def done() -> bool:
                if len(estimates) >= step[0]:
                    next_step()
                return t_ns in estimates

            assert spin_until(executor, done, timeout=60.0), f"no estimate at {t_ns / 1e9:.3f} s"

        until_estimate(STEP_NS)
        # A zero quaternion with a zero covariance: refused whole on /diagnostics, the estimate untouched.
        bad = PoseWithCovarianceStamped()
        bad.header.frame_id = "map"
        bad.pose.pose.position.x, bad.pose.pose.position.y, bad.pose.pose.position.z = 30.0, 40.0, -5.0
        bad.pose.pose.orientation.w = 0.0  # (the message default is w = 1)
        pose_pub.publish(bad)
        t_bad = until_event("set_pose: ")
        refusal = next(m for t, m in events if "set_pose: " in m)
        assert refusal.startswith("set_pose: pose.pose.orientation: not a unit quaternion (|q| = 0"), refusal
        until_estimate(t_bad + STEP_NS)
        prior = estimates[STEP_NS]
        for t in (t_bad, t_bad + STEP_NS):  # the command would have applied at the first of these steps
            q = estimates[t].pose.pose.position
            assert [q.x, q.y, q.z] == [prior.pose.pose.position.x, prior.pose.pose.position.y,
                                       prior.pose.pose.position.z]
            assert estimates[t].pose.covariance[0] >= prior.pose.covariance[0] > 1.0  # the prior's, growing; not 0
        assert not any("set_pose at" in m for _t, m in events)

        pose = PoseWithCovarianceStamped()
        pose.header.frame_id = "map"
        pose.pose.pose.position.x, pose.pose.pose.position.y, pose.pose.pose.position.z = 3.0, 4.0, -2.0
        pose.pose.pose.orientation.w = 1.0
        for i, v in enumerate((0.04, 0.09, 0.01, 1e-4, 1e-4, 4e-4)):
            pose.pose.covariance[7 * i] = v
        pose_pub.publish(pose)
        t_set = until_event("set_pose at")
        odom = estimates[t_set]
        p = odom.pose.pose.position
        assert [p.x, p.y, p.z] == pytest.approx([3.0, 4.0, -2.0])
        assert [odom.pose.covariance[0], odom.pose.covariance[7], odom.pose.covariance[14]] == pytest.approx(
            [0.04, 0.09, 0.01], abs=1e-6)  # ENU in, ENU out
        assert "applied" in next(m for t, m in events if "set_pose at" in m)
        future = reset.call_async(Trigger.Request())
        assert spin_until(executor, future.done) and future.result().success
        t_reset = until_event("filter reset at")
        assert spin_until(executor, lambda: t_reset in levels)
        assert levels[t_reset][0] == DiagnosticStatus.WARN and "not initialised" in levels[t_reset][1]
    finally:
        stop_node(proc)


def test_the_estimator_is_given_the_sensors_the_scenario_flies(tmp_path):
    """ibubble_nav_sensors overrides the vehicle's sensors (lever arms, IMU biases, USBL delay): bringup
    hands the estimator a vehicle file with those merged in, so its geometry matches the simulator's."""
    import numpy as np

    from auv_bringup.graph import GraphRun, RunOptions
    from auv_common.sensor_geometry import sensor_geometry
    from auv_common.vehicle import load_vehicle
    from auv_estimation.ekf_config import ekf_config_from_params

    run = GraphRun(RunOptions(name="nav", scenario="ibubble_nav_sensors", runs_dir=tmp_path, progress=False))
    params = run.parameters()
    path = params["/auv/estimator"]["ros__parameters"]["vehicle"]
    assert path.endswith("vehicle_estimator.yaml")
    vehicle = load_vehicle(path)
    np.testing.assert_array_equal(sensor_geometry(vehicle.sensors, "dvl").lever_arm, [-0.3, 0.0, 0.25])
    assert vehicle.sensors["usbl"]["delay"] == 1.0
    cfg = ekf_config_from_params({}, vehicle)
    assert cfg.ins["gyro_bias_walk"] == 1e-4 and cfg.ins["initial_accel_bias_sigma"] == 0.01
    np.testing.assert_array_equal(cfg.usbl_geometry.lever_arm, [0.0, 0.0, -0.3])
    plain = GraphRun(RunOptions(name="plain", runs_dir=tmp_path, progress=False)).parameters()
    assert plain["/auv/estimator"]["ros__parameters"]["vehicle"].endswith("config/vehicle.yaml")

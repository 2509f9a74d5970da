"""Open-loop validation through the simulator node: fixed actuator inputs over real ROS 2.

The test plays the rest of the graph: for every step manifest stamped t_k it answers with a
fixed `/auv/actuators/state` stamped t_k, and reads the ground truth back. The figures are the
same physics the cores are validated on (the notes on Mehdi 2017 §1.6 and Chism 1990 §1.3, §1.9).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import RosProbe, start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file

pytestmark = pytest.mark.node

RPM_TO_RAD_S = 2.0 * math.pi / 60.0


def _fly(sim_args: list[str], names: list[str], fields: dict[str, list[float]], sim_time: float) -> list[Odometry]:
    """Run the simulator node alone, answering each step with the same actuator state."""
    proc = start_node("auv_dynamics.simulator_node", "simulator", "-p", f"duration:={sim_time}", *sim_args)
    probe = RosProbe("open_loop_driver")
    node, executor = probe.node, probe.executor
    truth: list[Odometry] = []
    pub = node.create_publisher(JointState, "/auv/actuators/state", LOCKSTEP_QOS)

    def on_step(msg: DiagnosticArray) -> None:
        state = JointState(name=names, **fields)
        state.header.stamp = msg.header.stamp
        pub.publish(state)

    node.create_subscription(DiagnosticArray, "/auv/sim/step", on_step, LOCKSTEP_QOS)
    node.create_subscription(Odometry, "/auv/ground_truth/odometry", truth.append, LOCKSTEP_QOS)
    steps = round(sim_time * 10)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not truth or stamp_to_ns(truth[-1].header.stamp) < steps * 100_000_000):
            executor.spin_once(timeout_sec=0.05)
            assert proc.poll() is None, stop_node(proc)
    finally:
        stop_node(proc)
        probe.close()
    return truth


def test_ibubble_full_surge_thrust_reaches_the_calibrated_speed_through_the_node():
    vehicle = load_vehicle(vehicle_file("ibubble"))
    names = [t.name for t in vehicle.thrusters]
    full = [t.max_thrust * t.dc_gain if i < 4 else 0.0 for i, t in enumerate(vehicle.thrusters)]
    truth = _fly(["-p", "initial_pose:=[0.0, 0.0, 5.0, 0.0]"], names, {"effort": full}, 40.0)
    assert len(truth) == 401
    surge = truth[-1].twist.twist.linear.x
    assert surge == pytest.approx(0.823, rel=0.005)  # Table 2.1 of Mehdi 2017, the calibration target
    # ENU: heading east (yaw 0), so the vehicle moved along +x, about 0.823 m/s * 40 s minus the spin-up.
    assert truth[-1].pose.pose.position.x == pytest.approx(0.823 * 40.0, rel=0.03)
    assert abs(truth[-1].pose.pose.position.y) < 0.05


def test_sdv_constant_rudder_turns_to_port_at_the_linear_model_rate_through_the_node(tmp_path: Path):
    scenario = tmp_path / "sdv_turn.yaml"
    scenario.write_text(
        "name: sdv_turn\nvehicle: sdv\n"
        "initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 0.0, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}\n"
        "duration: 60.0\nseed: 1\n"
    )
    names = ["rudder", "stern_planes", "bow_planes", "propeller"]
    fields = {
        "position": [0.05, 0.0, 0.0, 0.0],
        "velocity": [0.0, 0.0, 0.0, 500.0 * RPM_TO_RAD_S],
        "effort": [0.0] * 4,
    }
    truth = _fly(["-p", f"scenario:={scenario}"], names, fields, 60.0)
    rates = np.array([m.twist.twist.angular.z for m in truth[-100:]])
    # Thesis convention: positive rudder -> r < 0 (FRD), a turn to port: counter-clockwise in ENU/FLU.
    # Steady r for 0.05 rad is -0.0192 rad/s in the core validation (linear model -0.0202 rad/s).
    assert np.all(rates > 0.0)
    assert rates.mean() == pytest.approx(0.0192, rel=0.05)
    yaw = [2.0 * math.atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w) for m in truth]
    assert yaw[-1] > yaw[0] + 0.5  # turned left by more than ~30 degrees in 60 s


@pytest.mark.parametrize(("parameters", "problem"), [
    ({"vehicles": ["auv1", "auv2"], "scenarios": ["default", "default"], "free_running": True}, "one vehicle only"),
    ({"scenarios": ["default"]}, "without 'vehicles'"),
    ({"vehicles": ["auv1", "auv1"], "scenarios": ["default", "default"]}, "unique namespaces"),
    ({"vehicles": ["auv1", "auv2"], "scenarios": ["default"]}, "one scenario each"),
])
def test_the_hosted_vehicle_list_is_checked_at_start(tmp_path, parameters, problem):
    """The one simulator node hosts a list of vehicles (its own one when `vehicles` is empty): a list
    it cannot fly is refused when the node is built, naming the parameter (batch bus, no DDS)."""
    import yaml

    from auv_bringup.batch import BatchGraph

    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump({"/simulator": {"ros__parameters": parameters}}))
    graph = BatchGraph([("simulator", "auv_dynamics.simulator_node", "/")], [params])
    graph.start_rclpy()
    try:
        with pytest.raises(ValueError, match=problem):
            graph.build()
    finally:
        graph.shutdown()

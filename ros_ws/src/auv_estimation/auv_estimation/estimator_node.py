"""Estimator node: fuses IMU, DVL, pressure, USBL and GPS with the EKF core, in lockstep.

Sensor messages of one simulator step may arrive in any order across topics; the node waits
for the step manifest and for every sample it announces, then fuses them sorted by stamp and
publishes `/auv/odometry/filtered` stamped with the step time. Same inputs, same output, always.
"""

from __future__ import annotations

from collections import deque

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix

from auv_dynamics.ros_common import (
    LOCKSTEP_QOS,
    Diagnostics,
    nav_state_to_odometry,
    non_finite_fields,
    run_node,
    stamp_ns,
    take_queued,
)
from auv_dynamics.vehicle import load_vehicle, vehicle_file
from auv_estimation.ekf import Ekf
from auv_estimation.ekf_config import DEFAULT_GATE_SIGMA, DEFAULT_PROCESS_NOISE, ekf_config_from_params
from auv_estimation.sensor_messages import SENSOR_TOPICS, sample_from_message

# Fusion order for equal stamps is SENSOR_TOPICS order, shared with the offline re-estimator.
TOPICS = dict(zip(SENSOR_TOPICS, (Imu, TwistWithCovarianceStamped, FluidPressure, PoseWithCovarianceStamped, NavSatFix),
                  strict=True))
TOPIC_ORDER = {topic: i for i, topic in enumerate(TOPICS)}
TOPIC_STEP = "/auv/sim/step"


class EstimatorNode(Node):
    def __init__(self) -> None:
        super().__init__("estimator")
        self.declare_parameter("vehicle", "ibubble")
        self.declare_parameter("ekf.gate_sigma", DEFAULT_GATE_SIGMA)
        self.declare_parameter("ekf.process_noise", list(DEFAULT_PROCESS_NOISE))
        self.declare_parameter("ekf.use_imu_acceleration", False)
        vehicle = load_vehicle(vehicle_file(self.get_parameter("vehicle").value))
        params = {key: p.value for key, p in self.get_parameters_by_prefix("ekf").items()}
        self.ekf = Ekf(ekf_config_from_params(params, vehicle, source="estimator parameters 'ekf.*'"))
        self.pending: dict[str, deque] = {topic: deque() for topic in TOPICS}
        self.manifests: deque[tuple[int, dict[str, int]]] = deque()
        self.subscriptions_by_topic = {
            topic: self.create_subscription(msg_type, topic, lambda m, t=topic: self._on_sensor(t, m), LOCKSTEP_QOS)
            for topic, msg_type in TOPICS.items()
        }
        self.create_subscription(DiagnosticArray, TOPIC_STEP, self._on_manifest, LOCKSTEP_QOS)
        self.odom_pub = self.create_publisher(Odometry, "/auv/odometry/filtered", LOCKSTEP_QOS)
        self.diagnostics = Diagnostics(self)
        self.diagnostics.set_status(DiagnosticStatus.OK, "waiting for sensors")

    # ------------------------------------------------------------------ lockstep bookkeeping

    def _on_sensor(self, topic: str, msg) -> None:
        self.pending[topic].append(msg)
        self.pending[topic].extend(take_queued(self.subscriptions_by_topic[topic]))
        self._try_process()

    def _on_manifest(self, msg: DiagnosticArray) -> None:
        values = {kv.key: kv.value for kv in msg.status[0].values} if msg.status else {}
        counts = {topic: int(values.get(topic, "0")) for topic in TOPICS}
        self.manifests.append((stamp_ns(msg.header.stamp), counts))
        self._try_process()

    def _try_process(self) -> None:
        while self.manifests:
            t_ns, counts = self.manifests[0]
            if any(len(self.pending[topic]) < n for topic, n in counts.items()):
                return
            self.manifests.popleft()
            batch = []
            for topic, n in counts.items():
                for _ in range(n):
                    msg = self.pending[topic].popleft()
                    batch.append((stamp_ns(msg.header.stamp), TOPIC_ORDER[topic], topic, msg))
            batch.sort(key=lambda item: (item[0], item[1]))
            self._fuse(t_ns, batch)

    # ------------------------------------------------------------------ fusion

    def _fuse(self, t_ns: int, batch: list) -> None:
        samples = []
        for _stamp, _order, topic, msg in batch:
            bad = non_finite_fields(msg)
            if bad:
                self.diagnostics.reject(topic, f"non-finite {', '.join(bad[:3])}")
                continue
            samples.append(sample_from_message(topic, msg))
        self.ekf.process(samples)
        self.ekf.predict_to(t_ns / 1e9)
        if self.ekf.initialised:
            state = self.ekf.nav_state()
            self.odom_pub.publish(
                nav_state_to_odometry(state, t_ns, self.ekf.pose_covariance_ned(), self.ekf.twist_covariance_body())
            )
            self.diagnostics.set_status(DiagnosticStatus.OK, "tracking", **self.ekf.statistics())
        else:
            # Keep the lockstep moving: publish the prior, flagged as not initialised.
            state = self.ekf.nav_state()
            self.odom_pub.publish(nav_state_to_odometry(state, t_ns, self.ekf.pose_covariance_ned(), None))
            self.diagnostics.set_status(DiagnosticStatus.WARN, "not initialised: no position fix yet")
        self.diagnostics.tick(t_ns)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(EstimatorNode, args))


if __name__ == "__main__":
    main()

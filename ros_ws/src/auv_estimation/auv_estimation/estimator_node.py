"""Estimator node: fuses IMU, DVL (bottom and water track), pressure, USBL and GPS with the EKF core, in lockstep.

Sensor messages of one simulator step may arrive in any order across topics; the node waits
for the step manifest and for every sample it lists (matched by sensor key and stamp, never by
arrival order), then fuses them sorted by stamp and publishes `odometry/filtered` stamped
with the step time. Same inputs, same output, always. A filter with current states (a vehicle whose
DVL has a water track) also publishes `current` (geometry_msgs/TwistWithCovarianceStamped, the water's
velocity over ground in map ENU) for every step, stamped as the odometry: guidance joins it by stamp.
Samples the manifest does not list,
duplicates, stale or future stamps and non-finite messages are refused and counted on
/diagnostics; none of them can shift a later step.

Filter health goes on /diagnostics and, namespaced, on `estimator/health` (the node's own status
with every /diagnostics report: auv_common.wire), which the planner's supervision reads: sensors
silent past their timeout (WARN, then ERROR), and every lock-out re-initialisation as an event.
Like robot_localization, `~/reset` (std_srvs/Trigger) restarts the filter and `set_pose`
(geometry_msgs/PoseWithCovarianceStamped,
map ENU / base_link FLU) imposes a pose, checked whole on arrival (set_pose_check.py: finite, the map
frame, a unit quaternion, a positive-definite covariance, inside the graph's bounds) and refused with
the field named on /diagnostics, never applied half; both take effect at the next step the node fuses (an
operator's command is not part of the recorded sensor data, so re-estimating such a bag offline
differs from the live run from that step on). Free-running mode refuses both, and reports no
timeouts (its reorder buffer, not the filter, decides when samples are fused).
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix
from std_srvs.srv import Trigger

from auv_common import frames, topics
from auv_common.finite import non_finite_fields, non_finite_problem
from auv_common.lockstep import ManifestJoin, decode_manifest
from auv_common.parameters import spec_table
from auv_common.ros.conversions import current_to_msg, nav_state_to_odometry, time_msg
from auv_common.ros.diagnostics import Diagnostics
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import (
    check_against_specs,
    declare_from_specs,
    frame_ids,
    guard_live_parameters,
    spec_values,
)
from auv_common.ros.qos import SENSOR_DATA_QOS, take_queued
from auv_common.stamps import stamp_to_ns
from auv_common.topics import SENSOR_KEYS, flown_sensor_keys
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.filters import make_filter
from auv_estimation.free_running import FreeRunningEstimator, default_reorder_window_ns
from auv_estimation.parameters import ESTIMATOR_PARAMETERS
from auv_estimation.sensor_messages import sample_from_message
from auv_estimation.set_pose_check import set_pose_problem

# Fusion order for equal stamps is SENSOR_KEYS order, shared with the offline re-estimator.
MESSAGE_TYPES = dict(zip(SENSOR_KEYS, (Imu, TwistWithCovarianceStamped, TwistWithCovarianceStamped, FluidPressure,
                                       PoseWithCovarianceStamped, NavSatFix), strict=True))
ESTIMATOR_SPECS = spec_table(ESTIMATOR_PARAMETERS)
SET_POSE_TOPIC = topics.ESTIMATOR_SET_POSE  # robot_localization's name, in the node's namespace
RESET_SERVICE = "~/reset"
_HEALTH_LEVEL = {1: DiagnosticStatus.WARN, 2: DiagnosticStatus.ERROR}
# ENU -> NED for positions, FLU -> FRD for body rotation vectors (both their own inverse)
_POSE_COV_TO_NED = np.zeros((6, 6))
_POSE_COV_TO_NED[0, 1] = _POSE_COV_TO_NED[1, 0] = 1.0
_POSE_COV_TO_NED[2, 2] = -1.0
_POSE_COV_TO_NED[3:6, 3:6] = np.diag([1.0, -1.0, -1.0])


class EstimatorNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("estimator")
        declare_from_specs(self, ESTIMATOR_PARAMETERS)
        guard_live_parameters(self, lambda params: check_against_specs(ESTIMATOR_SPECS, params))
        vehicle = load_vehicle(vehicle_file(self.get_parameter("vehicle").value))
        params = spec_values(self, ESTIMATOR_PARAMETERS, "ekf.")
        self.ekf = make_filter(ekf_config_from_params(params, vehicle, source="estimator parameters 'ekf.*'"))
        self.diagnostics = Diagnostics(self)
        self._commands: list[tuple[str, object]] = []  # reset / set_pose, applied at the next fused step
        self.create_service(Trigger, RESET_SERVICE, self._on_reset)
        self.create_subscription(PoseWithCovarianceStamped, SET_POSE_TOPIC, self._on_set_pose, 10)
        self.port = LockstepPort(self, self.diagnostics)
        self.diagnostics.publish_health(self.port.publisher(DiagnosticArray, topics.ESTIMATOR_HEALTH))
        self.map_frame, self.base_frame = frame_ids(self)
        self.sensor_types = {k: MESSAGE_TYPES[k] for k in flown_sensor_keys(getattr(vehicle, "sensors", {}))}
        self.current_pub = None
        if self.ekf.has_current:
            self.current_pub = self.port.publisher(TwistWithCovarianceStamped, topics.CURRENT)
            self._vertical_var = float(self.ekf.config.ins["current_vertical_sigma"]) ** 2
            self.last_current = None
        if self.get_parameter("free_running").value:
            self._init_free_running(vehicle)
            return
        self.join = ManifestJoin(SENSOR_KEYS, self.port.step_ns)
        self.subscriptions_by_sensor = {
            key: self.port.subscription(msg_type, topics.SENSOR_TOPICS[key], lambda m, k=key: self._on_sensor(k, m))
            for key, msg_type in self.sensor_types.items()
        }
        self.port.subscription(DiagnosticArray, topics.SIM_STEP, self._on_manifest)
        self.odom_pub = self.port.publisher(Odometry, topics.ESTIMATE)
        self.port.waiting_for = lambda: (f"step {self.join.expected_ns / 1e9:.3f} s: "
                                         f"{', '.join(map(self._describe, self.join.missing()[:6]))}")
        self.diagnostics.set_status(DiagnosticStatus.OK, "waiting for sensors")
        self.last_odometry: Odometry | None = None

    # ------------------------------------------------------------------ lockstep bookkeeping

    def _on_sensor(self, key: str, msg) -> None:
        for message in (msg, *take_queued(self.subscriptions_by_sensor[key])):
            problem = non_finite_problem(message)
            stamp = stamp_to_ns(message.header.stamp)
            self.port.offer(topics.SENSOR_TOPICS[key], stamp, message,
                            lambda k=key, s=stamp, m=message, p=problem: self.join.offer_sample(k, s, m, p))
        self._try_process()

    def _on_manifest(self, msg: DiagnosticArray) -> None:
        problem = ""
        listed: dict[str, tuple[int, ...]] = {}
        try:
            if not msg.status:
                raise ValueError("manifest without status")
            listed = decode_manifest({kv.key: kv.value for kv in msg.status[0].values}, SENSOR_KEYS)
        except ValueError as exc:
            problem = str(exc)
        stamp = stamp_to_ns(msg.header.stamp)
        if self.port.redelivery(topics.SIM_STEP, stamp, msg):
            return
        held = self.join.manifest_held()
        self.port.refuse(topics.SIM_STEP, self.join.offer_manifest(stamp, listed, problem))
        if not held and self.join.manifest_held():
            self.port.remember(topics.SIM_STEP, stamp, msg)
        self._try_process()

    def _describe(self, missing: str) -> str:
        """'imu@0.100 s' -> '/auv/imu/data@0.100 s' (the manifest itself stays 'manifest')."""
        key, sep, stamp = missing.partition("@")
        return f"{self.port.resolve(topics.SENSOR_TOPICS[key])}@{stamp}" if sep else missing

    def _try_process(self) -> None:
        self.port.settle(self.join, self._fuse)

    # ------------------------------------------------------------------ fusion

    def _on_reset(self, _request, response):  # noqa: ANN001 - std_srvs/Trigger
        if self.get_parameter("free_running").value:
            response.success = False
            response.message = "not supported in free-running mode (the reorder buffer holds samples)"
            self.diagnostics.reject(RESET_SERVICE, response.message)
            return response
        self._commands.append(("reset", None))
        response.success = True
        response.message = "filter reset at the next step"
        return response

    def _on_set_pose(self, msg: PoseWithCovarianceStamped) -> None:
        """Checked whole on arrival; a refused pose is a reject event (input and field named) at the next tick."""
        if self.get_parameter("free_running").value:
            self.diagnostics.reject(SET_POSE_TOPIC, "not supported in free-running mode")
            return
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        problem = set_pose_problem(msg.header.frame_id, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w),
                                   list(msg.pose.covariance), self.map_frame)
        if problem:
            self.diagnostics.reject(SET_POSE_TOPIC, problem)
            return
        self._commands.append(("set_pose", msg))

    def _apply_commands(self, t_ns: int) -> None:
        for command, msg in self._commands:
            if command == "reset":
                self.ekf.reset()
                self.diagnostics.event(DiagnosticStatus.WARN, f"filter reset at {t_ns / 1e9:.3f} s")
                continue
            ok = not non_finite_fields(msg)
            if ok:
                p, o = msg.pose.pose.position, msg.pose.pose.orientation
                cov = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)
                ok = self.ekf.set_pose(t_ns / 1e9, frames.enu_to_ned(np.array([p.x, p.y, p.z])),
                                       frames.quat_enu_flu_to_ned_frd(np.array([o.w, o.x, o.y, o.z])),
                                       _POSE_COV_TO_NED @ cov @ _POSE_COV_TO_NED.T)
            level = DiagnosticStatus.WARN if ok else DiagnosticStatus.ERROR
            self.diagnostics.event(level, f"set_pose at {t_ns / 1e9:.3f} s " + ("applied" if ok else "refused"))
        self._commands.clear()

    def _health(self, t_ns: int) -> tuple[bytes, str]:
        """Worst sensor-timeout level and its message; lock-out events go out as events."""
        for text in self.ekf.take_events():
            self.diagnostics.event(DiagnosticStatus.WARN, text)
        silent = self.ekf.health(t_ns / 1e9)
        if not silent:
            return DiagnosticStatus.OK, "tracking"
        worst = max(level for level, _s, _a in silent)
        text = ", ".join(f"{sensor} silent {age:.1f} s" for _l, sensor, age in silent)
        return _HEALTH_LEVEL[worst], f"tracking; {text}"

    def _fuse(self) -> None:
        t_ns, batch = self.join.take()
        if self._commands:
            self._apply_commands(t_ns)
        samples = [sample_from_message(key, msg) for _stamp, key, msg in batch]
        self.ekf.process(samples)
        self.ekf.predict_to(t_ns / 1e9)
        state = self.ekf.nav_state()
        twist_cov = self.ekf.twist_covariance_body() if self.ekf.initialised else None
        odom = nav_state_to_odometry(state, t_ns, self.ekf.pose_covariance_ned(), twist_cov, map_frame=self.map_frame,
                                     base_frame=self.base_frame)
        if non_finite_fields(odom):
            # Never propagate a NaN: downstream holds its last valid estimate; say so loudly.
            self.diagnostics.set_status(DiagnosticStatus.ERROR, "filter state is not finite; estimate withheld")
            self.diagnostics.event(DiagnosticStatus.ERROR, f"non-finite estimate at {t_ns / 1e9:.3f} s withheld")
            odom = self.last_odometry if self.last_odometry is not None else odom
            odom.header.stamp = time_msg(t_ns)
        elif self.ekf.initialised:
            level, message = self._health(t_ns)
            self.diagnostics.set_status(level, message, **self.ekf.statistics())
        else:
            # Keep the lockstep moving: publish the prior, flagged as not initialised.
            self.diagnostics.set_status(DiagnosticStatus.WARN, "not initialised: no position fix yet")
        if not non_finite_fields(odom):  # only a filter that diverged before its first estimate sends nothing
            self.last_odometry = odom
            self.odom_pub.publish(odom)
        if self.current_pub is not None:
            self._publish_current(self.ekf.current_ned(), self.ekf.current_covariance_ned(), t_ns)
        self.diagnostics.tick(t_ns)

    def _publish_current(self, current_ned: np.ndarray, cov_ned: np.ndarray, t_ns: int) -> None:
        """The current of this step; a non-finite one is withheld as the odometry is (the last valid, restamped)."""
        msg = current_to_msg(current_ned, cov_ned, t_ns, self._vertical_var, map_frame=self.map_frame)
        if non_finite_fields(msg):
            if self.last_current is None:
                return
            msg = self.last_current
            msg.header.stamp = time_msg(t_ns)
        self.last_current = msg
        self.current_pub.publish(msg)


    # ------------------------------------------------------------------ free-running

    def _init_free_running(self, vehicle) -> None:  # noqa: ANN001 - a vehicle description
        """Free-running: each sample into the reorder window as it arrives; the estimate on a timer.

        Sensor subscriptions use the sensor-data QoS (best effort, volatile), which matches reliable
        and best-effort publishers alike; no manifest is read.
        """
        free = spec_values(self, ESTIMATOR_PARAMETERS, "free_running.")
        window = free.get("reorder_window")
        window_ns = (default_reorder_window_ns(getattr(vehicle, "sensors", {})) if window is None
                     else round(float(window) * 1e9))
        rate = float(free.get("publish_rate", self.get_parameter("control_rate").value))
        self.free = FreeRunningEstimator(self.ekf, SENSOR_KEYS, window_ns=window_ns)
        self.subscriptions_by_sensor = {
            key: self.port.sensor_subscription(msg_type, topics.SENSOR_TOPICS[key],
                                               lambda m, k=key: self._on_sensor_free(k, m), SENSOR_DATA_QOS)
            for key, msg_type in self.sensor_types.items()
        }
        self.odom_pub = self.port.publisher(Odometry, topics.ESTIMATE)
        self.port.waiting_for = lambda: "nothing (free-running: estimate on a timer)"
        self.diagnostics.set_status(DiagnosticStatus.OK, "waiting for sensors (free-running)")
        self.diagnostics.update_values(reorder_window=window_ns / 1e9, publish_rate=rate)
        self.last_odometry = None
        self._publish_timer = self.create_timer(1.0 / rate, self._on_publish_timer)

    def _on_sensor_free(self, key: str, msg) -> None:  # noqa: ANN001 - a sensor message
        for message in (msg, *take_queued(self.subscriptions_by_sensor[key])):
            t_ns = stamp_to_ns(message.header.stamp)
            problem = non_finite_problem(message)
            reason = problem or self.free.offer(key, t_ns, sample_from_message(key, message))
            self.port.refuse(topics.SENSOR_TOPICS[key], reason)

    def _on_publish_timer(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        estimate, why = self.free.tick(now_ns)
        if estimate is None:
            self.diagnostics.set_status(DiagnosticStatus.WARN, f"no estimate: {why}")
            return
        odom = nav_state_to_odometry(estimate.state, now_ns, estimate.pose_covariance_ned,
                                     estimate.twist_covariance_body, map_frame=self.map_frame,
                                     base_frame=self.base_frame)
        extra = {"fused": self.free.fused, "forecast_s": estimate.forecast_s,
                 "late_refused": self.free.buffer.refused["late"]}
        if non_finite_fields(odom):
            self.diagnostics.set_status(DiagnosticStatus.ERROR, "filter state is not finite; estimate withheld")
            self.diagnostics.event(DiagnosticStatus.ERROR, f"non-finite estimate at {now_ns / 1e9:.3f} s withheld")
            return
        if estimate.initialised:
            self.diagnostics.set_status(DiagnosticStatus.OK, "tracking", **self.ekf.statistics(), **extra)
        else:
            self.diagnostics.set_status(DiagnosticStatus.WARN, "not initialised: no position fix yet", **extra)
        self.last_odometry = odom
        self.odom_pub.publish(odom)
        if self.current_pub is not None and estimate.state.current_ned is not None:
            self._publish_current(estimate.state.current_ned, estimate.current_covariance_ned, now_ns)
        self.diagnostics.tick(now_ns)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(EstimatorNode, args))


if __name__ == "__main__":
    main()

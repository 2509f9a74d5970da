"""Planner node: flies the mission file with LOS guidance and leading-track leg switching.

Driven by `odometry/filtered` (relative names, auv_common.topics): each step t_k yields exactly
one guidance reference and one mission status stamped t_k, whatever the planner's state, which
keeps the graph in lockstep.
Estimates with another stamp (stale, duplicate, injected) are refused and counted on
/diagnostics. A non-finite estimate is refused; if no valid one follows within the lockstep
grace the planner answers from the last valid state, or, before any, with a hold reference at
rest (the controller then holds zero wrench) and the status "waiting for a valid estimate".
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node

from auv_common import frames, topics
from auv_common.finite import non_finite_problem
from auv_common.frames import MAP_FRAME
from auv_common.freshness import ForwardStamps
from auv_common.lockstep import StepJoin
from auv_common.nav_types import Reference
from auv_common.parameters import spec_table
from auv_common.ros.conversions import odometry_to_nav_state, reference_to_odometry, time_msg
from auv_common.ros.diagnostics import Diagnostics, key_values
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import check_against_specs, declare_from_specs, frame_ids
from auv_common.ros.qos import LATCHED_QOS
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_guidance.los import LosGuidance
from auv_guidance.mission import Mission, load_mission, mission_file
from auv_guidance.parameters import PLANNER_PARAMETERS

PLANNER_SPECS = spec_table(PLANNER_PARAMETERS)


def mission_path(mission: Mission, map_frame: str = MAP_FRAME) -> Path:
    path = Path()
    path.header.stamp = time_msg(0)
    path.header.frame_id = map_frame
    for wp in mission.waypoints:
        pose = PoseStamped()
        pose.header = path.header
        x, y, z = frames.ned_to_enu([wp.north, wp.east, wp.depth])
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), float(z)
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


class PlannerNode(Node):
    def __init__(self) -> None:
        super().__init__("planner")
        declare_from_specs(self, PLANNER_PARAMETERS)
        self.add_on_set_parameters_callback(lambda params: check_against_specs(PLANNER_SPECS, params))
        source = mission_file(self.get_parameter("mission").value)
        self.mission = load_mission(source)
        vehicle_name = self.get_parameter("vehicle").value
        self.vehicle = load_vehicle(vehicle_file(vehicle_name)) if vehicle_name else None
        LosGuidance(self.mission, np.zeros(3), self.vehicle)  # a mode the vehicle cannot fly stops start-up
        self.guidance: LosGuidance | None = None
        self.last_state = None
        self.diagnostics = Diagnostics(self)
        self.port = LockstepPort(self, self.diagnostics)
        self.join = StepJoin(("estimate",), self.port.step_ns)
        self.map_frame, self.base_frame = frame_ids(self)
        self.path_pub = self.create_publisher(Path, topics.MISSION_PATH, LATCHED_QOS)
        self.ref_pub = self.port.publisher(Odometry, topics.REFERENCE)
        self.status_pub = self.port.publisher(DiagnosticArray, topics.MISSION_STATUS)
        if self.get_parameter("free_running").value:
            self.estimates_in = ForwardStamps("estimate")
            self.port.subscription(Odometry, topics.ESTIMATE, self._on_odometry_free)
        else:
            self.port.subscription(Odometry, topics.ESTIMATE, self._on_odometry)
        self.port.waiting_for = lambda: (f"{self.port.resolve(topics.ESTIMATE)} stamped "
                                         f"{self.join.expected_ns / 1e9:.3f} s")
        self.path_pub.publish(mission_path(self.mission, self.map_frame))
        self.get_logger().info(f"mission '{self.mission.name}' from {source}: {len(self.mission.waypoints)} way-points")

    def _on_odometry(self, msg: Odometry) -> None:
        problem = non_finite_problem(msg)
        stamp = stamp_to_ns(msg.header.stamp)
        self.port.offer(topics.ESTIMATE, stamp, msg, lambda: self.join.offer("estimate", stamp, msg, problem))
        self.port.settle(self.join, self._step)

    def _step(self) -> None:
        """Answer the awaited step: guidance on the step's estimate, else on the last valid one."""
        t_ns, inputs = self.join.take()
        if inputs["estimate"] is not None:
            self.last_state = odometry_to_nav_state(inputs["estimate"])
        if self.last_state is None:
            self._publish_waiting(t_ns)
            return
        self._answer(t_ns)

    def _on_odometry_free(self, msg: Odometry) -> None:
        """Free-running: answer each estimate with a strictly newer stamp as it arrives."""
        t_ns = stamp_to_ns(msg.header.stamp)
        reason = self.estimates_in.offer(t_ns, non_finite_problem(msg))
        if reason:
            self.port.refuse(topics.ESTIMATE, reason)
            return
        self.last_state = odometry_to_nav_state(msg)
        self._answer(t_ns)

    def _answer(self, t_ns: int) -> None:
        """Guidance on the last valid state at t_ns: the reference and mission status of one step (both modes)."""
        if self.guidance is None:
            self.guidance = LosGuidance(self.mission, self.last_state.position_ned, self.vehicle)
        out = self.guidance.update(t_ns / 1e9, self.last_state)
        self.ref_pub.publish(reference_to_odometry(out.reference, t_ns, self.map_frame, self.base_frame))
        status = out.status
        values = {
            "leg": status.leg_index,
            "legs": status.legs,
            "cross_track": status.cross_track,
            "along_track_to_go": status.along_track_to_go,
            "distance_to_waypoint": status.distance_to_waypoint,
            "switch_reason": status.switch_reason,
        }
        self._publish_status(t_ns, DiagnosticStatus.OK, status.state, values)
        self.diagnostics.set_status(DiagnosticStatus.OK, f"mission {status.state}", leg=status.leg_index)
        self.diagnostics.tick(t_ns)

    def _publish_waiting(self, t_ns: int) -> None:
        """Before any valid estimate: a reference at rest, so the step is still answered."""
        rest = Reference(position_ned=np.zeros(3), yaw=0.0, velocity_body=np.zeros(3))
        self.ref_pub.publish(reference_to_odometry(rest, t_ns, self.map_frame, self.base_frame))
        self._publish_status(t_ns, DiagnosticStatus.WARN, "waiting", {"reason": "waiting for a valid estimate"})
        self.diagnostics.set_status(DiagnosticStatus.WARN, "waiting for a valid estimate")
        self.diagnostics.tick(t_ns)

    def _publish_status(self, t_ns: int, level: bytes, state: str, values: dict) -> None:
        report = DiagnosticArray()
        report.header.stamp = time_msg(t_ns)
        report.status = [
            DiagnosticStatus(level=level, name="mission", message=state, hardware_id=self.mission.name,
                             values=key_values(values))
        ]
        self.status_pub.publish(report)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PlannerNode, args))


if __name__ == "__main__":
    main()

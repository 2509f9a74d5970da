"""Planner node: flies the mission file with LOS guidance and leading-track leg switching.

Driven by `/auv/odometry/filtered`: each estimate stamped t_k yields one guidance reference and
one mission status stamped t_k, which keeps the graph in lockstep.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node

from auv_dynamics import frames
from auv_dynamics.ros_common import (
    LATCHED_QOS,
    LOCKSTEP_QOS,
    MAP_FRAME,
    Diagnostics,
    key_values,
    non_finite_fields,
    odometry_to_nav_state,
    reference_to_odometry,
    run_node,
    stamp_ns,
    time_msg,
)
from auv_guidance.los import LosGuidance
from auv_guidance.mission import Mission, load_mission, mission_file

TOPIC_STATUS = "/auv/mission/status"


def mission_path(mission: Mission) -> Path:
    path = Path()
    path.header.stamp = time_msg(0)
    path.header.frame_id = MAP_FRAME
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
        self.declare_parameter("mission", "default_survey")
        source = mission_file(self.get_parameter("mission").value)
        self.mission = load_mission(source)
        self.guidance: LosGuidance | None = None
        self.last_state = None
        self.path_pub = self.create_publisher(Path, "/auv/mission/path", LATCHED_QOS)
        self.ref_pub = self.create_publisher(Odometry, "/auv/guidance/reference", LOCKSTEP_QOS)
        self.status_pub = self.create_publisher(DiagnosticArray, TOPIC_STATUS, LOCKSTEP_QOS)
        self.diagnostics = Diagnostics(self)
        self.create_subscription(Odometry, "/auv/odometry/filtered", self._on_odometry, LOCKSTEP_QOS)
        self.path_pub.publish(mission_path(self.mission))
        self.get_logger().info(f"mission '{self.mission.name}' from {source}: {len(self.mission.waypoints)} way-points")

    def _on_odometry(self, msg: Odometry) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        bad = non_finite_fields(msg)
        if bad:
            self.diagnostics.reject("/auv/odometry/filtered", f"non-finite {', '.join(bad[:3])}; holding last state")
        else:
            self.last_state = odometry_to_nav_state(msg)
        if self.last_state is None:
            return  # nothing valid seen yet; the controller holds too
        if self.guidance is None:
            self.guidance = LosGuidance(self.mission, self.last_state.position_ned)
        out = self.guidance.update(t_ns / 1e9, self.last_state)
        self.ref_pub.publish(reference_to_odometry(out.reference, t_ns))
        status = out.status
        values = {
            "leg": status.leg_index,
            "legs": status.legs,
            "cross_track": status.cross_track,
            "along_track_to_go": status.along_track_to_go,
            "distance_to_waypoint": status.distance_to_waypoint,
            "switch_reason": status.switch_reason,
        }
        report = DiagnosticArray()
        report.header.stamp = msg.header.stamp
        report.status = [
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name="mission",
                message=status.state,
                hardware_id=self.mission.name,
                values=key_values(values),
            )
        ]
        self.status_pub.publish(report)
        self.diagnostics.set_status(DiagnosticStatus.OK, f"mission {status.state}", leg=status.leg_index)
        self.diagnostics.tick(t_ns)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PlannerNode, args))


if __name__ == "__main__":
    main()

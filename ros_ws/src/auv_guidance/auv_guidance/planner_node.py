"""Planner node: flies the mission file with LOS guidance and leading-track leg switching.

Driven by `odometry/filtered` (relative names, auv_common.topics), and with `current_input` also by the
estimator's `current` of the same stamp (joined as a second lockstep input; it fills NavState.current_ned,
which the heading law feeds forward): each step t_k yields exactly one active leg (`guidance/leg`), one
guidance reference, one mission status and one set of figures (`mission/figures`) stamped t_k, whatever
the planner's state, which keeps the graph in lockstep (what each carries: auv_common.wire).
Estimates with another stamp (stale, duplicate, injected) are refused and counted on
/diagnostics. A non-finite estimate is refused; if no valid one follows within the lockstep
grace the planner answers from the last valid state, or, before any, with a hold reference at
rest (the controller then holds zero wrench) and the status "waiting for a valid estimate".

Mission control (executive.py): std_srvs/Trigger services `~/pause`, `~/resume`, `~/abort` and the
topic `mission/replace` (nav_msgs/Path in map ENU, depth = −z, every way-point at the parameter
`replacement_speed`) take effect at the next step boundary; a replacement is validated like a
mission file and a bad one refused with its reason on /diagnostics (the current mission goes on).
The `command_schedule` parameter ('pause@40') applies commands at sim times: the reproducible way.
Supervision reads the estimate (cross-track, progress, depth, position covariance), the
estimator's health (`estimator/health` in the planner's own namespace: accepted-measurement counters,
for sensor timeouts) and
actuators/saturation; Chism's leading-track monitor reads the rudder flown off actuators/state
(a fin vehicle's JointState, `position[0]`: the fin servo's mean angle over the step, rad), the input
its current observer needs, as the controller's observer models it (cross_track_steering servo_model).
Those arrive outside the lockstep join, so a step t_k uses only reports stamped ≤ t_k − one step:
they were published a whole graph round-trip before the estimate of t_k, so the same reports are
used in every run (the rudder of t_k − one step is the one held over the step that ends at t_k).
Trips go on mission/status (one status entry per trip after the mission's) and /diagnostics.
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from auv_common import frames, topics, wire
from auv_common.config import ConfigError
from auv_common.finite import non_finite_problem
from auv_common.frames import MAP_FRAME
from auv_common.lockstep import StepJoin
from auv_common.nav_types import Reference
from auv_common.parameters import spec_table
from auv_common.ros.conversions import (
    figures_to_msg,
    leg_to_path,
    odometry_to_nav_state,
    reference_to_odometry,
    time_msg,
)
from auv_common.ros.diagnostics import Diagnostics, key_values
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.lockstep_port import LockstepPort
from auv_common.ros.node_main import run_node
from auv_common.ros.parameters import check_against_specs, declare_from_specs, frame_ids, guard_live_parameters
from auv_common.ros.qos import LATCHED_QOS, LOCKSTEP_QOS
from auv_common.stamp_order import ForwardStamps
from auv_common.stamps import stamp_to_ns
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_guidance.executive import (
    ABORTING,
    FLYING,
    Health,
    MissionExecutive,
    command_refusal,
    position_std_from_covariance,
    state_after,
)
from auv_guidance.mission import Mission, load_mission, mission_file, replacement_mission
from auv_guidance.parameters import PLANNER_PARAMETERS, parse_command_schedule
from auv_guidance.tracker import WaypointTracker

PLANNER_SPECS = spec_table(PLANNER_PARAMETERS)
MISSION_REPLACE = "mission/replace"
STATUS_LEVEL = {"active": DiagnosticStatus.OK, "completed": DiagnosticStatus.OK, "paused": DiagnosticStatus.WARN,
                "holding": DiagnosticStatus.WARN, "surfacing": DiagnosticStatus.ERROR,
                "aborted": DiagnosticStatus.ERROR}
TRIP_LEVEL = {"WARN": DiagnosticStatus.WARN, "ERROR": DiagnosticStatus.ERROR}


def mission_path(mission: Mission, map_frame: str = MAP_FRAME, t_ns: int = 0) -> Path:
    """The mission's way-points as a Path in map ENU, stamped when it takes effect (0: the start)."""
    path = Path()
    path.header.stamp = time_msg(t_ns)
    path.header.frame_id = map_frame
    for wp in mission.waypoints:
        pose = PoseStamped()
        pose.header = path.header
        x, y, z = frames.ned_to_enu([wp.north, wp.east, wp.depth])
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = float(x), float(y), float(z)
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


def latest_until(reports: list[tuple[int, object]], limit_ns: int) -> tuple[object | None, list[tuple[int, object]]]:
    """The value of the newest (stamp, value) report stamped ≤ limit_ns, and the reports still to keep."""
    due = sorted((r for r in reports if r[0] <= limit_ns), key=lambda r: r[0])
    later = [r for r in reports if r[0] > limit_ns]
    if not due:
        return None, later
    return due[-1][1], [due[-1], *later]


class PlannerNode(GraphNode):
    def __init__(self) -> None:
        super().__init__("planner")
        declare_from_specs(self, PLANNER_PARAMETERS)
        guard_live_parameters(self, lambda params: check_against_specs(PLANNER_SPECS, params))
        source = mission_file(self.get_parameter("mission").value)
        self.mission = load_mission(source)
        vehicle_name = self.get_parameter("vehicle").value
        self.vehicle = load_vehicle(vehicle_file(vehicle_name)) if vehicle_name else None
        # a mode the vehicle cannot fly stops start-up
        guidance = WaypointTracker(self.mission, np.zeros(3), self.vehicle)
        self.executive: MissionExecutive | None = None
        self.schedule = parse_command_schedule(self.get_parameter("command_schedule").value or [])
        self._live_commands: list[str] = []
        self._replacement: Mission | None = None
        self._estimator_reports: list[tuple[int, dict[str, int]]] = []  # (stamp, counters), stamp order
        self._saturation: list[tuple[int, bool]] = []
        self._rudder: list[tuple[int, float]] = []  # (stamp, rudder rad) off actuators/state, fin vehicles
        self.last_state = None
        self._last_covariance: np.ndarray | None = None
        self.diagnostics = Diagnostics(self)
        self.port = LockstepPort(self, self.diagnostics)
        self.current_input = bool(self.get_parameter("current_input").value)
        self.last_current: TwistWithCovarianceStamped | None = None
        self.join = StepJoin(("estimate", "current") if self.current_input else ("estimate",), self.port.step_ns)
        self.map_frame, self.base_frame = frame_ids(self)
        self.path_pub = self.create_publisher(Path, topics.MISSION_PATH, LATCHED_QOS)
        self.leg_pub = self.port.publisher(Path, topics.LEG)
        self.ref_pub = self.port.publisher(Odometry, topics.REFERENCE)
        self.status_pub = self.port.publisher(DiagnosticArray, topics.MISSION_STATUS)
        self.figures_pub = self.port.publisher(JointState, topics.MISSION_FIGURES)
        if self.get_parameter("free_running").value:
            self.estimates_in = ForwardStamps("estimate")
            self.port.subscription(Odometry, topics.ESTIMATE, self._on_odometry_free)
            if self.current_input:
                self.port.subscription(TwistWithCovarianceStamped, topics.CURRENT, self._on_current_free)
        else:
            self.port.subscription(Odometry, topics.ESTIMATE, self._on_odometry)
            if self.current_input:
                self.port.subscription(TwistWithCovarianceStamped, topics.CURRENT, self._on_current)
        self.port.waiting_for = lambda: (f"{self.port.resolve(topics.ESTIMATE)} stamped "
                                         f"{self.join.expected_ns / 1e9:.3f} s")
        for name in ("pause", "resume", "abort"):
            self.create_service(Trigger, f"~/{name}", lambda req, res, n=name: self._on_command(n, res))
        self.create_subscription(Path, MISSION_REPLACE, self._on_replace, 10)
        self.create_subscription(DiagnosticArray, topics.ESTIMATOR_HEALTH, self._on_estimator_health, LOCKSTEP_QOS)
        self.create_subscription(JointState, topics.ACTUATOR_SATURATION, self._on_saturation, LOCKSTEP_QOS)
        if guidance.uses_rudder:
            self.create_subscription(JointState, topics.ACTUATOR_STATE, self._on_actuator_state, LOCKSTEP_QOS)
        self.path_pub.publish(mission_path(self.mission, self.map_frame))
        self.get_logger().info(f"mission '{self.mission.name}' from {source}: {len(self.mission.waypoints)} way-points")

    def _on_odometry(self, msg: Odometry) -> None:
        problem = non_finite_problem(msg)
        stamp = stamp_to_ns(msg.header.stamp)
        self.port.offer(topics.ESTIMATE, stamp, msg, lambda: self.join.offer("estimate", stamp, msg, problem))
        self.port.settle(self.join, self._step)

    def _on_current(self, msg: TwistWithCovarianceStamped) -> None:
        problem = non_finite_problem(msg)
        stamp = stamp_to_ns(msg.header.stamp)
        self.port.offer(topics.CURRENT, stamp, msg, lambda: self.join.offer("current", stamp, msg, problem))
        self.port.settle(self.join, self._step)

    def _on_current_free(self, msg: TwistWithCovarianceStamped) -> None:
        """Free-running: the newest valid current is used with the next estimate."""
        if not non_finite_problem(msg):
            self.last_current = msg

    def _step(self) -> None:
        """Answer the awaited step: guidance on the step's estimate, else on the last valid one."""
        t_ns, inputs = self.join.take()
        if inputs.get("current") is not None:
            self.last_current = inputs["current"]
        if inputs["estimate"] is not None:
            self.last_state = odometry_to_nav_state(inputs["estimate"], self.last_current)
            self._last_covariance = np.array(inputs["estimate"].pose.covariance)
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
        self.last_state = odometry_to_nav_state(msg, self.last_current)
        self._last_covariance = np.array(msg.pose.covariance)
        self._answer(t_ns)

    # ---- mission control and health inputs (outside the lockstep join) ------------------------
    def _expected_state(self) -> str:
        """The mission's state once the commands already queued are applied (at the next step)."""
        state = self.executive.state if self.executive is not None else FLYING
        if self._replacement is not None:
            state = FLYING
        for name in self._live_commands:
            state = state_after(state, name)
        return state

    def _on_command(self, name: str, response: Trigger.Response) -> Trigger.Response:
        """A live pause/resume/abort: checked against the state it will meet, then queued for the next step
        boundary; a refused one is answered false with the reason, and is a reject event on /diagnostics."""
        refusal = command_refusal(self._expected_state(), name)
        if refusal:
            response.success, response.message = False, f"{name} refused: {refusal}"
            self.diagnostics.reject(f"~/{name}", refusal)
            return response
        self._live_commands.append(name)
        response.success, response.message = True, f"{name} queued for the next step"
        self.get_logger().info(f"service {name}: queued")
        return response

    def _on_replace(self, msg: Path) -> None:
        """A replacement mission: validated like a file; refused with the reason on /diagnostics."""
        points = [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in msg.poses]
        frame = msg.header.frame_id or self.map_frame
        try:
            if frame != self.map_frame:
                raise ConfigError(MISSION_REPLACE, "header.frame_id", f"must be '{self.map_frame}', got {frame!r}")
            state = self._expected_state()
            if state in ABORTING:
                raise ConfigError(MISSION_REPLACE, "poses", f"mission {state}: a replacement cannot undo an abort")
            speed = float(self.get_parameter("replacement_speed").value)
            mission = replacement_mission(self.mission, points, speed, MISSION_REPLACE)
        except ConfigError as exc:
            self.diagnostics.event(DiagnosticStatus.ERROR, f"mission replacement refused: {exc}")
            self.get_logger().error(f"mission replacement refused: {exc}")
            return
        self._replacement = mission
        self.get_logger().info(f"mission replacement accepted: {len(mission.waypoints)} way-points")

    def _on_estimator_health(self, msg: DiagnosticArray) -> None:
        """The estimator of this planner's namespace: its accepted-measurement counters (auv_common.wire)."""
        stamp = stamp_to_ns(msg.header.stamp)
        for st in msg.status:
            counts = wire.health_counts({kv.key: kv.value for kv in st.values})
            if counts:
                self._estimator_reports.append((stamp, counts))

    def _on_saturation(self, msg: JointState) -> None:
        self._saturation.append((stamp_to_ns(msg.header.stamp), any(e >= 0.5 for e in msg.effort)))

    def _on_actuator_state(self, msg: JointState) -> None:
        """A fin vehicle's actuator state names the rudder first; thruster vehicles' are ignored."""
        if msg.name and msg.name[0] == "rudder" and msg.position and np.isfinite(msg.position[0]):
            self._rudder.append((stamp_to_ns(msg.header.stamp), float(msg.position[0])))

    def _health(self, t_ns: int) -> Health:
        """The latest reports stamped ≤ t_ns − one step (see the module doc); older ones are dropped."""
        limit = t_ns - self.port.step_ns
        counts, self._estimator_reports = latest_until(self._estimator_reports, limit)
        saturated, self._saturation = latest_until(self._saturation, limit)
        rudder, self._rudder = latest_until(self._rudder, limit)
        return Health(sensor_counts=counts, saturated=saturated, rudder=rudder)

    def _due_commands(self, t_ns: int) -> list[str]:
        due = [name for when, name in self.schedule if when <= t_ns]
        self.schedule = [(when, name) for when, name in self.schedule if when > t_ns]
        live, self._live_commands = self._live_commands, []
        return due + live

    # ---- the step -------------------------------------------------------------------------------
    def _answer(self, t_ns: int) -> None:
        """Guidance on the last valid state at t_ns: the reference and mission status of one step (both modes)."""
        if self.executive is None:
            self.executive = MissionExecutive(self.mission, self.last_state.position_ned, self.vehicle)
        if self._replacement is not None:
            self.executive.replace(self._replacement)
            self.mission, self._replacement = self._replacement, None
            self.path_pub.publish(mission_path(self.mission, self.map_frame, t_ns))  # in the bag when it changed
        for name in self._due_commands(t_ns):
            self.executive.command(name)
        std = position_std_from_covariance(self._last_covariance) if self._last_covariance is not None else None
        out = self.executive.update(t_ns / 1e9, self.last_state, self._health(t_ns), std)
        self.leg_pub.publish(leg_to_path(out.leg, t_ns, self.map_frame))
        self.ref_pub.publish(reference_to_odometry(out.reference, t_ns, self.map_frame, self.base_frame))
        status = out.status
        self.figures_pub.publish(figures_to_msg({"cross_track": status.cross_track,
                                                 "along_track_to_go": status.along_track_to_go,
                                                 "distance_to_waypoint": status.distance_to_waypoint,
                                                 "position_std": std}, t_ns))
        values = {
            "leg": status.leg_index,
            "legs": status.legs,
            "cross_track": status.cross_track,
            "along_track_to_go": status.along_track_to_go,
            "distance_to_waypoint": status.distance_to_waypoint,
            "switch_reason": status.switch_reason,
            "compensation": status.compensation,
            "trips": len(self.executive.supervisor.trips),
        }
        if out.pitch is not None:
            values["pitch_reference"] = out.pitch
        if out.events:
            values["event"] = "; ".join(out.events)
        level = STATUS_LEVEL.get(out.state, DiagnosticStatus.OK)
        trips = [DiagnosticStatus(level=TRIP_LEVEL[trip.level], name=f"monitor {trip.monitor}", message=trip.message,
                                  hardware_id=self.mission.name,
                                  values=key_values({"action": trip.action, "level": trip.level, "t": trip.t}))
                 for trip in out.trips]
        self._publish_status(t_ns, level, out.state, values, trips)
        for trip in out.trips:
            self.diagnostics.event(TRIP_LEVEL[trip.level], f"monitor {trip.monitor} tripped ({trip.action}): "
                                                           f"{trip.message}")
        for event in out.events:
            self.diagnostics.event(level, f"mission: {event}")
        self.diagnostics.set_status(level, f"mission {out.state}", leg=status.leg_index,
                                    trips=len(self.executive.supervisor.trips))
        self.diagnostics.tick(t_ns)

    def _publish_waiting(self, t_ns: int) -> None:
        """Before any valid estimate: a reference at rest, so the step is still answered."""
        rest = Reference(position_ned=np.zeros(3), yaw=0.0, velocity_body=np.zeros(3))
        self.leg_pub.publish(leg_to_path(None, t_ns, self.map_frame))
        self.ref_pub.publish(reference_to_odometry(rest, t_ns, self.map_frame, self.base_frame))
        self.figures_pub.publish(figures_to_msg({}, t_ns))
        self._publish_status(t_ns, DiagnosticStatus.WARN, "waiting", {"reason": "waiting for a valid estimate"})
        self.diagnostics.set_status(DiagnosticStatus.WARN, "waiting for a valid estimate")
        self.diagnostics.tick(t_ns)

    def _publish_status(self, t_ns: int, level: bytes, state: str, values: dict,
                        extra: list[DiagnosticStatus] | None = None) -> None:
        report = DiagnosticArray()
        report.header.stamp = time_msg(t_ns)
        report.status = [
            DiagnosticStatus(level=level, name="mission", message=state, hardware_id=self.mission.name,
                             values=key_values(values)),
            *(extra or []),
        ]
        self.status_pub.publish(report)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PlannerNode, args))


if __name__ == "__main__":
    main()

"""The graph's wire conventions in one place: which standard message each topic carries, and how.

Every topic is a standard ROS message (nav_msgs, sensor_msgs, geometry_msgs, std_msgs,
diagnostic_msgs, rosgraph_msgs); what a field means on this graph is written here, once, and in
docs/wire.md. The nodes and the offline readers (report, compare, re-runs, Foxglove) build and read
messages through auv_common.ros.conversions, which follows these tables. Pure (no rclpy).

`WIRE_VERSION` counts changes of meaning on the wire. A bag recorded under another version may not
hold what a reader of this one expects; readers that depend on a convention say so by name.

  1: the active leg's course rode in the reference Odometry's twist.angular.x/y, the planner read
     the estimator's counters off /diagnostics by node name, the plotted figures were KeyValue strings.
  2: the leg on its own topic (guidance/leg), estimator health on its own namespaced topic
     (estimator/health), the figures as numbers (mission/figures).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from auv_common import topics as t

WIRE_VERSION = 2


@dataclass(frozen=True)
class Topic:
    """One topic of the graph: its message type, who publishes it, who reads it, what it carries."""

    type: str  # ROS type name, as a bag stores it ('nav_msgs/msg/Path')
    publisher: str  # the node that publishes it (or 'operator', 'recorder')
    readers: tuple[str, ...]  # the nodes that read it (lockstep join or supervision)
    meaning: str


# Relative names (auv_common.topics) resolve under the vehicle's namespace; /clock and /diagnostics are global.
TOPICS: dict[str, Topic] = {
    t.CLOCK: Topic("rosgraph_msgs/msg/Clock", "simulator", ("every node",), "sim time, one tick per step"),
    t.GROUND_TRUTH: Topic("nav_msgs/msg/Odometry", "simulator", (), "the true state (map ENU / base_link FLU)"),
    t.IMU: Topic("sensor_msgs/msg/Imu", "simulator", ("estimator",), "orientation, rate, specific force"),
    t.DVL: Topic("geometry_msgs/msg/TwistWithCovarianceStamped", "simulator", ("estimator",),
                 "bottom-track velocity, body FLU"),
    t.DVL_WATER: Topic("geometry_msgs/msg/TwistWithCovarianceStamped", "simulator", ("estimator",),
                       "water-track velocity (only a DVL that has it)"),
    t.PRESSURE: Topic("sensor_msgs/msg/FluidPressure", "simulator", ("estimator",), "absolute pressure, Pa"),
    t.USBL: Topic("geometry_msgs/msg/PoseWithCovarianceStamped", "simulator", ("estimator",),
                  "position fix in map, orientation covariance -1"),
    t.GPS: Topic("sensor_msgs/msg/NavSatFix", "simulator", ("estimator",), "fix, only at the surface"),
    t.SIM_STEP: Topic("diagnostic_msgs/msg/DiagnosticArray", "simulator", ("estimator",),
                      "the step manifest (MANIFEST_STATUS)"),
    t.ESTIMATE: Topic("nav_msgs/msg/Odometry", "estimator", ("planner", "controller"),
                      "the estimate with covariance (fin-and-propeller vehicles: the thrusters read it too)"),
    t.CURRENT: Topic("geometry_msgs/msg/TwistWithCovarianceStamped", "estimator", ("planner",),
                     "water current over ground, map ENU (only while the filter estimates it)"),
    t.ESTIMATOR_HEALTH: Topic("diagnostic_msgs/msg/DiagnosticArray", "estimator", ("planner",),
                              "the estimator's own status (HEALTH_*), namespaced"),
    t.ESTIMATOR_SET_POSE: Topic("geometry_msgs/msg/PoseWithCovarianceStamped", "operator", ("estimator",),
                                "re-initialise the filter at a pose"),
    t.MISSION_PATH: Topic("nav_msgs/msg/Path", "planner", (), "the mission's way-points, transient local"),
    t.MISSION_STATUS: Topic("diagnostic_msgs/msg/DiagnosticArray", "planner", (),
                            "state, leg, figures and trips as KeyValue text, for people"),
    t.MISSION_FIGURES: Topic("sensor_msgs/msg/JointState", "planner", (), "the figures as numbers (FIGURES)"),
    "mission/replace": Topic("nav_msgs/msg/Path", "operator", ("planner",), "a replacement mission"),
    t.REFERENCE: Topic("nav_msgs/msg/Odometry", "planner", ("controller",),
                       "desired pose in map, feed-forward twist in base_link (nothing else in it)"),
    t.LEG: Topic("nav_msgs/msg/Path", "planner", ("controller",), "the active leg (LEG_POSES)"),
    t.WRENCH: Topic("geometry_msgs/msg/WrenchStamped", "controller", ("thrusters",), "body wrench, base_link"),
    t.WRENCH_ACHIEVED: Topic("geometry_msgs/msg/WrenchStamped", "thrusters", (), "wrench of the delivered thrust"),
    t.ACTUATOR_COMMAND: Topic("sensor_msgs/msg/JointState", "thrusters", (), "commanded actuators"),
    t.ACTUATOR_SATURATION: Topic("sensor_msgs/msg/JointState", "thrusters", ("planner",),
                                 "effort 1.0 where an actuator sits on a limit"),
    t.ACTUATOR_STATE: Topic("sensor_msgs/msg/JointState", "thrusters", ("simulator", "planner"),
                            "delivered actuators (a fin vehicle's rudder first)"),
    t.DIAGNOSTICS: Topic("diagnostic_msgs/msg/DiagnosticArray", "every node", (), "each node's status and events"),
}

# ---- the step manifest (sim/step) ------------------------------------------------------------------
# One DiagnosticArray per step, stamped t_k, one status named MANIFEST_STATUS whose KeyValues map each
# flown sensor key (topics.SENSOR_TOPICS) to the stamps, in integer ns separated by spaces, of the
# samples the simulator sent for that step ('' = none). The estimator fuses exactly those
# (auv_common.lockstep.ManifestJoin), in (stamp, SENSOR_KEYS rank) order.
MANIFEST_STATUS = "sim_step"

# ---- the active leg (guidance/leg) ---------------------------------------------------------------
# nav_msgs/Path stamped t_k (the step), frame_id the map frame (REP-105, ENU). poses: the leg's start
# and end way-point, in that order (positions in map ENU, z up = -depth; orientation the leg's course,
# a yaw about z); no pose at all = no leg followed (station, homing, hold, paused, waiting). Published
# every step, before the reference of the same stamp, and joined by stamp like every lockstep input.
LEG_POSES = ("start", "end")

# ---- the figures a person plots (mission/figures) ------------------------------------------------
# sensor_msgs/JointState stamped t_k: name = FIGURES in this order, position = their values (SI units,
# NaN = not known this step, e.g. before the first estimate), velocity and effort empty. JointState is
# the standard message with a header and a labelled float64 array; Float64MultiArray has no header,
# so a bag could only log it at its arrival time and two runs would not give the same bag.
FIGURES: tuple[str, ...] = ("cross_track", "along_track_to_go", "distance_to_waypoint", "position_std")
FIGURE_MEANINGS: dict[str, str] = {
    "cross_track": "m, signed distance from the leg's line, + to the right of the course",
    "along_track_to_go": "m, along the leg to its end",
    "distance_to_waypoint": "m, 3-D distance to the leg's end way-point",
    "position_std": "m, the estimate's horizontal sigma sqrt(max(P_NN, P_EE))",
}

# ---- estimator health (estimator/health) ---------------------------------------------------------
# diagnostic_msgs/DiagnosticArray, relative (so /<ns>/estimator/health), published with each of the
# estimator's periodic /diagnostics reports (same stamp, once a second of sim time; not the extra
# reports events force), holding only the node's own status: name = the node's full name
# ('/auv1/estimator'), hardware_id = its namespace ('auv1'), values as on /diagnostics less the
# rejected.* counters (foreign input leaves it as in a clean run); `<sensor>` + HEALTH_ACCEPTED_SUFFIX
# counts the measurements of that sensor fused so far.
HEALTH_ACCEPTED_SUFFIX = "_accepted"

# ---- mission/status KeyValues (for people; the planner's first status) ----------------------------
MISSION_STATUS_KEYS = ("leg", "legs", "cross_track", "along_track_to_go", "distance_to_waypoint", "switch_reason",
                       "compensation", "trips", "pitch_reference", "event", "reason")


def figure_values(values: Mapping[str, float | None]) -> list[float]:
    """The figures in FIGURES order, None or absent as NaN."""
    out = []
    for name in FIGURES:
        v = values.get(name)
        out.append(math.nan if v is None else float(v))
    return out


def figures_from(names: Sequence[str], values: Sequence[float]) -> dict[str, float]:
    """{figure: value} of a mission/figures message's name and position; ValueError if it is not this version's."""
    names = tuple(names)
    if names != FIGURES or len(values) != len(FIGURES):
        raise ValueError(f"mission/figures names {list(names)} with {len(values)} values are not wire version "
                         f"{WIRE_VERSION}'s {list(FIGURES)}")
    return {n: float(v) for n, v in zip(names, values, strict=True)}


def leg_course(start_ned: Sequence[float], end_ned: Sequence[float]) -> float:
    """NED course (rad) of the leg from start to end: the same arithmetic as auv_guidance.track.Leg.course,
    so the controller's course is the planner's bit for bit; 0 (north) for a purely vertical leg."""
    dn, de = float(end_ned[0]) - float(start_ned[0]), float(end_ned[1]) - float(start_ned[1])
    length = float(math.hypot(dn, de))
    if length > 0.0:
        dn, de = dn / length, de / length
    else:
        dn, de = 1.0, 0.0
    return float(math.atan2(de, dn))


def health_counts(values: Mapping[str, str]) -> dict[str, int]:
    """The accepted-measurement counters {sensor: count} of an estimator health status's values."""
    counts = {}
    for key, value in values.items():
        if key.endswith(HEALTH_ACCEPTED_SUFFIX):
            try:
                counts[key.removesuffix(HEALTH_ACCEPTED_SUFFIX)] = int(value)
            except ValueError:
                continue
    return counts

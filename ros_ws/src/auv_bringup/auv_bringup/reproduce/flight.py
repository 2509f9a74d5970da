"""A recorded run's series, read from its bag: the ground truth and what the graph did at each step.

Every figure `auv reproduce` prints is computed from these arrays, which come only from the bag
(ground truth odometry, the planner's status and reference, the actuators, the estimate and the
estimated current, the raw USBL fixes) and the run's own copy of its mission (runs/<name>/config/mission.yaml).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auv_common import topics
from auv_common.bag import positions_ned, read_messages
from auv_common.stamps import header_ns
from auv_guidance.mission import Mission, load_mission
from auv_guidance.track import Leg


@dataclass
class Flight:
    """One run's series on the ground-truth stamps (s); planner fields are -1 / '' before its first status."""

    name: str
    run_dir: Path
    t: np.ndarray  # (n,) s
    position: np.ndarray  # (n, 3) true NED, m
    yaw: np.ndarray  # (n,) true NED yaw, rad
    leg: np.ndarray  # (n,) the planner's active leg (-1: no status yet)
    state: list[str]  # (n,) the planner's state ('active', 'completed', ...)
    switch_reason: list[str]  # (n,)
    reference: np.ndarray  # (n, 4) the planner's reference [N, E, D, yaw] (NaN where none)
    estimate: np.ndarray  # (n, 3) the estimator's NED position (NaN where none)
    velocity: np.ndarray  # (n, 3) true body velocity over ground (FRD), m/s
    estimate_velocity: np.ndarray  # (n, 3) the estimator's body velocity (FRD), m/s (NaN where none)
    current_ned: np.ndarray  # (3,) the scenario's constant current, NED m/s (zeros: none or not constant)
    saturated: np.ndarray  # (n,) a thruster on a limit (False on fin vehicles)
    command_t: np.ndarray  # (m,) s, stamps of actuators/command
    command_position: np.ndarray  # (m, k) the command's `position` (fins: rad; thrusters: PWM us)
    usbl_t: np.ndarray  # (u,) s
    usbl: np.ndarray  # (u, 3) raw USBL fixes, NED m
    mission: Mission
    legs: list[Leg]  # leg 0 from where the planner started it (its guidance/leg; else the truth at its first status)
    # (n, 3) the estimator's water current, NED m/s (NaN where none); (0, 3) when the run estimated none
    current_estimate: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def completed_at(self) -> float | None:
        done = [i for i, s in enumerate(self.state) if s == "completed"]
        return float(self.t[done[0]]) if done else None

    def first_index_of_leg(self, leg: int) -> int | None:
        hits = np.flatnonzero(self.leg >= leg)
        return int(hits[0]) if hits.size else None


def _yaw_from_odometry(msg) -> float:  # noqa: ANN001 - nav_msgs/Odometry
    from auv_common.ros.conversions import odometry_to_nav_state
    from auv_common.rotations import euler_from_quaternion

    return float(euler_from_quaternion(odometry_to_nav_state(msg).quaternion)[2])


def _current_ned(scenario: Path) -> np.ndarray:
    """The run's constant current (map ENU in its scenario.yaml) in NED; zeros when none or not constant."""
    import yaml

    try:
        current = (yaml.safe_load(scenario.read_text()) or {}).get("environment", {}).get("current") or {}
    except (OSError, yaml.YAMLError):
        return np.zeros(3)
    if current.get("type") != "constant":
        return np.zeros(3)
    east, north, up = (float(v) for v in current.get("velocity", (0.0, 0.0, 0.0)))
    return np.array([north, east, -up])


def _planner_start(leg_msgs: list) -> np.ndarray | None:
    """NED start of leg 0 as the planner flies it (its first guidance/leg Path), or None without one.

    The planner starts leg 0 at the estimate of its first step, not at the truth: the figures measure the
    true vehicle against the line it was sent along (a 7.9 cm first-fix offset tilts F4's 750 m leg by
    0.009 L where the vehicle is at 150 s)."""
    for m in sorted(leg_msgs, key=header_ns):
        if len(m.poses) == 2:
            p = m.poses[0].pose.position
            return np.array([p.y, p.x, -p.z])  # map ENU -> NED
    return None


def read_flight(run_dir: Path, namespace: str = topics.DEFAULT_NAMESPACE) -> Flight:
    """The series of the run in `run_dir` (its bag/ and config/mission.yaml)."""
    from auv_common.ros.conversions import current_from_msg, odometry_to_nav_state, odometry_to_reference

    run_dir = Path(run_dir)
    bag = run_dir / "bag"
    names = {key: topics.resolve(t, namespace) for key, t in (
        ("truth", topics.GROUND_TRUTH), ("status", topics.MISSION_STATUS), ("ref", topics.REFERENCE),
        ("estimate", topics.ESTIMATE), ("sat", topics.ACTUATOR_SATURATION), ("command", topics.ACTUATOR_COMMAND),
        ("usbl", topics.USBL), ("current", topics.CURRENT), ("leg", topics.LEG))}
    data = read_messages(bag, names.values())
    truth_msgs = sorted(data[names["truth"]], key=header_ns)
    stamps = [header_ns(m) for m in truth_msgs]
    index = {s: i for i, s in enumerate(stamps)}
    n = len(stamps)
    truth = positions_ned(truth_msgs)
    position = np.array([truth[s] for s in stamps]) if n else np.zeros((0, 3))
    yaw = np.array([_yaw_from_odometry(m) for m in truth_msgs])
    velocity = np.array([odometry_to_nav_state(m).velocity_body[:3] for m in truth_msgs]) if n else np.zeros((0, 3))
    leg = np.full(n, -1, dtype=int)
    state, reason = [""] * n, [""] * n
    for m in data[names["status"]]:
        i = index.get(header_ns(m))
        if i is None:
            continue
        values = {kv.key: kv.value for kv in m.status[0].values}
        state[i] = m.status[0].message
        if "leg" in values:
            leg[i] = int(values["leg"])
            reason[i] = values.get("switch_reason", "")
    reference = np.full((n, 4), np.nan)
    for m in data[names["ref"]]:
        i = index.get(header_ns(m))
        if i is not None:
            r = odometry_to_reference(m)
            reference[i] = (*r.position_ned, r.yaw)
    estimate = np.full((n, 3), np.nan)
    estimate_velocity = np.full((n, 3), np.nan)
    for m in data[names["estimate"]]:
        i = index.get(header_ns(m))
        if i is not None:
            nav = odometry_to_nav_state(m)
            estimate[i], estimate_velocity[i] = nav.position_ned, nav.velocity_body[:3]
    saturated = np.zeros(n, dtype=bool)
    for m in data[names["sat"]]:
        i = index.get(header_ns(m))
        if i is not None:
            saturated[i] = any(v > 0.5 for v in m.effort)
    current_estimate = np.full((n, 3), np.nan) if data.get(names["current"]) else np.zeros((0, 3))
    for m in data.get(names["current"], []):
        i = index.get(header_ns(m))
        if i is not None:
            current_estimate[i] = current_from_msg(m)
    commands = sorted(data[names["command"]], key=header_ns)
    command_t = np.array([header_ns(m) / 1e9 for m in commands])
    command_position = np.array([list(m.position) for m in commands], dtype=float) if commands else np.zeros((0, 0))
    fixes = sorted(data[names["usbl"]], key=header_ns)
    usbl_t = np.array([header_ns(m) / 1e9 for m in fixes])
    usbl = np.array([[m.pose.pose.position.y, m.pose.pose.position.x, -m.pose.pose.position.z] for m in fixes]) \
        if fixes else np.zeros((0, 3))  # map ENU -> NED
    mission = load_mission(run_dir / "config" / "mission.yaml")
    first = np.flatnonzero(leg >= 0)
    start = _planner_start(data.get(names["leg"], []))
    if start is None:
        start = position[first[0]] if first.size else (position[0] if n else np.zeros(3))
    points = [np.asarray(start, float)] + [w.position_ned for w in mission.waypoints]
    legs = [Leg(points[i], points[i + 1]) for i in range(len(points) - 1)]
    current = _current_ned(run_dir / "config" / "scenario.yaml")
    return Flight(run_dir.name, run_dir, np.array(stamps) / 1e9, position, yaw, leg, state, reason, reference,
                  estimate, velocity, estimate_velocity, current, saturated, command_t, command_position, usbl_t,
                  usbl, mission, legs, current_estimate)

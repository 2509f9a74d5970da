"""The way-point tracker, a pure core: leg after leg, a line-of-sight reference and four leg-switching modes.

Legs: leg 0 runs from the vehicle's position at mission start to way-point 0, leg i from
way-point i−1 to way-point i. On each leg (Fossen's LOS, signs of track.py, e > 0 = right):

    ψ_d = χ − atan(e / Δ)                         χ = leg course, Δ = mission.lookahead

Reference: position = closest point on the leg, depth interpolated linearly along the leg (a
glide, so a 2 m descent over a 10 m approach never asks the depth loop for a step); yaw = ψ_d;
velocity_body = [u, 0, 0] with u = leg speed · max(0, cos(ψ_d − ψ)), so a hovering vehicle
turns in place when the heading error exceeds 90°, and u ramps down (to ≥ 20 %) within
`slow_down_distance` of a way-point where it must stop (the last one, or one followed by a
vertical leg), so the hold does not overshoot. A fin-and-propeller vehicle (an nps_auv2
description), which cannot turn in place or hover, is sent the leg speed itself on a leg (its
laws hold it: cross_track_sliding_mode.py). Feed-forward w and yaw_rate are 0.

Vertical ("station") legs, horizontally no longer than the acceptance radius (typically the
first dive from the surface): hold the way-point's horizontal position, go to its depth, face the
next leg's course so the turn is done in place during the dive; they end on 3-D arrival. A
vehicle outside the capture circle of a station way-point, or past the final way-point, homes on
it (yaw = bearing to it, slowed surge, zero while facing away) instead of following the leg.
A way-point marked `station` makes its leg a station leg at any length and is never homed on:
the reference is the way-point itself from the leg's start (a step, as station keeping is posed:
Song & Arshad 2016), at the way-point's `yaw` when it gives one.

Heading law: mission.guidance.law (heading_laws.py: los, ilos, alos), with the lookahead scaled by
the leg's speed when guidance.lookahead_time > 0; the law's integrator is reset at every switch.
ILOS and ALOS feed the estimated current's crab angle forward when the state carries one
(NavState.current_ned), at the water speed the leg asks for (its speed times the slow-down factor).

Switching, checked every update: the mission's switching rule (switching.py, a registry of rule
objects: capture line, acceptance circle, slip radius, predicted next-leg cross-track, Chism's target
distance and leading-track monitor), which receives the active leg, the next leg to steer along and
the vehicle's motion (switching_rule.Motion). The tracker's own rules are those of every mode: a
station leg ends on 3-D arrival ("station"), the last way-point completes on 3-D arrival unless the
rule says it completes along-track (`finish_to_go`, Chism's 0.1 ft). The reference carries the leg
course (Reference.course) for the cross-track laws in every mode.

End: at the last way-point, end_action "hold" completes when the vehicle is within
acceptance_radius horizontally and depth_acceptance vertically; the reference then holds the
way-point at zero velocity and the last yaw reference. Pure and deterministic: `t` only stamps
the switch log; no wall time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.rotations import euler_from_quaternion, rotation_matrix
from auv_guidance.heading_laws import HeadingLaw, crab_angle, lookahead, pitch_reference
from auv_guidance.mission import Mission
from auv_guidance.predicted_cross_track import predicted_cross_track
from auv_guidance.switching import make_rule
from auv_guidance.switching_rule import Motion
from auv_guidance.track import Leg

__all__ = ["GuidanceOutput", "WaypointTracker", "MissionStatus", "SwitchEvent", "los_heading", "predicted_cross_track"]

MIN_SPEED_FRACTION = 0.2  # surge floor inside the slow-down zone, so the way-point is reached


@dataclass(frozen=True)
class MissionStatus:
    """Progress for the status topic. distance_to_waypoint is 3-D; cross_track > 0 = right."""

    state: str  # "active" | "completed"
    leg_index: int
    legs: int
    cross_track: float
    along_track_to_go: float
    distance_to_waypoint: float
    switch_reason: str
    compensation: float = 0.0  # rad: the heading law's current-compensation (ALOS β̂, ILOS atan(κ y_i/Δ))


@dataclass(frozen=True)
class GuidanceOutput:
    """What one update hands the controller (reference) and the status topic (status)."""

    reference: Reference
    status: MissionStatus
    pitch: float | None = None  # rad, nose up: the pitch reference when guidance.vertical is "pitch"


@dataclass(frozen=True)
class SwitchEvent:
    """One leg switch (or the completion), for logs and post-run figures."""

    t: float
    from_leg: int
    position_ned: np.ndarray
    along_track_to_go: float
    reason: str


class WaypointTracker:
    """Flies `mission` from `start_position_ned`; call `update` once per navigation estimate."""

    def __init__(self, mission: Mission, start_position_ned: np.ndarray, vehicle: object = None) -> None:
        self.mission = mission
        self._rule = make_rule(mission, vehicle)  # a mode the vehicle cannot fly raises ValueError here
        points = [np.asarray(start_position_ned, dtype=float).reshape(3)]
        points += [wp.position_ned for wp in mission.waypoints]
        self.legs: list[Leg] = [Leg(a, b) for a, b in zip(points[:-1], points[1:], strict=True)]
        self.leg_index = 0
        self.completed = False
        self.switch_log: list[SwitchEvent] = []
        self._reason = ""
        self._hold_yaw: float | None = None
        self._last_yaw_ref: float | None = None
        # A fin-and-propeller vehicle cannot turn in place: on a leg it is sent the leg's speed.
        self._turns_in_place = vehicle is None or vehicle.turns_in_place
        self._law = HeadingLaw(mission.guidance)
        self._last_t: float | None = None
        self._dt = 0.0
        self._delta = mission.lookahead  # the lookahead of the last LOS step (scaled with speed)
        self._rule.start_leg(self.legs[0], points[0])

    # ---- public -------------------------------------------------------------------------------
    @property
    def uses_rudder(self) -> bool:
        """The switching rule reads the rudder flown (`update(..., rudder=)`)."""
        return self._rule.uses_rudder

    def update(self, t: float, state: NavState, rudder: float | None = None) -> GuidanceOutput:
        """One guidance step: maybe switch leg, then the reference and status for this state.

        rudder: the rudder (rad) the vehicle held over the last step, when known (the actuation's
        command); the leading-track monitor's current observer needs it (leading_track.py).
        """
        kin = _kinematics(state, t, rudder)
        if self._last_yaw_ref is None:
            self._last_yaw_ref = kin.yaw
        if not self.completed:
            self._rule.begin_step(kin)
            self._advance(t, kin)
        self._dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        reference = self._hold_reference() if self.completed else self._reference(kin)
        if not self.completed:
            self._rule.end_step(kin, self.legs[self.leg_index], self.leg_index)
        self._last_yaw_ref = reference.yaw
        pitch = None
        if self.mission.guidance.vertical == "pitch":
            g = self.mission.guidance
            pitch = pitch_reference(self.legs[self.leg_index], kin.position, g.vertical_lookahead, g.max_pitch)
        return GuidanceOutput(reference, self._status(kin), pitch)

    def skip_leg(self, t: float, position_ned: np.ndarray) -> None:
        """Give up the current way-point (a supervision action): on to the next leg, or complete."""
        if self.completed:
            return
        p = np.asarray(position_ned, dtype=float)
        leg = self.legs[self.leg_index]
        self.switch_log.append(SwitchEvent(t, self.leg_index, p.copy(), leg.to_go(p), "skipped"))
        self._reason = "skipped"
        if self.leg_index == len(self.legs) - 1:
            self.completed = True
            self._hold_yaw = self._last_yaw_ref
        else:
            self.leg_index += 1
            self._start_leg(p)

    def restart_clock(self) -> None:
        """After a pause or hold: the next update integrates nothing over the time not flown."""
        self._last_t = None

    def status_of(self, state: NavState) -> MissionStatus:
        """The progress on the current leg for a state, without stepping the guidance."""
        return self._status(_kinematics(state))

    def _start_leg(self, p: np.ndarray) -> None:
        self._law.reset()
        self._rule.start_leg(self.legs[self.leg_index], p)

    def is_station_leg(self, index: int) -> bool:
        """A leg too short horizontally to steer along, or to a `station` way-point: flown as a move to its end."""
        return self.legs[index].length <= self.mission.acceptance_radius or self.mission.waypoints[index].station

    # ---- switching ----------------------------------------------------------------------------
    def _advance(self, t: float, kin: Motion) -> None:
        while not self.completed:
            reason = self._switch_reason(kin)
            if reason is None:
                return
            leg = self.legs[self.leg_index]
            self.switch_log.append(SwitchEvent(t, self.leg_index, kin.position.copy(), leg.to_go(kin.position), reason))
            self._reason = reason
            if reason == "completed":
                self.completed = True
                self._hold_yaw = self._last_yaw_ref
            else:
                self.leg_index += 1
                self._start_leg(kin.position)

    def _switch_reason(self, kin: Motion) -> str | None:
        i = self.leg_index
        leg = self.legs[i]
        last = i == len(self.legs) - 1
        station = self.is_station_leg(i)
        if last and not station and self._rule.finish_to_go is not None:
            return "completed" if leg.to_go(kin.position) <= self._rule.finish_to_go else None
        upcoming = None if last or self.is_station_leg(i + 1) else self.legs[i + 1]
        self._rule.observe(leg, upcoming, kin)
        if last or station:
            if not self._arrived_3d(leg, kin.position):
                return None
            return "completed" if last else "station"
        return self._rule.reason(leg, upcoming, kin)

    def _arrived_3d(self, leg: Leg, p: np.ndarray) -> bool:
        return (
            _horizontal_distance(leg.end, p) <= self.mission.acceptance_radius
            and abs(leg.end[2] - p[2]) <= self.mission.depth_acceptance
        )

    # ---- references ---------------------------------------------------------------------------
    def _reference(self, kin: Motion) -> Reference:
        i = self.leg_index
        leg = self.legs[i]
        p = kin.position
        speed = self.mission.waypoints[i].speed
        last = i == len(self.legs) - 1
        if self.is_station_leg(i):
            return self._station_reference(i, kin, speed)
        if last and leg.to_go(p) <= 0.0:
            return self._homing_reference(leg.end, kin, speed, self._last_yaw_ref)
        delta = lookahead(self.mission.guidance, self.mission.lookahead, speed)
        self._delta = delta
        slow = self._slow_factor(i, p) if self._turns_in_place else 1.0  # a fin vehicle holds the leg speed
        crab = None
        if kin.current_ned is not None and self._law.uses_feed_forward:
            crab = crab_angle(leg.course, kin.current_ned, speed * slow, self.mission.guidance.max_compensation)
        yaw = self._law.heading(leg.course, leg.cross_track(p), delta, self._dt, crab)
        surge = speed * slow * max(0.0, math.cos(wrap_angle(yaw - kin.yaw))) if self._turns_in_place else speed
        return Reference(position_ned=leg.closest_point(p), yaw=yaw, velocity_body=np.array([surge, 0.0, 0.0]),
                         course=leg.course)

    def _station_reference(self, i: int, kin: Motion, speed: float) -> Reference:
        leg = self.legs[i]
        waypoint = self.mission.waypoints[i]
        if not waypoint.station and _horizontal_distance(leg.end, kin.position) > self.mission.acceptance_radius:
            return self._homing_reference(leg.end, kin, speed, self._last_yaw_ref)
        later = [j for j in range(i + 1, len(self.legs)) if not self.is_station_leg(j)]
        yaw = self.legs[later[0]].course if later else self._last_yaw_ref
        if waypoint.yaw is not None:
            yaw = waypoint.yaw
        return Reference(position_ned=leg.end.copy(), yaw=yaw, velocity_body=np.zeros(3))

    def _homing_reference(self, target: np.ndarray, kin: Motion, speed: float, yaw_default: float) -> Reference:
        """Pure pursuit of a way-point the vehicle is off or past: turn in place, then creep back."""
        delta = target[:2] - kin.position[:2]
        distance = float(np.hypot(delta[0], delta[1]))
        yaw = float(math.atan2(delta[1], delta[0])) if distance > 1e-9 else yaw_default
        slow = max(MIN_SPEED_FRACTION, min(1.0, distance / max(self.mission.slow_down_distance, 1e-9)))
        surge = speed * slow * max(0.0, math.cos(wrap_angle(yaw - kin.yaw)))
        return Reference(position_ned=target.copy(), yaw=yaw, velocity_body=np.array([surge, 0.0, 0.0]))

    def _hold_reference(self) -> Reference:
        target = self.legs[-1].end
        yaw = self._hold_yaw if self._hold_yaw is not None else 0.0
        return Reference(position_ned=target.copy(), yaw=yaw, velocity_body=np.zeros(3))

    def _slow_factor(self, i: int, p: np.ndarray) -> float:
        """Ramp-down before a way-point where the vehicle must stop (the last, or before a dive)."""
        stops = i == len(self.legs) - 1 or self.is_station_leg(i + 1)
        if not stops or self.mission.slow_down_distance <= 0.0:
            return 1.0
        distance = _horizontal_distance(self.legs[i].end, p)
        return max(MIN_SPEED_FRACTION, min(1.0, distance / self.mission.slow_down_distance))

    def _status(self, kin: Motion) -> MissionStatus:
        leg = self.legs[self.leg_index]
        p = kin.position
        return MissionStatus(
            state="completed" if self.completed else "active",
            leg_index=self.leg_index,
            legs=len(self.legs),
            cross_track=leg.cross_track(p) if leg.length > 0.0 else 0.0,
            along_track_to_go=leg.to_go(p),
            distance_to_waypoint=float(np.linalg.norm(leg.end - p)),
            switch_reason=self._reason,
            compensation=self._law.compensation_angle(self._delta),
        )


def los_heading(leg: Leg, p: np.ndarray, lookahead: float) -> float:
    """Fossen's LOS heading ψ_d = χ − atan(e/Δ): a vehicle right of the track is steered left."""
    return wrap_angle(leg.course - math.atan(leg.cross_track(p) / lookahead))


def _kinematics(state: NavState, t: float = 0.0, rudder: float | None = None) -> Motion:
    q = np.asarray(state.quaternion, dtype=float)
    nu = np.asarray(state.velocity_body, dtype=float)
    _, _, yaw = euler_from_quaternion(q)
    velocity_ned = rotation_matrix(q) @ nu[:3]
    current = getattr(state, "current_ned", None)
    current = None if current is None else np.asarray(current, dtype=float)
    if current is not None and not np.all(np.isfinite(current)):
        current = None
    return Motion(np.asarray(state.position_ned, dtype=float).copy(), yaw, velocity_ned, float(nu[5]), current,
                  state=state, t=t, rudder=rudder)


def _horizontal_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(math.hypot(a[0] - b[0], a[1] - b[1]))

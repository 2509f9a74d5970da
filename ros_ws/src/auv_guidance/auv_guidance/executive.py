"""Mission executive: guidance + supervision + commands (pause, resume, abort, replace), pure.

The planner node holds one MissionExecutive and calls `update` once per step. States:

  * "active": the way-point tracker flies the legs (tracker.py); monitors watch (supervision.py);
  * "paused" (command pause) / "holding" (a monitor's hold action): station where it began, heading
    kept; the surge reference brakes from its last value at BRAKE_DECELERATION along the heading
    (a stop of u²/2a, 1.25 m from 0.5 m/s) instead of stepping to zero: a step to a standstill
    saturates the iBubble's thrusters and, in the graph, made the EKF lose the position by 5 m;
    "resume" returns to "active" on the same leg, its surge reference ramping up at the same rate;
  * "surfacing" (command abort or a monitor's surface action): the horizontal position and heading
    of the abort are held while the depth reference rises at supervision.surface_rate (with the
    matching heave feed-forward) up to surface_depth; then "aborted", held at the surface;
  * "completed": the guidance's final hold.

A monitor's "skip" action abandons the current way-point (WaypointTracker.skip_leg). Commands are
applied at the step they are given for (the planner queues live service calls to the next step
boundary and the `command_schedule` ones to their sim time), so a lockstep run stays reproducible.
Replacement missions start a new WaypointTracker from the current position; the old mission's switch
log and trips are kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.rotations import euler_from_quaternion
from auv_guidance.mission import Mission
from auv_guidance.supervision import MonitorInputs, Supervisor, Trip
from auv_guidance.tracker import GuidanceOutput, MissionStatus, WaypointTracker

COMMANDS = ("pause", "resume", "abort")
FLYING = "active"
BRAKE_DECELERATION = 0.1  # m/s²: a pause or hold brakes the surge reference at this rate, not in one step


@dataclass(frozen=True)
class Health:
    """Inputs of the monitors that do not come from the estimate itself (None = not known)."""

    sensor_counts: dict[str, int] | None = None
    saturated: bool | None = None
    rudder: float | None = None  # rad: the rudder held over the last step (leading-track monitor's observer)


@dataclass
class ExecutiveOutput:
    reference: Reference
    state: str
    status: MissionStatus
    trips: list[Trip] = field(default_factory=list)
    events: list[str] = field(default_factory=list)  # what changed this step (commands, actions)
    pitch: float | None = None
    # (start, end) NED of the leg the reference follows (the one whose course it carries), else None
    leg: tuple[np.ndarray, np.ndarray] | None = None


STOPPED = ("paused", "holding")
ABORTING = ("surfacing", "aborted")  # no command changes these (an abort cannot be undone)


def command_refusal(state: str, name: str) -> str:
    """Why the operator's `name` cannot be applied to a mission in `state`, or '' (the Trigger answer).

    A completed mission holds at its last way-point: pause and resume are refused, abort still surfaces it.
    """
    if name not in COMMANDS:
        return f"unknown command {name!r}, known: {list(COMMANDS)}"
    if state in ABORTING:
        return f"mission {state}: an abort cannot be undone or repeated"
    if state == "completed" and name != "abort":
        return f"mission completed: nothing to {name} (abort still surfaces the vehicle)"
    if name == "pause" and state != FLYING:
        return f"mission {state}, not {FLYING}: nothing to pause"
    if name == "resume" and state not in STOPPED:
        return f"mission {state}, not paused: nothing to resume"
    return ""


def state_after(state: str, name: str) -> str:
    """The state an accepted command leaves the mission in (as MissionExecutive._apply will)."""
    return {"pause": "paused", "resume": FLYING, "abort": "surfacing"}[name]


class MissionExecutive:
    def __init__(self, mission: Mission, start_position_ned: np.ndarray, vehicle: object = None) -> None:
        self.mission = mission
        self.vehicle = vehicle  # the vehicle description, for Chism's leading_track rule (leading_track.py)
        self.guidance = WaypointTracker(mission, start_position_ned, vehicle)
        self.supervisor = Supervisor(mission.supervision)
        self.state = FLYING
        self._hold: tuple[np.ndarray, float, float, float] | None = None  # (position, yaw, surge, t) at the stop
        self._last_surge = 0.0
        self._ramp_from: float | None = None  # t of the last step while resuming: surge ramps up from rest
        self._surface_from: tuple[float, float] | None = None  # (t, depth) where the ascent began
        self._pending: list[str] = []
        self._replacement: Mission | None = None
        self.events: list[tuple[float, str]] = []

    # ---- commands ---------------------------------------------------------------------------
    def command(self, name: str) -> str:
        """Queue pause / resume / abort for the next update; '' if accepted, else why not."""
        if name not in COMMANDS:
            return f"unknown command {name!r}, known: {list(COMMANDS)}"
        self._pending.append(name)
        return ""

    def replace(self, mission: Mission) -> None:
        """Fly `mission` from the next update on, from wherever the vehicle then is."""
        self._replacement = mission

    # ---- step -------------------------------------------------------------------------------
    def update(self, t: float, state: NavState, health: Health = Health(),
               position_std: float | None = None) -> ExecutiveOutput:
        events: list[str] = []
        p = np.asarray(state.position_ned, dtype=float)
        yaw = float(euler_from_quaternion(np.asarray(state.quaternion, dtype=float))[2])
        if self._replacement is not None:
            self.mission, self._replacement = self._replacement, None
            self.guidance = WaypointTracker(self.mission, p, self.vehicle)
            self.state = FLYING
            self._hold = None
            events.append(f"mission replaced by '{self.mission.name}' ({len(self.mission.waypoints)} way-points)")
        for name in self._pending:
            events.extend(self._apply(t, name, p, yaw))
        self._pending = []
        trips: list[Trip] = []
        out: GuidanceOutput | None = None
        followed = None  # the leg guidance steered on this step (before a trip's skip moves on)
        if self.state == FLYING:
            out = self.guidance.update(t, state, health.rudder)
            followed = self.guidance.legs[self.guidance.leg_index]
            if out.status.state == "completed":
                self.state = "completed"
            else:
                inputs = MonitorInputs(cross_track=out.status.cross_track, to_go=self._progress_measure(out.status),
                                       leg_index=out.status.leg_index, depth=float(p[2]), position_std=position_std,
                                       sensor_counts=health.sensor_counts, saturated=health.saturated)
                trips = self.supervisor.update(t, inputs)
                for trip in trips:
                    events.extend(self._act(t, trip, p, yaw))
        elif self.state == "completed":
            out = self.guidance.update(t, state, health.rudder)
            followed = self.guidance.legs[self.guidance.leg_index]
        else:
            self.supervisor.suspend()
        if out is not None and self.state in (FLYING, "completed"):
            reference, status, pitch = self._ramped(t, out.reference), out.status, out.pitch
        else:
            reference, pitch = self._held_reference(t), None
            status = self.guidance.status_of(state)
        self._last_surge = float(reference.velocity_body[0])
        self.events.extend((t, e) for e in events)
        leg = (followed.start.copy(), followed.end.copy()) if followed is not None and reference.course is not None \
            else None
        return ExecutiveOutput(reference, self.state, status, trips, events, pitch, leg)

    # ---- internals --------------------------------------------------------------------------
    def _apply(self, t: float, name: str, p: np.ndarray, yaw: float) -> list[str]:
        if name == "pause":
            if self.state != FLYING:
                return [f"pause ignored: mission {self.state}"]
            self._hold, self.state = self._stop(t, p, yaw), "paused"
            return ["paused: holding station"]
        if name == "resume":
            if self.state not in ("paused", "holding"):
                return [f"resume ignored: mission {self.state}"]
            self.state, self._hold = FLYING, None
            self.guidance.restart_clock()
            self._ramp_from = t
            return ["resumed"]
        return self._abort(t, p, yaw, "abort commanded")

    def _abort(self, t: float, p: np.ndarray, yaw: float, why: str) -> list[str]:
        if self.state in ("surfacing", "aborted"):
            return []
        if self._hold is None or self.state not in ("paused", "holding"):
            self._hold = self._stop(t, p, yaw)
        self._surface_from = (t, float(p[2]))
        self.state = "surfacing"
        return [f"{why}: surfacing at {self.mission.supervision.surface_rate:g} m/s"]

    def _act(self, t: float, trip: Trip, p: np.ndarray, yaw: float) -> list[str]:
        if trip.action == "hold":
            self._hold, self.state = self._stop(t, p, yaw), "holding"
            return [f"monitor {trip.monitor}: holding station"]
        if trip.action == "surface":
            return self._abort(t, p, yaw, f"monitor {trip.monitor}")
        if trip.action == "skip":
            leg = self.guidance.leg_index
            self.guidance.skip_leg(t, p)
            return [f"monitor {trip.monitor}: skipped way-point {leg}"]
        return []

    def _ramped(self, t: float, reference: Reference) -> Reference:
        """After a resume the surge reference rises from its last value at BRAKE_DECELERATION, not in a step."""
        if self._ramp_from is None:
            return reference
        allowed = self._last_surge + BRAKE_DECELERATION * max(0.0, t - self._ramp_from)
        self._ramp_from = t
        if reference.velocity_body[0] <= allowed:
            self._ramp_from = None
            return reference
        velocity = reference.velocity_body.copy()
        velocity[0] = allowed
        return Reference(position_ned=reference.position_ned, yaw=reference.yaw, velocity_body=velocity,
                         yaw_rate=reference.yaw_rate)

    def _stop(self, t: float, p: np.ndarray, yaw: float) -> tuple[np.ndarray, float, float, float]:
        return p.copy(), yaw, max(0.0, self._last_surge), t

    def _held_reference(self, t: float) -> Reference:
        position, yaw, u0, t_stop = self._hold
        braking = u0 / BRAKE_DECELERATION
        dt = min(max(t - t_stop, 0.0), braking)
        run = u0 * dt - 0.5 * BRAKE_DECELERATION * dt * dt  # along the heading since the stop began
        surge = u0 - BRAKE_DECELERATION * dt
        target = position + run * np.array([math.cos(yaw), math.sin(yaw), 0.0])
        heave = 0.0
        if self.state in ("surfacing", "aborted"):
            s = self.mission.supervision
            t0, z0 = self._surface_from
            goal = min(z0, s.surface_depth)
            target[2] = max(goal, z0 - s.surface_rate * (t - t0))
            if target[2] > goal:
                heave = -s.surface_rate
            elif self.state == "surfacing":
                self.state = "aborted"
        return Reference(position_ned=target, yaw=yaw, velocity_body=np.array([surge, 0.0, heave]))

    def _progress_measure(self, status: MissionStatus) -> float:
        if self.guidance.is_station_leg(status.leg_index):
            return status.distance_to_waypoint
        return status.along_track_to_go


def position_std_from_covariance(covariance: np.ndarray) -> float | None:
    """√max(P_NN, P_EE) of a 6 x 6 pose covariance (None when not finite or not positive)."""
    c = np.asarray(covariance, dtype=float).reshape(6, 6)
    north, east = float(c[0, 0]), float(c[1, 1])
    if not (math.isfinite(north) and math.isfinite(east)) or min(north, east) < 0.0:
        return None
    return math.sqrt(max(north, east))

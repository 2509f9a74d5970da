"""What a way-point switching rule is (the Protocol the tracker calls), and the capture rules the others build on.

A rule decides when the active leg ends. The tracker (tracker.py) knows nothing of any particular rule:
per guidance update it calls

    begin_step(motion)                     once, before any switching decision
    observe(leg, upcoming, motion)         at every check (one per leg the update switches through),
                                           before the tracker's own station/arrival rules
    reason(leg, upcoming, motion)          on a steered leg that is not the last: why to switch now, or None
    end_step(motion, leg, leg_index)       once, after the reference of the (new) active leg

and `start_leg(leg, p)` at every leg switch. `upcoming` is the next leg the vehicle will steer along
(None when the next leg is a vertical "station" leg or there is none). `finish_to_go` (m, or None)
says how the last steered leg completes: None = the tracker's 3-D arrival (acceptance radius and
depth acceptance); a number = when the along-track distance to go is at most that, whatever the
depth (Chism's runs end so). `uses_rudder` says the rule reads Motion.rudder (the planner then
subscribes to the actuator state).

`RuleBase` gives every hook a no-op default, so a rule writes only what it decides.

Capture rules (MOOS-IvP / ArduPilot / Fossen), for the vehicle at p on a leg ending at a way-point:
  * CaptureLine: past the vertical plane through the way-point normal to the leg (to go ≤ 0) -> "passed";
  * Acceptance: the capture line, then inside the circle of radius acceptance_radius -> "acceptance";
  * SlipRadius: acceptance, plus MOOS-IvP's slip hit: the closest approach so far within
    slip_radius and the vehicle now moving away (distance > closest + SLIP_MARGIN) -> "slip_radius".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from auv_common.nav_types import NavState
from auv_guidance.track import Leg

SLIP_MARGIN = 0.02  # m: moving away must exceed estimate jitter before a slip counts


@dataclass
class Motion:
    """The vehicle's motion at one guidance update, as the tracker and the rules see it (NED)."""

    position: np.ndarray
    yaw: float = 0.0
    velocity_ned: np.ndarray = field(default_factory=lambda: np.zeros(3))  # over ground
    yaw_rate: float = 0.0
    current_ned: np.ndarray | None = None  # the estimator's water current, when it estimates one
    state: NavState | None = None  # the whole estimate (a rule evaluating a steering law needs it)
    t: float = 0.0  # s: the update's time
    rudder: float | None = None  # rad: the rudder held over the last step, when known

    @classmethod
    def at(cls, position: np.ndarray) -> Motion:
        """A vehicle at rest at `position` (what the geometric rules need, and all a test gives them)."""
        p = np.asarray(position, dtype=float)
        return cls(p, state=NavState(position_ned=p))


class SwitchingRule(Protocol):
    """When the active leg ends (module docstring for the call order)."""

    finish_to_go: float | None
    uses_rudder: bool  # needs Motion.rudder, the rudder flown (the planner then subscribes to actuators/state)

    def start_leg(self, leg: Leg, p: np.ndarray) -> None: ...

    def begin_step(self, motion: Motion) -> None: ...

    def observe(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> None: ...

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None: ...

    def end_step(self, motion: Motion, leg: Leg, leg_index: int) -> None: ...


class RuleBase:
    """No-op hooks and the tracker's own finish (3-D arrival): a rule overrides what it decides."""

    finish_to_go: float | None = None
    uses_rudder = False

    def start_leg(self, leg: Leg, p: np.ndarray) -> None:
        return None

    def begin_step(self, motion: Motion) -> None:
        return None

    def observe(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> None:
        return None

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        return None

    def end_step(self, motion: Motion, leg: Leg, leg_index: int) -> None:
        return None


def horizontal_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(math.hypot(a[0] - b[0], a[1] - b[1]))


class CaptureLine(RuleBase):
    """Past the plane through the way-point normal to the leg."""

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        return "passed" if leg.to_go(motion.position) <= 0.0 else None


class Acceptance(CaptureLine):
    """The capture line, then the capture circle of radius acceptance_radius."""

    def __init__(self, acceptance_radius: float) -> None:
        self.acceptance_radius = acceptance_radius

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        passed = super().reason(leg, upcoming, motion)
        if passed:
            return passed
        return "acceptance" if horizontal_distance(leg.end, motion.position) <= self.acceptance_radius else None


class SlipRadius(Acceptance):
    """Acceptance, plus: closest approach so far ≤ slip_radius and now moving away."""

    def __init__(self, acceptance_radius: float, slip_radius: float) -> None:
        super().__init__(acceptance_radius)
        self.slip_radius = slip_radius
        self.closest = math.inf

    def start_leg(self, leg: Leg, p: np.ndarray) -> None:
        self.closest = horizontal_distance(leg.end, p)

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        found = super().reason(leg, upcoming, motion)
        if found:
            return found
        distance = horizontal_distance(leg.end, motion.position)
        slipped = self.closest <= self.slip_radius and distance > self.closest + SLIP_MARGIN
        self.closest = min(self.closest, distance)
        return "slip_radius" if slipped else None

"""Way-point switching rules (when a leg ends), pure, with the registry the mission's `switching` names.

Each rule answers, for the vehicle at p on a leg that ends at a way-point, the reason to switch
to the next leg now, or None. Rules are small objects because one (the slip radius) remembers the
closest approach of the leg; `start_leg` is called at every leg switch.

  * "acceptance": inside the capture circle (horizontal distance ≤ acceptance_radius) -> "acceptance",
    or past the capture line -> "passed" (so a way-point missed outside the circle is not chased);
  * "capture_line": only the capture line, the vertical plane through the way-point normal to the
    leg (along-track distance to go ≤ 0) -> "passed" (MOOS-IvP `capture_line = absolute`; ArduPilot's
    finish line; Fossen's switch with R = 0): no circle, so no early switch at the corner;
  * "slip_radius": the acceptance rules, plus MOOS-IvP's slip (non-monotonic) hit: once the closest
    approach so far is within `slip_radius` and the vehicle now moves away from the way-point
    (distance > closest + SLIP_MARGIN) -> "slip_radius". A vehicle that a current keeps outside the
    circle switches at its closest approach instead of at the line;
  * "predicted_cross_track", "target_distance", "leading_track": the acceptance rules; los.py adds
    its predicted next-leg cross-track rule, Chism's DAWAY <= d, or Chism's monitored next-leg
    rudder (chism_switching.py) respectively.

The mission schema accepts every name in SWITCHING_RULES.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np

from auv_guidance.track import Leg

SLIP_MARGIN = 0.02  # m: moving away must exceed estimate jitter before a slip counts


class SwitchingRule(Protocol):
    def start_leg(self, leg: Leg, p: np.ndarray) -> None: ...

    def reason(self, leg: Leg, p: np.ndarray) -> str | None: ...


def horizontal_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(math.hypot(a[0] - b[0], a[1] - b[1]))


class CaptureLine:
    """Past the plane through the way-point normal to the leg."""

    def start_leg(self, leg: Leg, p: np.ndarray) -> None:
        return None

    def reason(self, leg: Leg, p: np.ndarray) -> str | None:
        return "passed" if leg.to_go(p) <= 0.0 else None


class Acceptance(CaptureLine):
    """The capture line, then the capture circle of radius acceptance_radius."""

    def __init__(self, acceptance_radius: float) -> None:
        self.acceptance_radius = acceptance_radius

    def reason(self, leg: Leg, p: np.ndarray) -> str | None:
        passed = super().reason(leg, p)
        if passed:
            return passed
        return "acceptance" if horizontal_distance(leg.end, p) <= self.acceptance_radius else None


class SlipRadius(Acceptance):
    """Acceptance, plus: closest approach so far ≤ slip_radius and now moving away."""

    def __init__(self, acceptance_radius: float, slip_radius: float) -> None:
        super().__init__(acceptance_radius)
        self.slip_radius = slip_radius
        self.closest = math.inf

    def start_leg(self, leg: Leg, p: np.ndarray) -> None:
        self.closest = horizontal_distance(leg.end, p)

    def reason(self, leg: Leg, p: np.ndarray) -> str | None:
        found = super().reason(leg, p)
        if found:
            return found
        distance = horizontal_distance(leg.end, p)
        slipped = self.closest <= self.slip_radius and distance > self.closest + SLIP_MARGIN
        self.closest = min(self.closest, distance)
        return "slip_radius" if slipped else None


# name -> factory(mission) -> rule. The mission (auv_guidance.mission.Mission) gives the radii.
RuleFactory = Callable[[object], SwitchingRule]
SWITCHING_RULES: dict[str, RuleFactory] = {
    "acceptance": lambda m: Acceptance(m.acceptance_radius),
    "capture_line": lambda m: CaptureLine(),
    "slip_radius": lambda m: SlipRadius(m.acceptance_radius, m.slip_radius),
    "predicted_cross_track": lambda m: Acceptance(m.acceptance_radius),  # + los.py's kinematic rule
    "target_distance": lambda m: Acceptance(m.acceptance_radius),  # + Chism's DAWAY <= d (los.py)
    "leading_track": lambda m: Acceptance(m.acceptance_radius),  # + Chism's monitor (chism_switching.py)
}


def make_rule(mission) -> SwitchingRule:
    """The rule object of the mission's `switching` mode."""
    try:
        factory = SWITCHING_RULES[mission.switching]
    except KeyError:
        raise ValueError(f"unknown switching mode {mission.switching!r}, known: {sorted(SWITCHING_RULES)}") from None
    return factory(mission)

"""The registry of way-point switching rules: the name a mission's `switching` gives -> the rule's factory.

Every rule is a real rule object (switching_rule.py: the Protocol and the order the tracker calls it
in) that receives the next leg and the vehicle's motion, so the tracker (tracker.py) has no special case:

  * "acceptance", "capture_line", "slip_radius": the capture rules (switching_rule.py);
  * "predicted_cross_track": the kinematic next-leg cross-track rule, any vehicle (predicted_cross_track.py);
  * "target_distance", "leading_track": Chism's DAWAY ≤ d and his monitored next-leg rudder
    (leading_track.py; the second finds its steering law by name, auv_common.plugins).

A factory takes (mission, vehicle): the mission (auv_guidance.mission.Mission) gives the radii and
times, the vehicle description the model a rule may need (None: none loaded). Adding a rule is one file
plus one line here; the mission schema accepts every name registered when auv_guidance.mission is
imported (docs/swappable-parts.md).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from auv_common.registry import Registry
from auv_guidance.leading_track import LeadingTrack, TargetDistance
from auv_guidance.predicted_cross_track import PredictedCrossTrack
from auv_guidance.switching_rule import (
    SLIP_MARGIN,
    Acceptance,
    CaptureLine,
    Motion,
    RuleBase,
    SlipRadius,
    SwitchingRule,
    horizontal_distance,
)

__all__ = ["SLIP_MARGIN", "SWITCHING_RULES", "Acceptance", "CaptureLine", "Motion", "RuleBase", "RuleFactory",
           "SlipRadius", "SwitchingRule", "horizontal_distance", "make_rule"]

RuleFactory = Callable[[Any, Any], SwitchingRule]  # (mission, vehicle) -> rule
SWITCHING_RULES: Registry[RuleFactory] = Registry("switching mode", {
    "acceptance": lambda m, v: Acceptance(m.acceptance_radius),
    "capture_line": lambda m, v: CaptureLine(),
    "slip_radius": lambda m, v: SlipRadius(m.acceptance_radius, m.slip_radius),
    "predicted_cross_track": lambda m, v: PredictedCrossTrack(m.acceptance_radius, m.monitor_rate_time),
    "target_distance": lambda m, v: TargetDistance(m.acceptance_radius, m.target_distance),
    "leading_track": LeadingTrack.for_mission,
})


def make_rule(mission: Any, vehicle: Any = None) -> SwitchingRule:
    """The rule object of the mission's `switching` mode, for `vehicle`."""
    return SWITCHING_RULES.create(mission.switching, mission, vehicle)

"""Chism's two way-point switching rules, as his listings code them (Chism 1990 notes §2.3, §6.2). Pure.

* `target_distance` (Appendix A): switch when DAWAY = |XAWAY| ≤ d, XAWAY = along-track distance
  still to go on the active leg. An along-track test, not an acceptance circle.
* `leading_track` (Appendix B, "leading track control monitoring", after Koyama & Shimizu): every
  step the NEXT leg's full steering law is evaluated with the active law's gains, surface,
  k_n and φ, the vehicle's sway estimate and the global current estimate rotated onto the next
  leg (VC99 = V̂c cos β − Ûc sin β); its clamped rudder DR99 is monitored. Per step:
      first step:             DROLD = DR99, no switch
      XAWAY ≤ 0               switch (passed the way-point along-track)
      XAWAY > XT/2            no switch (monitoring only in the last half of the leg)
      DROLD·DR99 ≤ 0          switch (the monitored rudder changed sign)
      DROLD = DR99            every step
  DROLD is not reset at a switch (the listing does not); only the first step of the run seeds it.

The monitor needs the same law the controller flies: `LeadingTrackMonitor` asks the installed
steering predictor (auv_common.plugins, entry-point group `auv.steering_predictors`, provided by
auv_control as `cross_track`) for the law of the mission's `monitor_law` / `monitor_params` (which must
be the controller's), designed for the vehicle file. Guidance finds it by name and imports no control
code; the predictor owns the current estimate of the observer laws, stepped with the rudder the
vehicle flew when the caller passes it (the planner reads it off actuators/command).

Turns over 90°: Chism's method "cannot handle" them; here the monitored rudder of such a turn
stays saturated towards the new course through the last half (DR99 keeps its sign), so the rule
falls back to XAWAY ≤ 0: the turn starts at the way-point's normal line, and the active law
turns the vehicle onto the next leg from there (tests/test_sdv_switching.py measures it).

Both are switching rules (switching_rule.py) over the acceptance rules, and in both the final way-point
completes when the along-track distance to go is ≤ 0.1 ft (the listing's DAWAY < 0.1), whatever the
depth, as the thesis's runs end (`finish_to_go`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.plugins import STEERING_PREDICTORS, SteeringPredictor, load_plugin
from auv_guidance.switching_rule import Acceptance, Motion
from auv_guidance.track import Leg

__all__ = ["DEFAULT_PERIOD", "FINISH_TO_GO", "PREDICTOR", "LeadingTrack", "LeadingTrackMonitor", "TargetDistance",
           "target_distance_reached"]

DEFAULT_PERIOD = 0.1  # s: the mirror's first step, before two updates give the period
PREDICTOR = "cross_track"  # the steering predictor the rule evaluates (auv_control registers it)
FINISH_TO_GO = 0.1 * 0.3048  # m: the listing's DAWAY < 0.1 ft at the last way-point


def target_distance_reached(leg: Leg, p: np.ndarray, distance: float) -> bool:
    """Appendix A's DAWAY ≤ d, with DAWAY = |along-track distance to go|."""
    return abs(leg.to_go(p)) <= distance


def _leg_reference(leg: Leg, p: np.ndarray) -> Reference:
    return Reference(position_ned=leg.closest_point(p), yaw=leg.course, course=leg.course)


class LeadingTrackMonitor:
    """Appendix B's monitor (module docstring); `decide` once per guidance update, then `follow`."""

    def __init__(self, law: str, params: Mapping[str, Any], vehicle: Any) -> None:
        self.predictor: SteeringPredictor = load_plugin(STEERING_PREDICTORS, PREDICTOR)(law, params, vehicle)
        self._leg: int | None = None
        self.dr_old: float | None = None
        self.last_monitored = 0.0
        self._t: float | None = None

    def decide(self, state: NavState, active: Leg, nxt: Leg) -> str | None:
        """'leading_track' when the monitored rudder changed sign in the last half of the leg."""
        p = state.position_ned
        dr99 = self.predictor.rudder(state, _leg_reference(active, p), _leg_reference(nxt, p))
        self.last_monitored = dr99
        if self.dr_old is None:
            self.dr_old = dr99
            return None
        product = self.dr_old * dr99
        self.dr_old = dr99
        to_go = active.to_go(state.position_ned)
        if to_go <= 0.0:
            return "passed"
        if to_go > 0.5 * active.length:
            return None
        return "leading_track" if product <= 0.0 else None

    def held(self, rudder: float | None) -> None:
        """The rudder held over the last step (the actuation's delivered fin angle), before `decide`:
        the observer is then the controller's own (steering_predictor.py); None: measured-sway fallback."""
        self.predictor.held(rudder)

    def follow(self, t: float, state: NavState, active: Leg, leg_index: int) -> None:
        """Step the current observer on the active leg (a new leg re-initialises it, 5.25–5.28)."""
        dt = DEFAULT_PERIOD if self._t is None else max(t - self._t, 0.0)
        self._t = t
        new_leg = leg_index != self._leg
        self._leg = leg_index
        self.predictor.follow(state, _leg_reference(active, state.position_ned), new_leg, dt)


class TargetDistance(Acceptance):
    """Appendix A: the acceptance rules, then "target_distance" once DAWAY ≤ d."""

    finish_to_go = FINISH_TO_GO

    def __init__(self, acceptance_radius: float, distance: float) -> None:
        super().__init__(acceptance_radius)
        self.distance = distance

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        found = super().reason(leg, upcoming, motion)
        if found is not None:
            return found
        return "target_distance" if target_distance_reached(leg, motion.position, self.distance) else None


class LeadingTrack(Acceptance):
    """Appendix B: the monitor evaluated once per step (before the tracker's station and arrival rules, as
    the listing evaluates it every step), its switch acted on after the acceptance rules."""

    finish_to_go = FINISH_TO_GO
    uses_rudder = True  # the predictor's current observer steps with the rudder flown

    def __init__(self, acceptance_radius: float, monitor: LeadingTrackMonitor) -> None:
        super().__init__(acceptance_radius)
        self.monitor = monitor
        self._monitored = False
        self._decided: str | None = None

    @classmethod
    def for_mission(cls, mission: Any, vehicle: Any) -> LeadingTrack:
        """The rule of `mission` (its monitor law and parameters) for `vehicle`; ValueError naming why not."""
        try:
            monitor = LeadingTrackMonitor(mission.monitor_law, mission.monitor_params, vehicle)
        except ValueError as exc:
            raise ValueError(f"mission '{mission.name}': switching 'leading_track' (use "
                             f"'predicted_cross_track' for vehicles without a cross-track law): {exc}") from None
        return cls(mission.acceptance_radius, monitor)

    def begin_step(self, motion: Motion) -> None:
        self._monitored = False  # one monitor evaluation per step, even across a switch
        self.monitor.held(motion.rudder)  # the observer's last step, with the rudder held over it

    def observe(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> None:
        self._decided = None
        if not self._monitored and upcoming is not None:
            self._monitored = True
            self._decided = self.monitor.decide(motion.state, leg, upcoming)

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        found = super().reason(leg, upcoming, motion)
        return found if found is not None else self._decided

    def end_step(self, motion: Motion, leg: Leg, leg_index: int) -> None:
        self.monitor.follow(motion.t, motion.state, leg, leg_index)

"""Chism's two way-point switching rules, as his listings code them (seed 000 notes §2.3, §6.2). Pure.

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

The monitor needs the same law the controller flies: `LeadingTrackMonitor` designs the law of the
mission's `monitor_law` / `monitor_params` (which must be the controller's) for the vehicle file,
with the pure steering core of auv_control.laws.sdv_steering (shared with the controller; guidance
importing a pure control core is the price of evaluating "the next leg's full law"). Its current
estimate, for the observer laws, is Chism's observer run in the planner on the active leg (reset on
each leg as the thesis does) with the sway MEASURED rather than estimated: the listing's observer
needs the rudder the vehicle holds, which the planner does not know, and a copy fed with the
copy's own rudder is an open-loop unstable mirror (measured: from identical inputs it drifted to
2.4 ft/s of phantom current within 30 s of a lane change). Only v̂_c enters DR99 beyond the gains.

Turns over 90°: Chism's method "cannot handle" them; here the monitored rudder of such a turn
stays saturated towards the new course through the last half (DR99 keeps its sign), so the rule
falls back to XAWAY ≤ 0: the turn starts at the way-point's normal line, and the active law
turns the vehicle onto the next leg from there (tests/test_sdv_switching.py measures it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_control.laws.sdv_law import SDV_LAWS, leg_measurement, steering_from_params
from auv_control.laws.sdv_steering import CurrentObserver, SteeringCore, sliding_command
from auv_guidance.track import Leg

__all__ = ["DEFAULT_PERIOD", "LeadingTrackMonitor", "monitored_rudder", "target_distance_reached"]

DEFAULT_PERIOD = 0.1  # s: the mirror's first step, before two updates give the period


def target_distance_reached(leg: Leg, p: np.ndarray, distance: float) -> bool:
    """Appendix A's DAWAY ≤ d, with DAWAY = |along-track distance to go|."""
    return abs(leg.to_go(p)) <= distance


def _leg_reference(leg: Leg, p: np.ndarray) -> Reference:
    return Reference(position_ned=leg.closest_point(p), yaw=leg.course, course=leg.course)


def monitored_rudder(core: SteeringCore, state: NavState, active: Leg, nxt: Leg,
                     observer: CurrentObserver | None = None) -> float:
    """DR99: the next leg's law with the active gains, current estimate rotated onto the next leg."""
    here, _ = leg_measurement(state, _leg_reference(active, state.position_ned))
    there, _ = leg_measurement(state, _leg_reference(nxt, state.position_ned))
    st = core.settings
    v, ratio = there.v, None
    beta = there.course
    if observer is not None:
        north, east = observer.global_current(here)
        ratio = (east * math.cos(beta) - north * math.sin(beta)) / max(there.u, 0.1)
    elif st.variant == "compensation":
        north, east = st.known_current_ned
        ratio = (east * math.cos(beta) - north * math.sin(beta)) / max(there.u, 0.1)
    x = [there.heading_error, v, there.r, there.y] + ([0.0] if core.gains.integral else [])
    delta, _ = sliding_command(core.gains, np.array(x), st.k_n, st.phi, core.xi, ratio)
    return max(-st.rudder_limit, min(st.rudder_limit, delta))


class LeadingTrackMonitor:
    """Appendix B's monitor (module docstring); `decide` once per guidance update, then `follow`."""

    def __init__(self, law: str, params: Mapping[str, Any], vehicle: Any) -> None:
        if law not in SDV_LAWS:
            raise ValueError(f"monitor_law: '{law}' is not a cross-track steering law, known: {sorted(SDV_LAWS)}")
        cls = SDV_LAWS[law]
        resolved = cls(params, vehicle).params  # the law's own checks (names, ranges, vehicle kind)
        self.core = steering_from_params(vehicle, cls.variant, resolved, law)
        self.observer = (CurrentObserver(self.core.model, self.core.settings.observer_poles, measured_sway=True)
                         if self.core.observer is not None else None)
        self._leg: int | None = None
        self.dr_old: float | None = None
        self.last_monitored = 0.0
        self._t: float | None = None

    def decide(self, state: NavState, active: Leg, nxt: Leg) -> str | None:
        """'leading_track' when the monitored rudder changed sign in the last half of the leg."""
        dr99 = monitored_rudder(self.core, state, active, nxt, self.observer)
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

    def follow(self, t: float, state: NavState, active: Leg, leg_index: int) -> None:
        """Step the current observer on the active leg (a new leg re-initialises it, 5.25–5.28)."""
        dt = DEFAULT_PERIOD if self._t is None else max(t - self._t, 0.0)
        self._t = t
        if self.observer is None:
            return
        meas, _ = leg_measurement(state, _leg_reference(active, state.position_ned))
        if leg_index != self._leg:
            self.observer.start_leg(meas)
            self._leg = leg_index
        self.observer.step(meas, 0.0, dt)

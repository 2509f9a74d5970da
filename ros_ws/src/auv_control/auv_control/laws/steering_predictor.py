"""The cross-track sliding-mode law as a predictor for the leading-track rule (auv_common.plugins). Pure.

Registered in setup.py under `auv.steering_predictors` as `cross_track`, so guidance finds it by name.
DR99 (Chism, Appendix B): the next leg's full law with the active law's gains, surface, k_n and φ, the
vehicle's sway and the current estimate rotated onto the next leg; with the software rudder lag T_r of
Ch. VII (the shipped scenarios' noise remedy) the full law includes it, so DR99 is lagged the same way
(unlagged, navigation noise flips DR99's sign early on a shallow turn: measured, 5° switched at 3.56 L
in the graph against 2.91 L in the model). Velocities are the vehicle's through
the water, as the law's (cross_track_sliding_mode.velocity_through_water).

The current estimate, for the observer laws, is Chism's observer run on the active leg. The listing's
observer needs the rudder the vehicle holds: when the caller gives it (`follow(..., rudder=δ)`, the
planner reads it off the actuation's command topic, one step old in lockstep), the monitor's observer is
the controller's own, stepped with the same measurements and the same rudder one step later, so its
v̂ and v̂_c are the controller's (a copy fed with its OWN rudder would be an open-loop unstable mirror:
measured, from identical inputs it drifted to 2.4 ft/s of phantom current within 30 s of a lane change).
Without the rudder it falls back to the sway MEASURED (the v_c channel alone). With the estimator's
current in the state (NavState.current_ned), DR99 takes v_c from it, as the controller's law then does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_control.laws.cross_track_sliding_mode import CROSS_TRACK_LAWS, leg_measurement, steering_from_params
from auv_control.laws.cross_track_steering import CURRENT_VARIANTS, CurrentObserver, LegMeasurement, sliding_command


class CrossTrackPredictor:
    """SteeringPredictor of the sdv_* cross-track laws, designed for the vehicle as the controller designs them."""

    def __init__(self, law: str, params: Mapping[str, Any], vehicle: Any) -> None:
        if law not in CROSS_TRACK_LAWS:
            raise ValueError(f"monitor_law: '{law}' is not a cross-track steering law, "
                             f"known: {sorted(CROSS_TRACK_LAWS)}")
        cls = CROSS_TRACK_LAWS[law]
        resolved = cls(params, vehicle).params  # the law's own checks (names, ranges, vehicle kind)
        self.core = steering_from_params(vehicle, cls.variant, resolved, law)
        self.observer = (CurrentObserver(self.core.model, self.core.settings.observer_poles, measured_sway=True)
                         if self.core.observer is not None else None)
        self._pending: tuple[LegMeasurement, float] | None = None  # the last step's measurement, awaiting δ
        self._lagged: float | None = None  # DR99 through the law's software rudder lag T_r (when T_r > 0)
        self._dt = 0.1  # s: the monitor's step, from follow()

    def rudder(self, state: NavState, active: Reference, upcoming: Reference) -> float:
        here, _ = leg_measurement(state, active)
        there, _ = leg_measurement(state, upcoming)
        st = self.core.settings
        ratio = None
        beta = there.course
        v = there.v
        estimate = there.cross_current() if st.variant in CURRENT_VARIANTS else None
        if estimate is not None:  # the estimator's current, as the law takes it (cross_track_steering)
            ratio = estimate / max(there.u, 0.1)
        elif self.observer is not None:
            north, east = self.observer.global_current(here)
            ratio = (east * math.cos(beta) - north * math.sin(beta)) / max(there.u, 0.1)
        elif st.variant == "compensation":
            north, east = st.known_current_ned
            ratio = (east * math.cos(beta) - north * math.sin(beta)) / max(there.u, 0.1)
        x = [there.heading_error, v, there.r, there.y] + ([0.0] if self.core.gains.integral else [])
        delta, _ = sliding_command(self.core.gains, np.array(x), st.k_n, st.phi, self.core.xi, ratio)
        delta = max(-st.rudder_limit, min(st.rudder_limit, delta))
        if st.rudder_lag > 0.0:  # the full law includes its lag T_r δ' + δ = δ_c (eq. 7.1): so does DR99
            self._lagged = delta if self._lagged is None else (
                self._lagged + min(1.0, self._dt / st.rudder_lag) * (delta - self._lagged))
            return self._lagged
        return delta

    def held(self, rudder: float | None) -> None:
        """Step the observer over the last step with the rudder held then (None: measured-sway fallback).

        The controller steps its observer at t_k with (measurement_k, δ_k); δ_k reaches the planner at
        t_k+1, before it asks for DR99: the step of t_k is taken then, from the measurement kept at t_k,
        so DR99 at t_k+1 sees the controller's own estimate.
        """
        if self.observer is None or self._pending is None:
            return
        previous, previous_dt = self._pending
        self._pending = None
        self.observer.measured_sway = rudder is None
        self.observer.step(previous, 0.0 if rudder is None else float(rudder), previous_dt)

    def follow(self, state: NavState, active: Reference, new_leg: bool, dt: float) -> None:
        """Keep this step's measurement for the next `held`; a new leg re-initialises the observer."""
        if dt > 0.0:
            self._dt = dt
        if self.observer is None:
            return
        meas, _ = leg_measurement(state, active)
        if new_leg:
            self.observer.start_leg(meas)  # a new leg re-initialises it (5.25-5.28)
        self._pending = (meas, dt)

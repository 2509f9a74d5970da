"""The predicted-cross-track switching rule: a kinematic rule for any vehicle (NOT Chism's monitor). Pure.

Acceptance (capture line, circle), then, only in the last half of the leg (to go ≤ L/2):
  * "predicted_cross_track": the next leg's cross-track predicted T_r = mission.monitor_rate_time
    ahead changed sign w.r.t. the side the current leg comes from, or
  * "predicted_cross_track_nearer": |e_next| < |e| (the vehicle is already nearer the next track).

    s = e_n + T_r·ė_n + ½·T_r²·ë_n,   ė_n = U sin(χ_g − β),   ë_n = U cos(χ_g − β)·r

(e_n cross-track to the next leg, β its course, U and χ_g the ground speed and course, r the yaw
rate): the cross-track to the next leg T_r from now if nothing changes. It switches when s reaches
the next track's other side, i.e. for a straight approach at speed U exactly U·T_r before the
way-point's normal line, for every turn angle below 180° (measured 0.975 m for 5°, 45°, 90°, 135°,
177°). Chism's monitored rudder changes sign further out as the turn grows (his best fixed distances
2, 2–3, 4 L for 5°, 45°, 90°), because it weighs the heading error to the next leg with the surface
gain s1, which this rule does not have. The reference sign is the side of the next track the current
leg comes from (sign of e_n at the current leg's start), so a sign change that happened during the
first half is acted on when the last half begins. Turns within 2° of 0° or 180° have no defined
side, and a next leg that is a vertical (station) leg has no track: only passing/acceptance apply.
"""

from __future__ import annotations

import math

import numpy as np

from auv_common.frames import wrap_angle
from auv_guidance.switching_rule import Acceptance, Motion
from auv_guidance.track import Leg

MIN_MONITOR_TURN = math.radians(2.0)


def predicted_cross_track(leg: Leg, p: np.ndarray, v_ned: np.ndarray, yaw_rate: float, rate_time: float) -> float:
    """Cross-track to `leg` predicted `rate_time` seconds ahead (the predicted_cross_track rule)."""
    beta = leg.course
    u = float(math.hypot(v_ned[0], v_ned[1]))
    chi = float(math.atan2(v_ned[1], v_ned[0])) if u > 1e-9 else beta
    e = leg.cross_track(p)
    e_dot = u * math.sin(chi - beta)
    e_ddot = u * math.cos(chi - beta) * yaw_rate
    return e + rate_time * e_dot + 0.5 * rate_time**2 * e_ddot


class PredictedCrossTrack(Acceptance):
    """Acceptance, then the predicted next-leg cross-track in the last half of the leg (module docstring)."""

    def __init__(self, acceptance_radius: float, rate_time: float) -> None:
        super().__init__(acceptance_radius)
        self.rate_time = rate_time

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        found = super().reason(leg, upcoming, motion)
        if found is not None or leg.to_go(motion.position) > 0.5 * leg.length or upcoming is None:
            return found
        turn = abs(wrap_angle(upcoming.course - leg.course))
        if turn < MIN_MONITOR_TURN or turn > math.pi - MIN_MONITOR_TURN:
            return None
        side = math.copysign(1.0, upcoming.cross_track(leg.start))
        s = predicted_cross_track(upcoming, motion.position, motion.velocity_ned, motion.yaw_rate, self.rate_time)
        if s * side <= 0.0:
            return "predicted_cross_track"
        if abs(upcoming.cross_track(motion.position)) < abs(leg.cross_track(motion.position)):
            return "predicted_cross_track_nearer"
        return None

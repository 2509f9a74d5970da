"""Horizontal path-following laws (LOS, integral LOS, adaptive LOS) and the vertical references, pure.

Signs of track.py (e > 0 = right of the track, NED course χ, clockwise positive). Each law gives
the heading reference on a straight leg from the cross-track error e and the lookahead Δ:

  * "los":  ψ_d = χ − atan(e/Δ)                      (Fossen, LOSchi)
  * "ilos": ψ_d = χ − atan((e + κ·y_i)/Δ),  ẏ_i = Δ·e / ((e + κ·y_i)² + Δ²)   (Børhaug et al. 2008)
  * "alos": ψ_d = χ − β̂ − atan(e/Δ),        β̂̇ = γ·Δ·e / √(Δ² + e²)          (Fossen 2023)

Plain LOS in a beam current c (water speed U) settles where the LOS angle equals the crab angle:
e_ss = Δ·tan(asin(c/U)), a steady offset. ILOS and ALOS integrate that offset into a heading
compensation (κ·y_i/Δ inside the atan, or the crab estimate β̂) so e → 0.

Current feed-forward (ILOS and ALOS, when the estimator estimates the current: NavState.current_ned):
the crab angle that cancels the estimated beam current c⊥ (its component to the right of the course)
at the water speed U is β_c = asin(c⊥/U); the laws steer ψ_d = χ − β_c − (their own correction), so
the integrator (ILOS y_i, ALOS β̂) only learns what the estimate misses (sideslip, estimation error)
instead of the whole crab angle, and a leg starts already crabbed instead of being pushed off first.
|β_c| is bounded by max_compensation too. Plain LOS stays the textbook law, without feed-forward.

Anti-windup (both integrating laws): the compensation is projected onto |angle| ≤ max_compensation
(ALOS3D's M_θ; for ILOS the bound is on atan(κ·y_i/Δ)), integration stops while |e| is outside
`corridor` (DUNE's ILOS resets outside its corridor; freezing keeps a good estimate through a
turn overshoot), and the state is reset at every leg switch: the crab angle belongs to a course,
and the next leg's differs (a reversal flips its sign).

Lookahead that scales with speed (ArduPilot L1: L1 ∝ T·V): Δ(U) = clamp(T_Δ·U, Δ_min, Δ_max) with
U the leg's planned speed, Δ_min = the mission's `lookahead`, T_Δ = `lookahead_time` (0 = fixed Δ).
The planned speed, not the measured one, so that sensor noise never moves Δ.

Vertical: the depth glide (track.py: depth interpolated along the leg) for vehicles that heave, and
for vehicles that dive by pitch a pitch reference (Fossen's ALOS3D without the adaptation):
θ_d = γ_p + atan((z − z_ref)/Δ_v), clamped to ±max_pitch, with γ_p = atan(climb/run) the leg's
flight-path angle (nose up positive, NED z down), z_ref the glide depth at the vehicle's
along-track position: too deep → nose up.

Pure and deterministic: state changes only through `heading(..., dt)` and `reset()`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_common.frames import wrap_angle
from auv_guidance.track import Leg

HEADING_LAWS = ("los", "ilos", "alos")
VERTICAL_MODES = ("glide", "pitch")


@dataclass(frozen=True)
class GuidanceConfig:
    """The mission's `guidance` section (angles in rad here; the file gives degrees).

    law: one of HEADING_LAWS. lookahead_time: T_Δ (s), 0 = fixed Δ. lookahead_max: Δ_max (m).
    integral_gain: ILOS κ (-). adaptation_gain: ALOS γ (rad/s per m). max_compensation: projection
    bound (rad). corridor: |e| (m) beyond which the integrators freeze. vertical: "glide" or
    "pitch". vertical_lookahead: Δ_v (m). max_pitch: |θ_d| bound (rad).
    """

    law: str = "los"
    lookahead_time: float = 0.0
    lookahead_max: float = 1e3
    integral_gain: float = 0.1
    adaptation_gain: float = 0.01
    max_compensation: float = math.radians(45.0)
    corridor: float = 5.0
    vertical: str = "glide"
    vertical_lookahead: float = 5.0
    max_pitch: float = math.radians(30.0)


def lookahead(config: GuidanceConfig, base: float, speed: float) -> float:
    """Δ(U) = clamp(T_Δ·U, base, Δ_max): the fixed `base` when lookahead_time is 0."""
    return float(min(max(config.lookahead_time * speed, base), max(config.lookahead_max, base)))


class HeadingLaw:
    """One law's state on the current leg; `heading` advances it by dt and returns ψ_d."""

    def __init__(self, config: GuidanceConfig) -> None:
        if config.law not in HEADING_LAWS:
            raise ValueError(f"unknown guidance law {config.law!r}, known: {list(HEADING_LAWS)}")
        self.config = config
        self.y_int = 0.0  # ILOS integral state (m·rad-ish: κ·y_i is a length)
        self.beta_hat = 0.0  # ALOS crab-angle estimate (rad)
        self.feed_forward = 0.0  # crab angle of the estimated current at the last step (rad)

    @property
    def uses_feed_forward(self) -> bool:
        return self.config.law in ("ilos", "alos")

    def reset(self) -> None:
        self.y_int = 0.0
        self.beta_hat = 0.0
        self.feed_forward = 0.0

    def compensation_angle(self, delta: float) -> float:
        """The heading offset the law adds against the current (rad, + = turned left of the LOS angle)."""
        if self.config.law == "alos":
            return self.feed_forward + self.beta_hat
        if self.config.law == "ilos":
            return self.feed_forward + math.atan(self.config.integral_gain * self.y_int / delta)
        return 0.0

    def correction(self, e: float, delta: float) -> float:
        """The angle subtracted from the leg course, without advancing the state."""
        law = self.config.law
        if law == "ilos":
            return self.feed_forward + math.atan((e + self.config.integral_gain * self.y_int) / delta)
        if law == "alos":
            return self.feed_forward + self.beta_hat + math.atan(e / delta)
        return math.atan(e / delta)

    def heading(self, course: float, e: float, delta: float, dt: float, crab: float | None = None) -> float:
        """ψ_d for cross-track e with lookahead Δ, then one Euler step of the integrator over dt.

        crab: the feed-forward crab angle of the estimated current (crab_angle), None = no estimate (0);
        ignored by plain LOS.
        """
        self.feed_forward = float(crab) if crab is not None and self.uses_feed_forward else 0.0
        psi_d = wrap_angle(course - self.correction(e, delta))
        if dt > 0.0 and abs(e) <= self.config.corridor:
            self._integrate(e, delta, dt)
        return psi_d

    def _integrate(self, e: float, delta: float, dt: float) -> None:
        c = self.config
        bound = c.max_compensation
        if c.law == "ilos" and c.integral_gain > 0.0:
            total = e + c.integral_gain * self.y_int
            self.y_int += dt * delta * e / (total * total + delta * delta)
            limit = delta * math.tan(bound) / c.integral_gain  # |atan(κ·y_i/Δ)| ≤ bound
            self.y_int = float(np.clip(self.y_int, -limit, limit))
        elif c.law == "alos":
            self.beta_hat += dt * c.adaptation_gain * delta * e / math.sqrt(delta * delta + e * e)
            self.beta_hat = float(np.clip(self.beta_hat, -bound, bound))


def crab_angle(course: float, current_ned: np.ndarray, water_speed: float, bound: float) -> float:
    """β_c = asin(c⊥/U), c⊥ = −c_N sin χ + c_E cos χ the current to the right of the course (rad, + = steer left).

    |β_c| ≤ bound; 0 when the vehicle is not moving through the water (U ≤ 0: no heading can help).
    """
    if not water_speed > 0.0:
        return 0.0
    across = -float(current_ned[0]) * math.sin(course) + float(current_ned[1]) * math.cos(course)
    limit = math.sin(min(bound, 0.5 * math.pi))
    return math.asin(float(np.clip(across / water_speed, -limit, limit)))


def steady_los_offset(delta: float, current_across: float, speed: float) -> float:
    """Plain LOS's steady cross-track offset Δ·tan(asin(c/U)) in a beam current c (m, same side as c)."""
    return delta * math.tan(math.asin(current_across / speed))


def flight_path_angle(leg: Leg) -> float:
    """γ_p = atan(climb / run) of the leg (rad, positive climbing, i.e. depth decreasing)."""
    if leg.length <= 0.0:
        return 0.0
    return math.atan2(float(leg.start[2] - leg.end[2]), leg.length)


def pitch_reference(leg: Leg, p: np.ndarray, vertical_lookahead: float, max_pitch: float) -> float:
    """θ_d = γ_p + atan((z − z_ref)/Δ_v), clamped to ±max_pitch (rad, nose up positive)."""
    z_ref = leg.depth_at(leg.along_track(p))
    theta = flight_path_angle(leg) + math.atan((float(p[2]) - z_ref) / vertical_lookahead)
    return float(np.clip(theta, -max_pitch, max_pitch))

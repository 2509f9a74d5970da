"""Chism's cross-track sliding-mode steering laws and his reduced-order current observer (pure).

One function covers the six laws of the thesis (Chism 1990 notes §3.2–§3.8), in thesis units
(ft, ft/s, rad, rad/s), with ψ meaning ψ − α (wrapped) and y the cross-track error (NED: positive
to the right of the leg, the `track.Leg.cross_track` sign, which is Chism's y with X north, Y east):

    δ = (k + ξ s)·x + k_n sat(σ/φ),     σ = sᵀx + c·asin(v_c/u),     c = φ(k1 + ξ s1)/k_n + s1

  plain (3.5/3.6)              x = [ψ, v, r, y],      ξ = 0, no current term
  integral (4.2/4.3)           x = [ψ, v, r, y, y_I], ξ = 0, no current term
  modified_integral (4.14)     x = [ψ, v, r, y, y_I], ξ > 0
  compensation (5.1)           x = [ψ, v, r, y],      ξ = 0, v_c known
  dec (5.29)                   x = [ψ, v̂, r, y],      ξ = 0, v̂, v̂_c from the observer
  modified_dec (5.30/5.31)     x = [ψ, v̂, r, y],      ξ > 0, v̂, v̂_c from the observer

With an estimated current (LegMeasurement.current, the estimator's), the current variants take v_c
from it and v as measured (through the water); the observer still runs, the fallback without one.

The ξ terms are added without the (sᵀb)⁻¹ factor, as printed and coded (notes §7 item 4), and the
compensation term of 5.31 uses k1 + ξ s1 (notes §3.8: Appendix A's k1 alone leaves an offset).
v_c/u is clamped to [−1, 1] before the arcsine (§7 item 5). `SteeringCore` adds the integrator, the
observer, the ±limit clamp and the optional software rudder lag T_r δ̇ + δ = δ_c (eq. 7.1), and
resets integrator and observer on a new leg (§6.4) carrying the global current estimate over
(5.25–5.28). The same core serves the controller's law and the planner's leading-track monitor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_common.frames import wrap_angle
from auv_control.actuator_lag import FIN_RATE_LIMIT, FIN_TIME_CONSTANT, RateLimitedLag
from auv_control.laws.sliding_mode_design import DesignModel, SlidingGains

__all__ = [
    "CURRENT_VARIANTS",
    "INTEGRAL_VARIANTS",
    "OBSERVER_VARIANTS",
    "VARIANTS",
    "CurrentObserver",
    "LegMeasurement",
    "SteeringCore",
    "SteeringSettings",
    "sat",
    "sliding_command",
]

VARIANTS = ("plain", "integral", "modified_integral", "compensation", "dec", "modified_dec")
INTEGRAL_VARIANTS = ("integral", "modified_integral")
CURRENT_VARIANTS = ("compensation", "dec", "modified_dec")
OBSERVER_VARIANTS = ("dec", "modified_dec")
XI_VARIANTS = ("modified_integral", "modified_dec")
MIN_SPEED = 0.1  # ft/s: the listing's X1TEST guard, keeps asin(v_c/u) and the observer finite


def sat(x: float) -> float:
    """Chism's satsgn: x inside the unit boundary layer, its sign outside."""
    return max(-1.0, min(1.0, x))


def sliding_command(gains: SlidingGains, x: np.ndarray, k_n: float, phi: float, xi: float = 0.0,
                    current_ratio: float | None = None) -> tuple[float, float]:
    """(δ unclamped, σ) of the module docstring's law for state x (4 or 5 entries, thesis units)."""
    k, s = gains.k, gains.s
    sigma = float(s @ x)
    if current_ratio is not None:
        c = phi * (k[0] + xi * s[0]) / k_n + s[0]
        sigma += c * math.asin(max(-1.0, min(1.0, current_ratio)))
    delta = float((k + xi * s) @ x) + k_n * sat(sigma / phi)
    return delta, sigma


@dataclass(frozen=True)
class LegMeasurement:
    """What the steering sees of the vehicle, w.r.t. the active leg (thesis units: ft, ft/s, rad)."""

    heading_error: float  # ψ − α, wrapped
    v: float              # sway, ft/s (FRD)
    r: float              # yaw rate, rad/s (FRD)
    y: float              # cross-track, ft (positive right of the leg)
    x: float              # along-track position, ft (any fixed origin on the leg's line)
    u: float              # surge through the water, ft/s
    course: float         # α, rad (NED)
    current: tuple[float, float] | None = None  # estimated water current (north, east), ft/s; None: none flown

    def cross_current(self) -> float | None:
        """The estimated current across the leg (v_c, ft/s, positive right), None without an estimate."""
        if self.current is None:
            return None
        north, east = self.current
        return east * math.cos(self.course) - north * math.sin(self.course)


class CurrentObserver:
    """Reduced-order Luenberger observer of v, v_c and the along-track ground speed (notes §3.6).

    Measured ψ − α, r, y, x; estimated v̂ = z1 + l r, v̂_c = z2 − s2 y, ũ̂ = z3 − s3 x with observer
    poles (s1, s2, s3) (thesis −1.0, −1.1, −1.2). Stepped by Euler at the control period, as the
    listing. The global current (north, east) is formed every step so a new leg starts from it.
    """

    def __init__(self, model: DesignModel, poles: tuple[float, float, float], measured_sway: bool = False) -> None:
        if len(poles) != 3 or not all(math.isfinite(p) and p < 0.0 for p in poles):
            raise ValueError(f"observer poles must be three finite numbers < 0, got {poles}")
        self.model = model
        self.poles = tuple(float(p) for p in poles)
        self.z = np.zeros(3)
        self.current_ned = np.zeros(2)  # global (north, east) estimate, ft/s
        self.started = False
        # measured_sway: v̂ = the measured v (no z1, no rudder input): the v_c channel alone. The
        # planner's leading-track monitor falls back to it when it does not know the rudder flown.
        self.measured_sway = measured_sway

    def _gain(self, u: float) -> float:
        m = self.model
        return (m.a11 * u - self.poles[0]) / (m.a21 * u)

    def estimates(self, meas: LegMeasurement) -> tuple[float, float, float]:
        """(v̂, v̂_c, û_c) now, ft/s."""
        s1, s2, s3 = self.poles
        u = max(meas.u, MIN_SPEED)
        v_hat = meas.v if self.measured_sway else self.z[0] + self._gain(u) * meas.r
        vc_hat = self.z[1] - s2 * meas.y
        uc_hat = (self.z[2] - s3 * meas.x) - u * math.cos(meas.heading_error)
        return v_hat, vc_hat, uc_hat

    def global_current(self, meas: LegMeasurement) -> tuple[float, float]:
        """(north, east) current estimate now, ft/s: the local estimates rotated off the active leg."""
        _, vc_hat, uc_hat = self.estimates(meas)
        ca, sa = math.cos(meas.course), math.sin(meas.course)
        return uc_hat * ca - vc_hat * sa, uc_hat * sa + vc_hat * ca

    def start_leg(self, meas: LegMeasurement, v_hat: float | None = None) -> None:
        """(Re)initialise on a new leg from the global current estimate (5.25–5.28)."""
        s1, s2, s3 = self.poles
        u = max(meas.u, MIN_SPEED)
        north, east = self.current_ned
        ca, sa = math.cos(meas.course), math.sin(meas.course)
        vc = east * ca - north * sa
        uc = north * ca + east * sa
        if not self.started:
            self.z[0] = (meas.v if v_hat is None else v_hat) - self._gain(u) * meas.r
        self.z[1] = vc + s2 * meas.y
        self.z[2] = uc + s3 * meas.x + u * math.cos(meas.heading_error)
        self.started = True

    def step(self, meas: LegMeasurement, delta: float, dt: float) -> None:
        """Advance z over dt with the rudder δ held (the listing's update equations)."""
        m = self.model
        s1, s2, s3 = self.poles
        u = max(meas.u, MIN_SPEED)
        r = meas.r
        z1, z3 = self.z[0], self.z[2]
        dz1 = (s1 * z1 + (s1 * (m.a11 + m.a22) / m.a21 + (m.a12 - m.a11 * m.a22 / m.a21) * u
                          - s1 * s1 / (m.a21 * u)) * r
               + (m.b1 * u - m.b2 * (m.a11 * u - s1) / m.a21) * u * delta)
        # = s2 z1 + s2 z2 + s2 u sin(ψ−α) − s2² y + s2 l r of the listing, with v̂ = z1 + l r
        v_hat, vc_hat, _ = self.estimates(meas)
        dz2 = s2 * (v_hat + u * math.sin(meas.heading_error) + vc_hat)
        dz3 = s3 * z3 - s3 * s3 * meas.x
        if self.measured_sway:
            dz1 = 0.0
        self.current_ned = np.array(self.global_current(meas))
        self.z = self.z + dt * np.array([dz1, dz2, dz3])
        if self.measured_sway:  # z1 kept on the measured sway, so a later step with the rudder starts from it
            self.z[0] = meas.v - self._gain(u) * r


@dataclass(frozen=True)
class SteeringSettings:
    """Law choice and its tuning (thesis units). known_current_ned: (north, east) ft/s, compensation only."""

    variant: str
    k_n: float = 2.0
    phi: float = 0.5
    xi: float = 0.0
    rudder_limit: float = 0.4
    rudder_lag: float = 0.0           # T_r, s (0: none)
    observer_poles: tuple[float, float, float] = (-1.0, -1.1, -1.2)
    known_current_ned: tuple[float, float] = (0.0, 0.0)
    servo_model: bool = False  # feed the observer the fin servo's output (actuator_lag), not the command

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ValueError(f"unknown steering variant {self.variant!r}, known: {list(VARIANTS)}")
        for name in ("k_n", "phi", "rudder_limit"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"steering {name} must be > 0, got {value}")
        if not (math.isfinite(self.xi) and self.xi >= 0.0):
            raise ValueError(f"steering xi must be >= 0, got {self.xi}")
        if not (math.isfinite(self.rudder_lag) and self.rudder_lag >= 0.0):
            raise ValueError(f"steering rudder_lag must be >= 0 s, got {self.rudder_lag}")


class SteeringCore:
    """One of the six laws with its integrator, observer, clamp and lag; call `step` once per period.

    servo_model: the observer's rudder input is the listing's δ, the rudder the vehicle HOLDS. Behind a
    fin servo (the graph's actuation: T = 0.5 s, 0.5 rad/s, actuator_lag) that is not the command; fed
    the command, the observer's v̂ runs ahead of the hull's sway and the DEC law limit-cycles between the
    rudder stops (measured on the 6-DOF model with the servo: rudder std 0.37 rad on a straight leg,
    0.004 without it). With servo_model the observer is fed the servo's interval-mean output, modelled
    exactly as the actuation models it, so it sees the rudder delivered (the actuators/state value).
    """

    def __init__(self, model: DesignModel, gains: SlidingGains, settings: SteeringSettings) -> None:
        integral = settings.variant in INTEGRAL_VARIANTS
        if gains.integral != integral:
            raise ValueError(f"variant {settings.variant!r} needs {'5' if integral else '4'}-state gains "
                             f"({'4 poles' if integral else '3 poles'}), got {gains.k.size}")
        self.model, self.gains, self.settings = model, gains, settings
        self.xi = settings.xi if settings.variant in XI_VARIANTS else 0.0
        self.observer = (CurrentObserver(model, settings.observer_poles)
                         if settings.variant in OBSERVER_VARIANTS else None)
        self.reset()

    def reset(self) -> None:
        self.y_integral = 0.0
        self.rudder = 0.0       # the last command sent (after clamp and lag), rad
        self.rudder_flown = 0.0  # the rudder the observer was fed: the servo's output with servo_model
        self._servo: RateLimitedLag | None = None  # at rest, as the actuation's fin servo starts
        self.leg_key: tuple[float, float] | None = None
        self.sigma = 0.0
        self.vc_hat = 0.0
        if self.observer is not None:
            self.observer = CurrentObserver(self.model, self.settings.observer_poles)

    def _servo_output(self, command: float, dt: float) -> float:
        """The fin servo's mean angle over the next dt for this command (the actuation's RateLimitedLag)."""
        if self._servo is None or abs(self._servo.dt - dt) > 1e-12:
            held = None if self._servo is None else (self._servo.y.copy(), self._servo.command.copy())
            self._servo = RateLimitedLag(dt, FIN_TIME_CONSTANT, FIN_RATE_LIMIT, self.settings.rudder_limit)
            if held is not None:
                self._servo.y, self._servo.command = held
        return float(self._servo.interval_mean_step(command)[0])

    def new_leg(self, meas: LegMeasurement) -> None:
        """Integrator to zero, observer re-initialised from the global current estimate (§6.4)."""
        self.y_integral = 0.0
        if self.observer is not None:
            self.observer.start_leg(meas)

    def command(self, meas: LegMeasurement) -> tuple[float, float, float]:
        """(δ clamped, before the lag, σ, v̂_c) for this measurement without changing any state."""
        st = self.settings
        v, ratio = meas.v, None
        vc = 0.0
        estimate = meas.cross_current() if st.variant in CURRENT_VARIANTS else None
        if estimate is not None:  # the estimator's current, v measured through the water
            vc = estimate
            ratio = vc / max(meas.u, MIN_SPEED)
        elif self.observer is not None:
            v, vc, _ = self.observer.estimates(meas)
            ratio = vc / max(meas.u, MIN_SPEED)
        elif st.variant == "compensation":
            north, east = st.known_current_ned
            vc = east * math.cos(meas.course) - north * math.sin(meas.course)
            ratio = vc / max(meas.u, MIN_SPEED)
        x = [wrap_angle(meas.heading_error), v, meas.r, meas.y]
        if self.gains.integral:
            x.append(self.y_integral)
        delta, sigma = sliding_command(self.gains, np.array(x), st.k_n, st.phi, self.xi, ratio)
        return max(-st.rudder_limit, min(st.rudder_limit, delta)), sigma, vc

    def step(self, meas: LegMeasurement, dt: float, leg_key: tuple[float, float] | None = None) -> float:
        """The rudder angle (rad) to hold over the next dt; a changed leg_key starts a new leg."""
        if leg_key != self.leg_key:
            self.new_leg(meas)
            self.leg_key = leg_key
        wanted, self.sigma, self.vc_hat = self.command(meas)
        lag = self.settings.rudder_lag
        self.rudder = wanted if lag <= 0.0 else self.rudder + min(1.0, dt / lag) * (wanted - self.rudder)
        self.rudder_flown = self._servo_output(self.rudder, dt) if self.settings.servo_model else self.rudder
        if self.observer is not None:
            self.observer.step(meas, self.rudder_flown, dt)
        if self.gains.integral:
            self.y_integral += dt * meas.y
        return self.rudder

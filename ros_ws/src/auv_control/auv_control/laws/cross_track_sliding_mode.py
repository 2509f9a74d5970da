"""Chism's SDV autopilot as control laws: cross-track sliding-mode steering, planes for depth, rpm for speed.

Six laws, one per steering variant of the thesis (Chism 1990; `cross_track_steering` has the equations):
`sdv_plain`, `sdv_integral`, `sdv_modified_integral`, `sdv_compensation` (known current, given
as `current.north/east`), `sdv_dec` and `sdv_modified_dec` (reduced-order current observer).
One name per variant, not one law with a `variant` parameter, because law parameters are
numbers and each variant has its own parameter set (the integrator pole, ξ, observer poles).

Gains are designed at construction (`sliding_mode_design`) from the vehicle description at
`design.speed` with `design.pole1..3` (+ `design.pole_integral`): never typed in. Bad input is a
ValueError naming why (a thruster vehicle, poles that cannot be placed, a singular speed).

Inputs. The reference must carry the leg (Reference.course, set by the planner on every leg):
ψ − α from the yaw and the course, y = cross-track of the position from the leg's line through
the reference position (positive right, ft), x = along-track position on that line. Without a
course (station, homing, hold) the law steers to the reference yaw with y = 0. A changed leg
(course or line) resets integrator and observer (notes §6.4).

Velocities are through the water (`velocity_through_water`): Chism's u, v, r are the vehicle's
relative to the water (notes §1.5), the estimator's are over ground. The difference is the water
current the state carries: NavState.current_ned (world NED, m/s), the estimator's estimate when the
vehicle has a water-track DVL (the controller's `current_input` joins it), is subtracted. The laws whose
design uses the current (compensation, dec, modified_dec) take v_c from that estimate too, rotated onto
the leg (LegMeasurement.current), in place of their own: the compensation law's `current.north/east`,
the DEC laws' observer v̂ and v̂_c. Without an estimate (current_ned None) nothing changes: velocities are
over ground (exact in still water) and each law keeps its own current, the observer absorbing the
difference as Chism's does; the observer is stepped either way, so it is the fallback at any step.

Depth and pitch through the stern planes (bow planes follow as δb = −δs in the actuation): a
cascade θ_d = clamp(k_z (z − z_d) + θ_ff, ±θ_max), δs = −sgn(M_δ)(k_θ (θ − θ_d) + k_q q). The
signs come from the vehicle: M_δ = M_δs − M_δb (the planes' pitch moment per rad of δs) and
ż = −u sin θ, so a vehicle too deep is pitched nose-up. θ_ff = −asin(ż_d/u) is the glide's own
pitch: on a leg whose depth changes the reference depth (the leg's, at the closest point) moves at
ż_d, and the P loop alone (ż ≈ −u θ, type 1) trails it by tan γ / k_z, ≈ 0.6–0.8 m on the survey's
glides; with the feed-forward the loop needs no error to glide. ż_d is the reference depth
differenced over the step on the same leg (course unchanged, |ż_d| < u), low-passed with
depth.glide_time; a leg change, a reference without a leg or a reset zeroes it. A depth step (a
dive to a level leg) has ż_d = 0: the P cascade, which does not overshoot it. The thesis's own
depth loop has OCR-damaged signs (notes §1.10), hence this derived one; tests/test_sdv_actuation_path.py
(depth steps) and tests/test_sdv_depth_glide.py (glides) check it.
Speed through rpm: the listing's rpm = u/a − K_u sat((u − u_d)/w) (a = rpm-to-speed constant,
K_u = 1153.9 rpm, w = 1 ft/s), clamped to ±max_rpm. u_d = the leg's speed when the reference follows
a leg (the planner sends a fin vehicle its leg speed as the surge feed-forward, tracker.py), the design
speed when it asks to move without a leg (homing: the planner's heading-dependent surge, made for
vehicles that turn in place, would stop a fin-steered vehicle in a sharp turn), else 0 (the final hold). The
steering gains stay those designed at `design.speed` (Chism Fig. 43: 3–12 ft/s need no scheduling).

Output: the wrench the fin/propeller actuation inverts exactly (`fins_propeller_actuation`): N = c_N
u|u| δr, M = (c_Ms − c_Mb) u|u| δs, X = the propeller model's net force at rpm, with u the same
estimated surge the actuation node reads, so the allocator returns δr to rounding (tested to
1e-9 rad). Below the fins' minimum speed the fins have no authority and δ = 0 is sent.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.nps_auv2_params import FT, NpsAuv2Params
from auv_common.parameters import ParamSpec
from auv_common.rotations import euler_from_quaternion, rotation_matrix
from auv_control.fins_propeller_actuation import FIN_MIN_SPEED, fin_specs_from_params, propeller_spec_from_params
from auv_control.laws.base import InvalidControlParamsError, resolve_params
from auv_control.laws.cross_track_steering import (
    CURRENT_VARIANTS,
    INTEGRAL_VARIANTS,
    OBSERVER_VARIANTS,
    XI_VARIANTS,
    LegMeasurement,
    SteeringCore,
    SteeringSettings,
    sat,
)
from auv_control.laws.sliding_mode_design import design_gains, design_model

__all__ = ["LOOP_PARAMS", "CROSS_TRACK_LAWS", "CrossTrackSlidingModeLaw", "current_of", "require_fin_vehicle",
           "cross_track_law_class",
           "steering_from_params", "velocity_through_water"]

_COMMON: dict[str, tuple[float, str, float, float]] = {
    # key: (default, description, minimum, maximum)
    "design.speed": (6.0 * FT, "Design (and held) surge speed, m/s (thesis 6 ft/s).", 0.0, 10.0),
    "design.pole1": (-0.35, "Closed-loop steering pole 1 (1/s), with the one at 0 (thesis -0.35).", -50.0, 0.0),
    "design.pole2": (-0.36, "Closed-loop steering pole 2 (1/s) (thesis -0.36).", -50.0, 0.0),
    "design.pole3": (-0.37, "Closed-loop steering pole 3 (1/s) (thesis -0.37).", -50.0, 0.0),
    "steering.k_n": (2.0, "Switching gain k_n, rad (thesis 2).", 0.0, 1e4),
    "steering.phi": (0.5, "Boundary layer φ of sat(σ/φ) (thesis 0.5; 5 for noisy navigation).", 0.0, 1e3),
    "steering.rudder_lag": (0.0, "Software rudder lag T_r (s) of T_r δ' + δ = δ_c; 0 = none (thesis 0.5 s).",
                            0.0, 60.0),
    "depth.k_z": (0.1, "Depth error to pitch set-point, rad/m.", 0.0, 10.0),
    "depth.glide_time": (1.0, "Glide feed-forward θ_ff = −asin(ż_d/u): time constant (s) of the filter on the "
                         "reference's depth rate ż_d; 0 = off (the P loop, which lags tan γ / k_z on a glide).",
                         0.0, 60.0),
    "depth.max_pitch": (0.3, "Pitch set-point limit, rad.", 0.0, 1.2),
    "pitch.k_theta": (1.0, "Pitch error to stern-plane angle, rad/rad.", 0.0, 100.0),
    "pitch.k_q": (2.0, "Pitch rate to stern-plane angle, rad per rad/s.", 0.0, 100.0),
    "speed.gain_rpm": (1153.9, "Speed loop gain K_u, rpm (listing 1153.9).", 0.0, 1e5),
    "speed.boundary": (FT, "Speed loop boundary layer w, m/s (listing 1 ft/s).", 0.0, 10.0),
}
_INTEGRAL = {"design.pole_integral": (-0.05, "Integrator pole (1/s) (thesis -0.05).", -50.0, 0.0)}
_XI = {"modified_integral": 0.1, "modified_dec": 0.5}
_OBSERVER = {
    "observer.pole1": (-1.0, "Current observer pole s1, 1/s (thesis -1.0).", -100.0, 0.0),
    "observer.pole2": (-1.1, "Current observer pole s2, 1/s (thesis -1.1).", -100.0, 0.0),
    "observer.pole3": (-1.2, "Current observer pole s3, 1/s (thesis -1.2).", -100.0, 0.0),
    "steering.servo_model": (1.0, "1: the current observer is fed the rudder the fin servo delivers (the "
                             "actuation's lag, 0.5 s and 0.5 rad/s); 0: the command (the thesis's servo-less "
                             "plant).", 0.0, 1.0),
}
_CURRENT = {
    "current.north": (0.0, "Known current toward north, m/s (compensation law's 'perfect knowledge').", -10.0, 10.0),
    "current.east": (0.0, "Known current toward east, m/s.", -10.0, 10.0),
}
LOOP_PARAMS = ("design.speed", "steering.k_n", "steering.phi", "depth.k_z", "depth.glide_time", "depth.max_pitch",
               "pitch.k_theta", "pitch.k_q", "speed.gain_rpm", "speed.boundary")
"""Keys of _COMMON that a law with another rudder law reuses: speed, switching gain, planes and rpm loops."""
_EXCLUSIVE_ZERO = ("design.speed", "steering.k_n", "steering.phi", "speed.boundary", "steering.xi")


def _table(variant: str) -> dict[str, tuple[float, str, float, float]]:
    table = dict(_COMMON)
    if variant in INTEGRAL_VARIANTS:
        table.update(_INTEGRAL)
    if variant in XI_VARIANTS:
        table["steering.xi"] = (_XI[variant], "ξ of the modified law (σ' + ξσ = ...).", 0.0, 100.0)
    if variant in OBSERVER_VARIANTS:
        table.update(_OBSERVER)
    if variant == "compensation":
        table.update(_CURRENT)
    return table


def loop_params() -> dict[str, tuple[float, str, float, float]]:
    """The LOOP_PARAMS rows of the parameter table (default, description, minimum, maximum)."""
    return {key: _COMMON[key] for key in LOOP_PARAMS}


def require_fin_vehicle(vehicle: Any, law: str) -> NpsAuv2Params:
    """`vehicle` if it is a fin-and-propeller description, else ValueError naming why the law cannot fly it."""
    if not isinstance(vehicle, NpsAuv2Params):
        kind = "no vehicle description" if vehicle is None else f"vehicle '{getattr(vehicle, 'name', '?')}' " \
            "(a thruster vehicle)"
        raise ValueError(f"control law '{law}' steers a fin-and-propeller vehicle (model nps_auv2) with its "
                         f"rudder; got {kind}")
    return vehicle


def steering_from_params(vehicle: Any, variant: str, p: Mapping[str, float], law: str) -> SteeringCore:
    """The steering core of `variant` designed for `vehicle` from resolved parameters (also the planner's)."""
    require_fin_vehicle(vehicle, law)
    poles = [p["design.pole1"], p["design.pole2"], p["design.pole3"]]
    if variant in INTEGRAL_VARIANTS:
        poles.append(p["design.pole_integral"])
    model = design_model(vehicle)
    try:
        gains = design_gains(model, p["design.speed"] / FT, poles)
    except ValueError as exc:
        raise InvalidControlParamsError(f"control law '{law}': {exc}") from None
    current = (p.get("current.north", 0.0) / FT, p.get("current.east", 0.0) / FT)
    observer = tuple(p.get(f"observer.pole{i}", d) for i, d in ((1, -1.0), (2, -1.1), (3, -1.2)))
    settings = SteeringSettings(
        variant=variant, k_n=p["steering.k_n"], phi=p["steering.phi"], xi=p.get("steering.xi", 0.0),
        rudder_limit=vehicle.fin_limits[0], rudder_lag=p["steering.rudder_lag"], observer_poles=observer,
        known_current_ned=current, servo_model=p.get("steering.servo_model", 0.0) >= 0.5,
    )
    return SteeringCore(model, gains, settings)


def current_of(state: NavState) -> np.ndarray | None:
    """The water current (world NED, m/s, 3 entries) the state carries, None when it carries none.

    NavState.current_ned: the estimator's estimate (2 or 3 entries), None without one; a non-finite
    estimate counts as none (the law falls back on its own current).
    """
    value = getattr(state, "current_ned", None)
    if value is None:
        return None
    c = np.asarray(value, dtype=float).reshape(-1)[:3]
    out = np.zeros(3)
    out[: c.size] = c
    return out if np.all(np.isfinite(out)) else None


def velocity_through_water(state: NavState) -> np.ndarray:
    """[u, v, w, p, q, r] relative to the water: the body velocity over ground minus the current in body axes."""
    nu = np.array(state.velocity_body, dtype=float).reshape(6)
    current = current_of(state)
    if current is not None:
        nu[:3] -= rotation_matrix(np.asarray(state.quaternion, dtype=float)).T @ current
    return nu


def leg_measurement(state: NavState, ref: Reference) -> tuple[LegMeasurement, tuple[float, float] | None]:
    """The state w.r.t. the reference's leg (thesis units) and a key naming the leg (None: no leg)."""
    _, _, yaw = euler_from_quaternion(state.quaternion)
    nu = velocity_through_water(state)
    p = np.asarray(state.position_ned, dtype=float)
    if ref.course is None:
        course, y, x, key = float(ref.yaw), 0.0, 0.0, None
    else:
        course = float(ref.course)
        t = np.array([math.cos(course), math.sin(course)])
        n = np.array([-t[1], t[0]])
        offset = float(np.asarray(ref.position_ned, dtype=float)[:2] @ n)
        y = float(p[:2] @ n) - offset
        x = float(p[:2] @ t)
        key = (round(course, 9), round(offset, 6))
    current = current_of(state)
    meas = LegMeasurement(heading_error=wrap_angle(yaw - course), v=float(nu[1]) / FT, r=float(nu[5]),
                          y=y / FT, x=x / FT, u=float(nu[0]) / FT, course=course,
                          current=None if current is None else (float(current[0]) / FT, float(current[1]) / FT))
    return meas, key


class CrossTrackSlidingModeLaw:
    """Base of the SDV laws (module docstring); subclasses fix `name` and `variant`.

    A law with another rudder law (sdv_heading) overrides `param_table`, `make_steering` and `rudder`
    and keeps the planes, rpm and wrench of this class.
    """

    name = "sdv"
    variant = "plain"

    def __init__(self, params: Mapping[str, Any] | None = None, vehicle: Any = None) -> None:
        self.params = resolve_params(self.name, self.default_params(), params)
        for key, (_, _, low, high) in self.param_table().items():
            value = self.params[key]
            if not (low <= value <= high) or (key in _EXCLUSIVE_ZERO and value == 0.0):
                raise InvalidControlParamsError(f"control law '{self.name}': parameter '{key}' = {value:g} "
                                                f"out of range [{low:g}, {high:g}]")
        self.steering = self.make_steering(vehicle)
        self.vehicle: NpsAuv2Params = vehicle
        fins = fin_specs_from_params(vehicle, FIN_MIN_SPEED)
        self.rudder_spec, stern, bow = fins
        self.propeller = propeller_spec_from_params(vehicle)
        self.c_n = self.rudder_spec.dof_coefficients["N"]
        # Pitch moment per rad of δs with the bow planes linked at δb = −δs.
        self.c_m = stern.dof_coefficients["M"] - bow.dof_coefficients["M"]
        if self.c_n == 0.0 or self.c_m == 0.0:
            raise ValueError(f"control law '{self.name}': the vehicle's rudder or planes make no moment")
        self.plane_sign = math.copysign(1.0, self.c_m)
        self.min_speed = max(f.min_speed for f in fins)
        self.glide_rate = 0.0  # filtered ż_d, m/s
        self._last_depth_ref: tuple[float, float] | None = None  # (course, z_d) of the last step
        self.last: dict[str, float] = {}

    @classmethod
    def param_table(cls) -> dict[str, tuple[float, str, float, float]]:
        """key: (default, description, minimum, maximum) of every parameter of the law."""
        return _table(cls.variant)

    def make_steering(self, vehicle: Any) -> SteeringCore:
        """The rudder law's core, designed for `vehicle` (ValueError if it cannot fly it)."""
        return steering_from_params(vehicle, self.variant, self.params, self.name)

    @classmethod
    def default_params(cls) -> dict[str, float]:
        return {key: default for key, (default, *_rest) in cls.param_table().items()}

    @classmethod
    def parameter_specs(cls) -> list[ParamSpec]:
        return [ParamSpec(key, float(default), text, minimum=low, maximum=high,
                          exclusive_minimum=key in _EXCLUSIVE_ZERO)
                for key, (default, text, low, high) in cls.param_table().items()]

    def reset(self) -> None:
        self.steering.reset()
        self.glide_rate = 0.0
        self._last_depth_ref = None

    def rudder(self, state: NavState, ref: Reference, dt: float) -> float:
        meas, key = leg_measurement(state, ref)
        return self.steering.step(meas, dt, key)

    def stern_planes(self, state: NavState, ref: Reference, dt: float = 0.0) -> float:
        p = self.params
        _, pitch, _ = euler_from_quaternion(state.quaternion)
        depth_error = float(state.position_ned[2] - ref.position_ned[2])
        limit = p["depth.max_pitch"]
        feed_forward = self._glide_pitch(state, ref, dt)
        pitch_sp = max(-limit, min(limit, p["depth.k_z"] * depth_error + feed_forward))
        q = float(state.velocity_body[4])
        delta = -self.plane_sign * (p["pitch.k_theta"] * (pitch - pitch_sp) + p["pitch.k_q"] * q)
        limit_s = self.vehicle.fin_limits[1]
        return max(-limit_s, min(limit_s, delta))

    def _glide_pitch(self, state: NavState, ref: Reference, dt: float) -> float:
        """θ_ff = −asin(ż_d/u) of the reference's depth rate on the current leg (module docstring)."""
        tau = self.params["depth.glide_time"]
        z_d = float(ref.position_ned[2])
        u = max(abs(float(velocity_through_water(state)[0])), self.min_speed, 1e-3)
        last, self._last_depth_ref = self._last_depth_ref, (None if ref.course is None else float(ref.course), z_d)
        if tau <= 0.0 or ref.course is None or last is None or last[0] != float(ref.course) or dt <= 0.0:
            self.glide_rate = 0.0
            return 0.0
        rate = (z_d - last[1]) / dt
        if abs(rate) >= u:  # not a glide the vehicle can fly: a jump of the reference
            rate = self.glide_rate
        self.glide_rate += min(1.0, dt / tau) * (rate - self.glide_rate)
        return -math.asin(max(-1.0, min(1.0, self.glide_rate / u)))

    def rpm(self, state: NavState, ref: Reference) -> float:
        p = self.params
        u = float(velocity_through_water(state)[0])
        leg_speed = float(ref.velocity_body[0])
        if ref.course is not None and leg_speed > 0.0:
            u_d = leg_speed  # the leg's speed (the planner's surge for a fin vehicle on a leg)
        else:
            u_d = p["design.speed"] if ref.course is not None or leg_speed > 0.0 else 0.0
        rpm = u / self.propeller.advance - p["speed.gain_rpm"] * sat((u - u_d) / p["speed.boundary"])
        return max(-self.propeller.max_rpm, min(self.propeller.max_rpm, rpm))

    def compute(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        u = float(state.velocity_body[0])  # the surge the actuation node inverts the wrench with
        rudder = self.rudder(state, ref, dt)
        planes = self.stern_planes(state, ref, dt)
        rpm = self.rpm(state, ref)
        if abs(u) < self.min_speed:
            rudder = planes = 0.0  # no fin authority: the actuation holds the fins at 0 rad too
        self.last = {"rudder": rudder, "stern_planes": planes, "rpm": rpm, "sigma": self.steering.sigma,
                     "current_estimate": self.steering.vc_hat * FT}
        return self.wrench(rudder, planes, rpm, u)

    def wrench(self, rudder: float, planes: float, rpm: float, u: float) -> np.ndarray:
        """FRD wrench that `fins_propeller_actuation` turns back into exactly these actuator values at speed u."""
        flow = u * abs(u)
        tau = np.zeros(6)
        tau[0] = self.propeller.thrust(rpm, u)
        tau[4] = self.c_m * flow * planes
        tau[5] = self.c_n * flow * rudder
        return tau


def cross_track_law_class(variant: str) -> type[CrossTrackSlidingModeLaw]:
    """The registered class of one variant: name 'sdv_<variant>'."""
    return type(f"Sdv_{variant}_Law", (CrossTrackSlidingModeLaw,), {"name": f"sdv_{variant}", "variant": variant,
                                                  "__doc__": f"Chism's {variant} cross-track steering law.",
                                                  "summary": CROSS_TRACK_SUMMARIES[variant]})


CROSS_TRACK_SUMMARIES = {  # one line each, for `auv list laws`
    "plain": "SDV cross-track sliding mode, plain (Chism 1990).",
    "integral": "SDV cross-track sliding mode with an integral state (Chism 1990).",
    "modified_integral": "SDV cross-track sliding mode, modified integral (Chism 1990).",
    "compensation": "SDV cross-track sliding mode with a known current fed forward (Chism 1990).",
    "dec": "SDV sliding mode with a current observer, DEC (Chism 1990).",
    "modified_dec": "SDV sliding mode with a current observer, modified DEC (Chism 1990).",
}


CROSS_TRACK_LAWS: dict[str, type[CrossTrackSlidingModeLaw]] = {
    f"sdv_{v}": cross_track_law_class(v)
    for v in ("plain", "integral", "modified_integral", *CURRENT_VARIANTS)
}

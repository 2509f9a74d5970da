"""Cascade PID for a 6-thruster-class AUV: position/heading P loops over velocity PI loops.

The structure is Mehdi's (2017) depth design (§2.2: P on position -> velocity set-point, PI on
velocity -> force) applied to surge, sway, heave and yaw; roll and pitch are held level by
PD on (angle, rate) against the small hydrostatic restoring moment.

Why a cascade: the inner velocity loop sees a first-order plant (mass + drag) and gets an
integrator that absorbs buoyancy, currents and drag-model error; the outer loop is then a near
pure integrator that a P gain closes without overshoot, and saturating the velocity set-point
caps the speed of big moves instead of winding up. Drag feed-forward d_l v + d_q |v| v at the
velocity set-point supplies most of the cruise force, so the integrator only trims.

Frames: position error is rotated into the body frame by the heading only (horizontal), the
depth error drives the heave velocity directly (roll and pitch are held near zero); the yaw
error is wrapped. The horizontal velocity set-point is scaled as a vector to its limits, so
a large offset is approached in a straight line rather than along the saturated diagonal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_common.rotations import euler_from_quaternion
from auv_control.laws.base import resolve_params, vehicle_defaults
from auv_control.pid import AntiWindupPid, HysteresisDeadband

__all__ = ["CascadePidLaw"]

MAX_DT = 1.0  # s; a longer gap (paused clock) is treated as 1 s so integrators stay sane

# Tuned for the iBubble (Mehdi 2017), M = M_RB + M_A ≈ diag(36.0, 44.4, 44.4, 1.64, 2.71, 3.16),
# linear drag [5, 10, 10, 2, 2, 2], quadratic [181, 606, 281, 2.0, 4.2, 3.45], at 10 and 20 Hz.
# Inner PI: kp = 2 ζ ω M - d_l, ki = ω² M for the axis linearised at rest (ζ ≈ 1); the outer
# P gain sits 4x below the inner bandwidth so the cascade does not overshoot. Closed-loop
# figures are checked in tests/test_control_cascade.py.
_DEFAULTS: dict[str, float] = {
    # surge: ω = 1.5 rad/s; outer 0.4 1/s; top speed near the vehicle's 0.82 m/s
    "surge.kp_outer": 0.4,
    "surge.kp": 100.0,
    "surge.ki": 80.0,
    "surge.kd": 0.0,
    "surge.max_speed": 0.7,
    "surge.drag_linear": 5.0,
    "surge.drag_quadratic": 181.0,
    # sway: ω = 1.5 rad/s; the vehicle manages ~0.3 m/s sideways
    "sway.kp_outer": 0.4,
    "sway.kp": 120.0,
    "sway.ki": 100.0,
    "sway.kd": 0.0,
    "sway.max_speed": 0.25,
    "sway.drag_linear": 10.0,
    "sway.drag_quadratic": 606.0,
    # depth (heave, +down): ω = 1.5 rad/s
    "depth.kp_outer": 0.4,
    "depth.kp": 120.0,
    "depth.ki": 100.0,
    "depth.kd": 0.0,
    "depth.max_speed": 0.4,
    "depth.drag_linear": 10.0,
    "depth.drag_quadratic": 281.0,
    # yaw: ω ≈ 1.8 rad/s on r (kept below the others: the small inertia makes the PI crossover
    # kp/I high, and it must tolerate a sample or two of delay); outer 0.8 1/s
    "yaw.kp_outer": 0.8,
    "yaw.kp": 10.0,
    "yaw.ki": 10.0,
    "yaw.kd": 0.0,
    "yaw.max_rate": 0.35,
    "yaw.drag_linear": 2.0,
    "yaw.drag_quadratic": 3.45,
    # roll / pitch PD: K = -kp φ - kd p (restoring 4.7 N·m/rad adds to kp): ω ≈ 3 / 2.5 rad/s,
    # ζ ≈ 0.6, still damped with two samples of loop delay at 10 Hz
    "roll.kp": 10.0,
    "roll.kd": 4.0,
    "pitch.kp": 12.0,
    "pitch.kd": 6.0,
    # Mehdi 2017 Algorithm 2 (off by default): a Schmitt-trigger deadband on each outer-loop error
    # (body-frame surge/sway position error, depth, heading). The thesis gives no thresholds; these
    # sit above the iBubble's USBL-class noise (0.1 m) so a settled vehicle stops chasing it.
    "hysteresis.enabled": 0.0,
    "hysteresis.position_delta1": 0.1,
    "hysteresis.position_delta2": 0.3,
    "hysteresis.yaw_delta1": 0.02,
    "hysteresis.yaw_delta2": 0.06,
    # what the thrusters can give per DOF (N, N·m), FRD: +Z pushes down
    "limits.force_x_min": -98.0,
    "limits.force_x_max": 122.0,
    "limits.force_y_min": -55.0,
    "limits.force_y_max": 55.0,
    "limits.force_z_min": -83.0,
    "limits.force_z_max": 105.0,
    "limits.moment_x_min": -13.0,
    "limits.moment_x_max": 13.0,
    "limits.moment_y_min": -13.0,
    "limits.moment_y_max": 13.0,
    "limits.moment_z_min": -50.0,
    "limits.moment_z_max": 50.0,
}

_LIMIT_KEYS = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")

# Ranges of the gains (ParamSpec bounds), from the vehicle physics. Reference: the iBubble,
# M ≈ 36-44 kg per translational axis, 1.6-3.2 kg m^2 per rotation, ~50 N per T200 thruster. The
# maxima leave room for a vehicle ~40x heavier (a 1 t work-class ROV: kp = 2ζωM ≈ 1e4 at
# ω = 5 rad/s), not for a typo: an inner gain of 1e9 N per m/s would saturate every command on
# a millimetre-per-second error. Gains are >= 0 (a negative gain is positive feedback).
MAX_OUTER_GAIN = 10.0  # 1/s: the outer P loop must stay well below the control rate's bandwidth
MAX_FORCE_GAIN = 1e5  # N per m/s (kp), N per m (ki), N per m/s^2 (kd); N·m per rad/s, rad, rad/s^2 for yaw
MAX_DRAG = 1e5  # N per m/s, N per (m/s)^2 feed-forward coefficients
MAX_ATTITUDE_GAIN = 1e4  # N·m per rad (kp), per rad/s (kd) for roll/pitch levelling
MAX_SPEED = 5.0  # m/s: speed set-point caps (missions allow 2 m/s)
MAX_RATE = math.pi  # rad/s: yaw-rate set-point cap
MAX_WRENCH = 1e6  # N, N·m: output limits (the vehicle file allows 1e6 N per thruster)
MIN_CAP = 1e-3  # a speed cap or an output limit closer to zero than this disables the axis
MAX_HYSTERESIS = {"position": 100.0, "yaw": math.pi}  # m, rad: thresholds of the deadband
_HYSTERESIS = {
    "enabled": "Mehdi 2017 Algorithm 2 hysteresis pre-filter on the outer-loop errors: 1 on, 0 off.",
    "position_delta1": "Hysteresis: position error (m) below which the axis latches 'settled' (error 0).",
    "position_delta2": "Hysteresis: position error (m) above which a settled axis tracks again.",
    "yaw_delta1": "Hysteresis: heading error (rad) below which heading latches 'settled'.",
    "yaw_delta2": "Hysteresis: heading error (rad) above which a settled heading tracks again.",
}
_DESCRIPTIONS = {
    "kp_outer": ("Outer P gain: position/heading error to velocity set-point, 1/s.", 0.0, MAX_OUTER_GAIN),
    "kp": ("Inner P gain on the velocity error.", 0.0, MAX_FORCE_GAIN),
    "ki": ("Inner I gain on the velocity error.", 0.0, MAX_FORCE_GAIN),
    "kd": ("Inner D gain on the velocity error.", 0.0, MAX_FORCE_GAIN),
    "max_speed": ("Velocity set-point cap, m/s.", MIN_CAP, MAX_SPEED),
    "max_rate": ("Yaw-rate set-point cap, rad/s.", MIN_CAP, MAX_RATE),
    "drag_linear": ("Linear drag feed-forward coefficient.", 0.0, MAX_DRAG),
    "drag_quadratic": ("Quadratic drag feed-forward coefficient.", 0.0, MAX_DRAG),
}


class _VelocityAxis:
    """Outer P (error -> set-point) is done by the law; this is the inner PI + drag feed-forward."""

    def __init__(self, p: Mapping[str, float], axis: str, limits: tuple[float, float], dt: float) -> None:
        self.kp_outer = p[f"{axis}.kp_outer"]
        self.d_l = p[f"{axis}.drag_linear"]
        self.d_q = p[f"{axis}.drag_quadratic"]
        self.pid = AntiWindupPid(p[f"{axis}.kp"], p[f"{axis}.ki"], p[f"{axis}.kd"], dt, limits[0], limits[1])

    def force(self, v_sp: float, v: float, dt: float) -> float:
        drag_ff = self.d_l * v_sp + self.d_q * abs(v_sp) * v_sp
        return self.pid.update(v_sp, v, ff=drag_ff, dt=dt)


class CascadePidLaw:
    """Cascade P / PI on surge, sway, heave and yaw; PD levelling of roll and pitch.

    params: flat dotted names (see `default_params()`), any subset; the rest take defaults.
    """

    name = "pid"
    summary = "Cascade PID on surge, sway, heave and yaw (any thruster vehicle)."
    VEHICLE_DEFAULTS: dict[str, dict[str, float]] = {}  # filled below the class (PID_VEHICLE_DEFAULTS)

    def __init__(self, params: Mapping[str, Any] | None = None, vehicle: Any = None, dt: float = 0.1) -> None:
        # Model-free (gains and limits are its parameters), but it needs thrusters in every DOF it drives.
        if getattr(vehicle, "model", None) == "nps_auv2":
            raise ValueError("control law 'pid' needs a thruster vehicle; a fin-and-propeller vehicle "
                             f"('{vehicle.name}') has no sway/heave authority: use an sdv_* law")
        p = resolve_params(self.name, _DEFAULTS | vehicle_defaults(self.VEHICLE_DEFAULTS, vehicle), params)
        self._check(p)
        self.params = p
        self.lo = np.array([p[f"limits.{k}_min"] for k in _LIMIT_KEYS])
        self.hi = np.array([p[f"limits.{k}_max"] for k in _LIMIT_KEYS])
        self.axes = {
            axis: _VelocityAxis(p, axis, (self.lo[i], self.hi[i]), dt)
            for axis, i in (("surge", 0), ("sway", 1), ("depth", 2), ("yaw", 5))
        }
        self.max_u, self.max_v = p["surge.max_speed"], p["sway.max_speed"]
        self.max_w, self.max_r = p["depth.max_speed"], p["yaw.max_rate"]
        self.last_setpoint = np.zeros(4)  # [u, v, w, r] the outer loops asked for (diagnostics)
        self.last_input_valid = True
        self.hysteresis: list[HysteresisDeadband] | None = None
        if p["hysteresis.enabled"] >= 0.5:
            pos = (p["hysteresis.position_delta1"], p["hysteresis.position_delta2"])
            yaw = (p["hysteresis.yaw_delta1"], p["hysteresis.yaw_delta2"])
            self.hysteresis = [HysteresisDeadband(*pos) for _ in range(3)] + [HysteresisDeadband(*yaw)]
        self._pending_seed: np.ndarray | None = None

    @staticmethod
    def default_params() -> dict[str, float]:
        return dict(_DEFAULTS)

    @staticmethod
    def parameter_specs() -> list[ParamSpec]:
        """Every parameter with its range (names without the 'pid.' prefix); see the MAX_* constants."""
        specs = []
        for key, default in _DEFAULTS.items():
            group, name = key.split(".", 1)
            if group == "limits":
                low, high = (-MAX_WRENCH, -MIN_CAP) if name.endswith("_min") else (MIN_CAP, MAX_WRENCH)
                axis = name.rsplit("_", 1)[0]
                text = f"{'Lowest' if name.endswith('_min') else 'Highest'} {axis} command (N or N·m, FRD)."
            elif group == "hysteresis":
                text = _HYSTERESIS[name]
                low, high = (0.0, 1.0) if name == "enabled" else (0.0, MAX_HYSTERESIS[name.split("_")[0]])
            elif group in ("roll", "pitch"):
                text, low, high = (f"{group.capitalize()} levelling PD {name} gain.", 0.0, MAX_ATTITUDE_GAIN)
            else:
                description, low, high = _DESCRIPTIONS[name]
                text = f"{group.capitalize()}: {description[0].lower()}{description[1:]}"
            specs.append(ParamSpec(key, float(default), text, minimum=low, maximum=high))
        return specs

    @staticmethod
    def _check(p: Mapping[str, float]) -> None:
        for key, value in p.items():
            if key.startswith("limits."):
                continue
            if value < 0.0:
                raise ValueError(f"control law 'pid': parameter '{key}' must be >= 0, got {value}")
        for key in ("surge.max_speed", "sway.max_speed", "depth.max_speed", "yaw.max_rate"):
            if p[key] <= 0.0:
                raise ValueError(f"control law 'pid': parameter '{key}' must be > 0, got {p[key]}")
        for kind in ("position", "yaw"):
            d1, d2 = p[f"hysteresis.{kind}_delta1"], p[f"hysteresis.{kind}_delta2"]
            if not d1 < d2:
                raise ValueError(f"control law 'pid': hysteresis.{kind}_delta1 < hysteresis.{kind}_delta2 required, "
                                 f"got {d1}, {d2}")
        for k in _LIMIT_KEYS:
            lo, hi = p[f"limits.{k}_min"], p[f"limits.{k}_max"]
            if not lo < 0.0 < hi:
                raise ValueError(f"control law 'pid': limits.{k}_min < 0 < limits.{k}_max required, got [{lo}, {hi}]")

    def reset(self) -> None:
        for axis in self.axes.values():
            axis.pid.reset()
        for band in self.hysteresis or ():
            band.reset()
        self.last_setpoint = np.zeros(4)
        self._pending_seed = None

    def initialize(self, state: NavState, ref: Reference, last_wrench: np.ndarray) -> None:
        """Bumpless start: on the next step each velocity PI's integrator is seeded so that its output
        equals last_wrench (surge, sway, heave, yaw); roll/pitch levelling is a memoryless PD."""
        del state, ref
        self.reset()
        self._pending_seed = np.clip(np.asarray(last_wrench, dtype=float), self.lo, self.hi)

    def _setpoints(self, state: NavState, ref: Reference, yaw: float) -> np.ndarray:
        """Outer loops: [u, v, w, r] set-points from position and heading errors."""
        e_n, e_e, e_d = np.asarray(ref.position_ned, float) - np.asarray(state.position_ned, float)
        c, s = math.cos(yaw), math.sin(yaw)
        errors = [c * e_n + s * e_e, -s * e_n + c * e_e, e_d, wrap_angle(ref.yaw - yaw)]
        if self.hysteresis is not None:
            errors = [band(e) for band, e in zip(self.hysteresis, errors, strict=True)]
        ff = np.asarray(ref.velocity_body, float)
        u_sp = ff[0] + self.axes["surge"].kp_outer * errors[0]
        v_sp = ff[1] + self.axes["sway"].kp_outer * errors[1]
        scale = min(1.0, self.max_u / max(abs(u_sp), 1e-12), self.max_v / max(abs(v_sp), 1e-12))
        w_sp = min(max(ff[2] + self.axes["depth"].kp_outer * errors[2], -self.max_w), self.max_w)
        r_sp = ref.yaw_rate + self.axes["yaw"].kp_outer * errors[3]
        r_sp = min(max(r_sp, -self.max_r), self.max_r)
        return np.array([scale * u_sp, scale * v_sp, w_sp, r_sp])

    def _seed_integrators(self, sp: np.ndarray, velocity: tuple[float, ...], dt: float) -> None:
        """I = last − P − feed-forward (D state at rest), so v = P + I + D + ff is the last wrench."""
        target, self._pending_seed = self._pending_seed, None
        for (axis, i), k, vel in zip((("surge", 0), ("sway", 1), ("depth", 2), ("yaw", 5)), range(4), velocity,
                                      strict=True):
            loop = self.axes[axis]
            pid = loop.pid
            if dt != pid.dt:
                pid._set_dt(dt)
            pid.reset(y0=vel)
            drag_ff = loop.d_l * sp[k] + loop.d_q * abs(sp[k]) * sp[k]
            pid.integral = float(target[i] - pid.kp * (sp[k] - vel) - drag_ff)

    def compute(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        """Body wrench FRD [X, Y, Z, K, M, N], within the configured limits.

        A non-finite state or reference gives a zero wrench and leaves the integrators alone
        (one bad estimate must not poison them); `last_input_valid` reports it.
        """
        values = np.concatenate(
            [
                np.ravel(state.position_ned),
                np.ravel(state.quaternion),
                np.ravel(state.velocity_body),
                np.ravel(ref.position_ned),
                np.ravel(ref.velocity_body),
                [ref.yaw, ref.yaw_rate, dt],
            ]
        ).astype(float)
        self.last_input_valid = bool(np.all(np.isfinite(values))) and dt > 0.0 and np.linalg.norm(state.quaternion) > 0
        if not self.last_input_valid:
            return np.zeros(6)
        dt = min(float(dt), MAX_DT)
        roll, pitch, yaw = euler_from_quaternion(state.quaternion)
        u, v, w, p, q, r = np.asarray(state.velocity_body, float)
        sp = self._setpoints(state, ref, yaw)
        self.last_setpoint = sp
        if self._pending_seed is not None:
            self._seed_integrators(sp, (u, v, w, r), dt)
        tau = np.empty(6)
        tau[0] = self.axes["surge"].force(sp[0], u, dt)
        tau[1] = self.axes["sway"].force(sp[1], v, dt)
        tau[2] = self.axes["depth"].force(sp[2], w, dt)
        tau[5] = self.axes["yaw"].force(sp[3], r, dt)
        tau[3] = -self.params["roll.kp"] * roll - self.params["roll.kd"] * p
        tau[4] = -self.params["pitch.kp"] * pitch - self.params["pitch.kd"] * q
        return np.clip(tau, self.lo, self.hi)


# Per-vehicle defaults (laws/base.py VEHICLE_DEFAULTS; data, one row per vehicle file name). _DEFAULTS are
# the iBubble's, so its row is empty. The JHUROV's row applies the same recipe to jhurov.yaml:
# M = M_RB + M_A = diag(266, 425, 1603, -, -, 98) (kg, kg·m²), no linear drag, quadratic drag
# [1173, 2121, 1767, 187]; inner PI kp = 2ζωM, ki = ω²M with ω = 1.5 rad/s (yaw 1.8), ζ = 1; drag
# feed-forward from the file; limits from its thrusters (4 × 100 N at 45°: ±283 N in x or y and
# ±283 N·m in yaw; 2 × 100 N vertical); roll and pitch are locked DOFs there (no levelling demand).
PID_VEHICLE_DEFAULTS: dict[str, dict[str, float]] = {
    "ibubble": {},
    "jhurov": {
        "surge.kp": 800.0, "surge.ki": 600.0, "surge.drag_linear": 0.0, "surge.drag_quadratic": 1173.0,
        "sway.kp": 1275.0, "sway.ki": 956.0, "sway.drag_linear": 0.0, "sway.drag_quadratic": 2121.0,
        "depth.kp": 4800.0, "depth.ki": 3600.0, "depth.drag_linear": 0.0, "depth.drag_quadratic": 1767.0,
        "yaw.kp": 353.0, "yaw.ki": 318.0, "yaw.drag_linear": 0.0, "yaw.drag_quadratic": 187.0,
        "roll.kp": 0.0, "roll.kd": 0.0, "pitch.kp": 0.0, "pitch.kd": 0.0,
        "limits.force_x_min": -250.0, "limits.force_x_max": 250.0,
        "limits.force_y_min": -250.0, "limits.force_y_max": 250.0,
        "limits.force_z_min": -190.0, "limits.force_z_max": 190.0,
        "limits.moment_z_min": -250.0, "limits.moment_z_max": 250.0,
    },
}
CascadePidLaw.VEHICLE_DEFAULTS = PID_VEHICLE_DEFAULTS

"""What the model-based laws share: the nominal model, the Euler kinematics and the reference rates.

The ROV laws of seeds 001-003 are written in the earth frame, η = [x, y, z, φ, θ, ψ] (NED, ZYX
Euler), with η̇ = J(η) ν. They need the vehicle's nominal model (M, damping, restoring forces)
and the reference's first two derivatives, which the guidance's `Reference` carries only in part
(position, heading, body feed-forward velocity, yaw rate). So:

* `NominalModel` is the vehicle file's Fossen model as the controller believes it, deliberately
  wrong when the law's `nominal.mass_scale` / `nominal.damping_scale` say so (Xu et al. 2020 flies with
  every coefficient 20 % low). The simulator's own plant mismatch (scenario `environment.mismatch`)
  is the other side of the same experiment; the laws never import the simulator.
* `ReferenceRates` turns the sequence of references into η_d, η̇_d and η̈_d; η̈_d is the backward
  difference of η̇_d between control steps (the reference is a computed signal, not a noisy
  measurement, so differencing it is exact for ramps and one step late for kinks).
* `wrench_limits` is each DOF's pure capacity from the thruster layout (auv_common.actuators), the
  box every law clips its output to and the scale of the 5 % bumpless-swap criterion.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_common.actuators import allocation_matrix, max_pure_wrench
from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_common.rigid_body import rigid_body_mass_matrix
from auv_common.rotations import euler_from_quaternion, rotation_matrix_from_euler
from auv_common.vehicle import VehicleParams

__all__ = [
    "MAX_DT",
    "NOMINAL_DEFAULTS",
    "NominalModel",
    "ReferenceRates",
    "euler_rate_matrix",
    "euler_rate_matrix_dot",
    "input_finite",
    "jacobian",
    "jacobian_inverse",
    "nominal_specs",
    "require_fossen",
    "state_eta",
    "wrench_limits",
]

MAX_DT = 1.0  # s: a longer gap (paused clock) is taken as 1 s, as the cascade PID does
NOMINAL_DEFAULTS = {"nominal.mass_scale": 1.0, "nominal.damping_scale": 1.0, "nominal.restoring_scale": 1.0}
MAX_SCALE = 10.0  # the plant-mismatch factor's range (auv_dynamics.scenario.MAX_GAIN)


def nominal_specs() -> list[ParamSpec]:
    """The three nominal-model scale factors every model-based law exposes."""
    text = {
        "nominal.mass_scale": "Nominal model: factor on m, I and M_A the law believes (1 = the vehicle file).",
        "nominal.damping_scale": "Nominal model: factor on linear and quadratic damping (Xu et al. 2020 uses 0.8).",
        "nominal.restoring_scale": "Nominal model: factor on W - B and the restoring arm "
                                   "(Xu et al. 2020: W0 = 0.8 W GM_L).",
    }
    return [ParamSpec(k, v, text[k], minimum=0.01, maximum=MAX_SCALE) for k, v in NOMINAL_DEFAULTS.items()]


def require_fossen(law: str, vehicle: Any) -> VehicleParams:
    """The vehicle as a Fossen description, or ValueError naming why the law cannot fly it."""
    if vehicle is None:
        raise ValueError(f"control law '{law}' is model-based: it needs the vehicle description")
    if not isinstance(vehicle, VehicleParams) or vehicle.model != "fossen":
        kind = getattr(vehicle, "model", vehicle)
        raise ValueError(f"control law '{law}' needs a Fossen thruster vehicle, got {kind!r}")
    return vehicle


def _cross(a, b) -> tuple[float, float, float]:
    """a × b on three floats (np.cross costs ~20x more for 3-vectors)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class NominalModel:
    """M ν̇ + C(ν) ν + D(ν) ν + g(η) = τ with the vehicle file's coefficients times the scales."""

    def __init__(self, vehicle: VehicleParams, mass_scale: float = 1.0, damping_scale: float = 1.0,
                 restoring_scale: float = 1.0) -> None:
        v = vehicle
        self.M_rb = rigid_body_mass_matrix(v.mass * mass_scale, np.asarray(v.inertia) * mass_scale, v.r_g)
        self.M_a = np.asarray(v.added_mass, dtype=float) * mass_scale
        self.M = self.M_rb + self.M_a
        self.d_lin = np.asarray(v.linear_damping, dtype=float) * damping_scale
        self.d_quad = np.asarray(v.quadratic_damping, dtype=float) * damping_scale
        self.weight = v.weight * restoring_scale
        self.buoyancy = v.buoyancy * restoring_scale
        self.r_g, self.r_b = np.asarray(v.r_g, dtype=float), np.asarray(v.r_b, dtype=float)
        self.locked = tuple(v.locked_dofs)
        # restoring moment = (W r_g − B r_b) × k, k = Rᵀ e_z (gravity's direction in body axes)
        self._arm = tuple(float(x) for x in self.weight * self.r_g - self.buoyancy * self.r_b)
        self._net = float(self.weight - self.buoyancy)

    def restoring(self, R: np.ndarray) -> np.ndarray:
        """g(η) in FRD (R: body -> NED): weight at r_g, buoyancy at r_b (the simulator's form)."""
        k = (float(R[2, 0]), float(R[2, 1]), float(R[2, 2]))
        m = _cross(self._arm, k)
        n = self._net
        return np.array([-n * k[0], -n * k[1], -n * k[2], -m[0], -m[1], -m[2]])

    def bias(self, nu: np.ndarray, R: np.ndarray) -> np.ndarray:
        """C(ν) ν + D(ν) ν + g(η): everything in the model but the inertia term.

        C_RB + C_A is linear in M, so (C_RB(ν) + C_A(ν)) ν = [ω × P1; v × P1 + ω × P2] with P = M ν
        (Kirchhoff form of Fossen Thm 3.2, as the simulator computes it)."""
        P = self.M @ nu
        v, w = nu[:3].tolist(), nu[3:].tolist()
        p1, p2 = P[:3].tolist(), P[3:].tolist()
        a = _cross(w, p1)
        b, c = _cross(v, p1), _cross(w, p2)
        coriolis = np.array([a[0], a[1], a[2], b[0] + c[0], b[1] + c[1], b[2] + c[2]])
        return coriolis + (self.d_lin + self.d_quad * np.abs(nu)) * nu + self.restoring(R)


def euler_rate_matrix(phi: float, theta: float) -> np.ndarray:
    """T(Θ): Θ̇ = T ω (ZYX Euler angles), singular at θ = ±90°."""
    sp, cp, ct, tt = math.sin(phi), math.cos(phi), math.cos(theta), math.tan(theta)
    return np.array([[1.0, sp * tt, cp * tt], [0.0, cp, -sp], [0.0, sp / ct, cp / ct]])


def euler_rate_matrix_dot(phi: float, theta: float, phi_dot: float, theta_dot: float) -> np.ndarray:
    """dT/dt = φ̇ ∂T/∂φ + θ̇ ∂T/∂θ (analytic)."""
    sp, cp, st, ct, tt = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.tan(theta)
    d_phi = np.array([[0.0, cp * tt, -sp * tt], [0.0, -sp, -cp], [0.0, cp / ct, -sp / ct]])
    c2 = ct * ct
    d_theta = np.array([[0.0, sp / c2, cp / c2], [0.0, 0.0, 0.0], [0.0, sp * st / c2, cp * st / c2]])
    return phi_dot * d_phi + theta_dot * d_theta


def jacobian(euler: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """J(η) = diag(R, T) (6x6) and R itself."""
    R = rotation_matrix_from_euler(*euler)
    J = np.zeros((6, 6))
    J[:3, :3] = R
    J[3:, 3:] = euler_rate_matrix(euler[0], euler[1])
    return J, R


def jacobian_inverse(euler: tuple[float, float, float], R: np.ndarray) -> np.ndarray:
    """J⁻¹ = diag(Rᵀ, T⁻¹), T⁻¹ = [[1, 0, −sθ], [0, cφ, cθ sφ], [0, −sφ, cθ cφ]] (no 6x6 solve)."""
    sp, cp, st, ct = math.sin(euler[0]), math.cos(euler[0]), math.sin(euler[1]), math.cos(euler[1])
    Ji = np.zeros((6, 6))
    Ji[:3, :3] = R.T
    Ji[3:, 3:] = ((1.0, 0.0, -st), (0.0, cp, ct * sp), (0.0, -sp, ct * cp))
    return Ji


def jacobian_dot_nu(euler: tuple[float, float, float], R: np.ndarray, nu: np.ndarray,
                    eta_dot: np.ndarray) -> np.ndarray:
    """J̇ ν: Ṙ v = R S(ω) v and Ṫ ω."""
    out = np.empty(6)
    out[:3] = R @ np.array(_cross(nu[3:].tolist(), nu[:3].tolist()))
    out[3:] = euler_rate_matrix_dot(euler[0], euler[1], eta_dot[3], eta_dot[4]) @ nu[3:]
    return out


def state_eta(state: NavState) -> tuple[np.ndarray, tuple[float, float, float]]:
    """η = [N, E, D, φ, θ, ψ] and the Euler angles."""
    euler = euler_from_quaternion(np.asarray(state.quaternion, dtype=float))
    return np.concatenate([np.asarray(state.position_ned, dtype=float), euler]), euler


def input_finite(state: NavState, ref: Reference, dt: float) -> bool:
    """Every input number finite, dt > 0 and a usable quaternion (else a law answers zero and keeps its state).

    One sum per array: a NaN or an infinity anywhere makes it non-finite (only |x| ~ 1e308 could
    overflow a finite sum, far beyond any state)."""
    q = np.asarray(state.quaternion, dtype=float)
    total = (float(np.sum(state.position_ned)) + float(np.sum(q)) + float(np.sum(state.velocity_body))
             + float(np.sum(ref.position_ned)) + float(np.sum(ref.velocity_body)) + float(ref.yaw)
             + float(ref.yaw_rate) + float(dt))
    return math.isfinite(total) and dt > 0.0 and float(q @ q) > 0.0


class ReferenceRates:
    """η_d, η̇_d, η̈_d from guidance references: roll/pitch references are level, η̈_d by backward difference."""

    def __init__(self, max_accel: float = math.inf) -> None:
        self.max_accel = max_accel  # clip on ‖η̈_d‖ (translation and rotation each), 0 = no feed-forward
        self.reset()

    def reset(self) -> None:
        self._last_rate: np.ndarray | None = None

    def __call__(self, ref: Reference, dt: float, commit: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        psi = float(ref.yaw)
        c, s = math.cos(psi), math.sin(psi)
        ff = np.asarray(ref.velocity_body, dtype=float)
        eta_d = np.array([*np.asarray(ref.position_ned, dtype=float), 0.0, 0.0, psi])
        rate = np.array([c * ff[0] - s * ff[1], s * ff[0] + c * ff[1], ff[2], 0.0, 0.0, float(ref.yaw_rate)])
        accel = np.zeros(6) if self._last_rate is None else (rate - self._last_rate) / dt
        for part in (slice(0, 3), slice(3, 6)):  # a leg switch steps the rate: a bounded, not infinite, kick
            norm = math.sqrt(float(accel[part] @ accel[part]))
            if norm > self.max_accel:
                accel[part] *= self.max_accel / norm
        if commit:
            self._last_rate = rate
        return eta_d, rate, accel

    def seed(self, ref: Reference) -> None:
        """Take ref's rate as the previous one (after a swap: no acceleration spike on the first step)."""
        self(ref, 1.0, commit=True)


def tracking_errors(eta: np.ndarray, eta_dot: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
                    clip_position: float = 0.0, clip_angle: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """e1 = η − η_d (angles wrapped), e2 = η̇ − η̇_d; e1 optionally clipped (position as a vector).

    The clip is the computed-torque laws' answer to a way-point switch: with e1 bounded, the outer
    loop asks for at most K1·clip, so a 90° heading step is turned at ≈ clip·K1/K2 rad/s instead of
    saturating every thruster (the cascade PID caps its set-points for the same reason). 0 = off.
    """
    e1 = eta - eta_d
    for i in (3, 4, 5):
        e1[i] = wrap_angle(e1[i])
    if clip_position > 0.0:
        norm = math.sqrt(float(e1[:3] @ e1[:3]))
        if norm > clip_position:
            e1[:3] *= clip_position / norm
    if clip_angle > 0.0:
        e1[3:] = np.clip(e1[3:], -clip_angle, clip_angle)
    return e1, eta_dot - eta_d_dot


def wrench_limits(vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """Per-DOF pure capacity [X, Y, Z, K, M, N] of the thruster layout (lower <= 0 <= upper).

    An unactuated DOF gets limits 0 (the law's command there is dropped, as allocation would).
    """
    B = allocation_matrix(vehicle.thrusters)
    lo_t = [t.min_thrust for t in vehicle.thrusters]
    hi_t = [t.max_thrust for t in vehicle.thrusters]
    lo, hi = np.zeros(6), np.zeros(6)
    for j in range(6):
        e = np.eye(6)[j]
        hi[j] = max_pure_wrench(B, lo_t, hi_t, e)[0]
        lo[j] = -max_pure_wrench(B, lo_t, hi_t, -e)[0]
    return lo, hi


LIMIT_KEYS = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")
MAX_WRENCH = 1e6


def limit_specs() -> list[ParamSpec]:
    """`limits.<axis>_min/_max`: 0 means "the vehicle's pure capacity" (computed from its thrusters)."""
    specs = []
    for k in LIMIT_KEYS:
        specs.append(ParamSpec(f"limits.{k}_min", 0.0, f"Lowest {k} command (N or N·m, FRD); 0 = the vehicle's "
                               "pure capacity.", minimum=-MAX_WRENCH, maximum=0.0))
        specs.append(ParamSpec(f"limits.{k}_max", 0.0, f"Highest {k} command (N or N·m, FRD); 0 = the vehicle's "
                               "pure capacity.", minimum=0.0, maximum=MAX_WRENCH))
    return specs


LIMIT_DEFAULTS = {spec.name: spec.default for spec in limit_specs()}


def resolve_limits(p: dict[str, float], vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """The law's clip box: explicit limits where given, the vehicle's capacity where 0."""
    lo_v, hi_v = wrench_limits(vehicle)
    lo = np.array([p[f"limits.{k}_min"] or lo_v[i] for i, k in enumerate(LIMIT_KEYS)])
    hi = np.array([p[f"limits.{k}_max"] or hi_v[i] for i, k in enumerate(LIMIT_KEYS)])
    return lo, hi

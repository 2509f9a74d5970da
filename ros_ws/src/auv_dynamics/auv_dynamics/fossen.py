"""Fossen 6-DOF rigid body + hydrodynamics, as a pure function of state (no ROS, no clock).

    M ν̇ + C_RB(ν) ν + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ + τ_env + M_A ν̇_c

M = M_RB + M_A is constant, so ν̇ is obtained by one multiplication with a precomputed M⁻¹:
no lagged or filtered acceleration (the UUV Simulator instability). ν_r = ν - ν_c is the velocity
relative to an irrotational current, constant in NED; seen from the rotating body its velocity
changes, ν̇_c = [-ω × v_c^b; 0], and the added-mass force acts on the relative acceleration
(Fossen 2011 §10.3), hence the M_A ν̇_c term. With it the model is Galilean invariant: the motion
relative to the water does not depend on the current.

Locked DOFs (a 4-DOF ROV with roll and pitch held, `locked_dofs` in the vehicle file) are
rigid constraints: their ν is read as 0 and their ν̇ is 0, and the free DOFs obey the reduced
system M_ff ν̇_f = rhs_f (the constraint forces take up the rest). The reduced inverse is stored
in the same 6x6 slot as M⁻¹, so locked rows come out as exact zeros at no cost per call.

State x (13,) = [p_ned (3), q body->NED [w, x, y, z] (4), ν = [u v w p q r] FRD (6)].
The hot path works on Python floats: for 6x6 algebra, numpy call overhead costs more than the maths.
That Python is the reference; compiled_fossen.py mirrors it to the bit in numba, and the `physics`
option (or AUV_PHYSICS, physics_backend.py) picks which one runs.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from auv_common.rigid_body import rigid_body_mass_matrix
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler, rotation_matrix, skew
from auv_common.vehicle import VehicleParams
from auv_dynamics.physics_backend import COMPILED, kernel_vector, optional_vector, resolve_physics

__all__ = [
    "FossenModel",
    "coriolis_from_mass",
    "euler_from_quaternion",
    "quaternion_from_euler",
    "rotation_matrix",
]

STATE_SIZE = 13
POS, QUAT, NU = slice(0, 3), slice(3, 7), slice(7, 13)


def coriolis_from_mass(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(ν) = [0, -S(M11ν1 + M12ν2); -S(M11ν1 + M12ν2), -S(M21ν1 + M22ν2)] (Fossen Thm 3.2, eq. 6.43).

    Skew-symmetric for any symmetric M, so Coriolis forces do no work; with M_RB (incl. r_g) it is
    the Lagrangian C_RB, with M_A it is C_A.
    """
    momentum = np.asarray(M, dtype=float) @ np.asarray(nu, dtype=float)
    S1, S2 = skew(momentum[:3]), skew(momentum[3:])
    return np.block([[np.zeros((3, 3)), -S1], [-S1, -S2]])


def _rows(M: np.ndarray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in row) for row in np.asarray(M, dtype=float))


def constrained_inverse(M: np.ndarray, locked: Sequence[int] = ()) -> np.ndarray:
    """6x6 P with P[f, f] = M_ff⁻¹ and zeros in locked rows/columns: ν̇ = P rhs solves M_ff ν̇_f = rhs_f."""
    free = [i for i in range(6) if i not in set(locked)]
    factor = cho_factor(np.asarray(M, dtype=float)[np.ix_(free, free)])  # raises LinAlgError unless SPD
    inverse = cho_solve(factor, np.eye(len(free)))
    P = np.zeros((6, 6))
    P[np.ix_(free, free)] = 0.5 * (inverse + inverse.T)
    return P


class FossenModel:
    """Equations of motion of one vehicle; construct once, call derivative() per RK4 stage.

    physics: "python" (the reference), "compiled" (numba, same bits) or "auto"; None reads AUV_PHYSICS.
    """

    def __init__(self, params: VehicleParams, physics: str | None = None) -> None:
        if params.model != "fossen":
            raise ValueError(f"FossenModel cannot simulate model {params.model!r}")
        self.params = params
        self.physics = resolve_physics(physics)
        self.locked = params.locked_dofs
        self._locked_state = tuple(7 + i for i in self.locked)  # ν entries read as 0 by the dynamics
        self._d_lin = tuple(float(v) for v in params.linear_damping)
        self._d_quad = tuple(float(v) for v in params.quadratic_damping)
        self._net_weight = params.weight - params.buoyancy  # W - B, > 0 sinks
        # restoring moment = (W r_g - B r_b) × k, k = R^T e_z (direction of gravity in body axes)
        self._arm = tuple(float(v) for v in params.weight * params.r_g - params.buoyancy * params.r_b)
        self._set_mass(params.rigid_body_mass_matrix, np.array(params.added_mass))

    def _set_mass(self, M_rb: np.ndarray, M_a: np.ndarray) -> None:
        self.M_rb = M_rb
        self.M_a = M_a
        self.M = M_rb + M_a
        self.M_inv = constrained_inverse(self.M, self.locked)  # = M⁻¹ when nothing is locked
        self._M_rb = _rows(self.M_rb)
        self._M_a = _rows(self.M_a)
        self._M_inv = _rows(self.M_inv)
        if self.physics == COMPILED:
            from auv_dynamics import compiled_fossen

            self._kernels = compiled_fossen.KERNELS
            self._constants = compiled_fossen.pack(self._M_rb, self._M_a, self._M_inv, self._d_lin, self._d_quad,
                                                   self._net_weight, self._arm, self._locked_state)

    def with_mass_scale(self, mass: float = 1.0, inertia: float = 1.0, added_mass: float = 1.0) -> FossenModel:
        """A copy with m·mass, I_G·inertia and M_A·added_mass in M; W − B, restoring arm and damping unchanged.

        This is a neutral payload at the CG (its weight balanced by its own buoyancy): it changes
        what the thrusters must accelerate, not the trim. Cheap enough to call every physics step.
        """
        for name, value in (("mass", mass), ("inertia", inertia), ("added_mass", added_mass)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} scale must be finite and > 0, got {value!r}")
        model = copy.copy(self)
        p = self.params
        model._set_mass(rigid_body_mass_matrix(p.mass * mass, p.inertia * inertia, p.r_g), p.added_mass * added_mass)
        return model

    def constrain_state(self, x: np.ndarray) -> np.ndarray:
        """x with locked velocities zeroed and locked roll/pitch levelled (yaw kept); call once on the initial state."""
        x = np.array(x, dtype=float)
        if not self.locked:
            return x
        x[list(self._locked_state)] = 0.0
        if 3 in self.locked or 4 in self.locked:
            roll, pitch, yaw = euler_from_quaternion(x[QUAT])
            x[QUAT] = quaternion_from_euler(0.0 if 3 in self.locked else roll, 0.0 if 4 in self.locked else pitch, yaw)
        return x

    # -- public, readable forms (tests, controllers, documentation) ---------------------------------

    def coriolis_rigid_body(self, nu: np.ndarray) -> np.ndarray:
        """C_RB(ν) 6x6, Lagrangian parametrisation including r_g."""
        return coriolis_from_mass(self.M_rb, nu)

    def coriolis_added_mass(self, nu_r: np.ndarray) -> np.ndarray:
        """C_A(ν_r) 6x6 from the full M_A."""
        return coriolis_from_mass(self.M_a, nu_r)

    def damping(self, nu_r: np.ndarray) -> np.ndarray:
        """D(ν_r) = diag(linear) + diag(quadratic)·|ν_r|."""
        p = self.params
        return np.diag(p.linear_damping + p.quadratic_damping * np.abs(np.asarray(nu_r, dtype=float)))

    def restoring(self, q: np.ndarray) -> np.ndarray:
        """g(η): gravity at r_g and buoyancy at r_b, moved to the body frame (Fossen eq. 4.6 generalised)."""
        R = rotation_matrix(q)
        f_g = R.T @ np.array([0.0, 0.0, self.params.weight])
        f_b = -R.T @ np.array([0.0, 0.0, self.params.buoyancy])
        return -np.concatenate([f_g + f_b, np.cross(self.params.r_g, f_g) + np.cross(self.params.r_b, f_b)])

    def relative_velocity(self, x: np.ndarray, current_ned: Sequence[float] | None = None) -> np.ndarray:
        """ν_r = ν - [R^T v_c; 0]: the velocity the hydrodynamics feel."""
        x = np.asarray(x, dtype=float)
        nu_r = np.array(x[NU])
        if current_ned is not None:
            nu_r[:3] -= rotation_matrix(x[QUAT]).T @ np.asarray(current_ned, dtype=float)
        return nu_r

    # -- hot path -------------------------------------------------------------------------------------

    def acceleration(
        self,
        x: np.ndarray,
        tau: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ν̇ (6,) in FRD for generalised force τ (thrusters, FRD) and an extra wrench τ_env."""
        if self.physics == COMPILED:
            return self._kernels.acceleration(*self._kernel_args(x, tau, current_ned, tau_env))
        return np.array(self._evaluate(x, tau, current_ned, tau_env)[1])

    def derivative(
        self,
        x: np.ndarray,
        tau: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ẋ (13,) = [R(q) ν1, ½ q ⊗ [0, ω], ν̇]."""
        if self.physics == COMPILED:
            return self._kernels.derivative(*self._kernel_args(x, tau, current_ned, tau_env))
        p_dot, nu_dot, q_dot = self._evaluate(x, tau, current_ned, tau_env)
        return np.array(p_dot + q_dot + nu_dot)

    def compiled_step(
        self,
        x: np.ndarray,
        tau: Sequence[float],
        dt: float,
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """integrator.step_vehicle in one kernel call (physics == "compiled" only): the RK4 step, renormalised."""
        x, tau, current, has_current, env, has_env, k = self._kernel_args(x, tau, current_ned, tau_env)
        return self._kernels.step(x, tau, float(dt), current, has_current, env, has_env, k)

    def _kernel_args(self, x, tau, current_ned, tau_env) -> tuple:
        current, has_current = optional_vector(current_ned, 3, "current_ned")
        env, has_env = optional_vector(tau_env, 6, "tau_env")
        return (kernel_vector(x, 13, "state"), kernel_vector(tau, 6, "tau"), current, has_current, env, has_env,
                self._constants)

    def _evaluate(self, x, tau, current_ned, tau_env):
        s = x.tolist() if isinstance(x, np.ndarray) else list(x)
        for i in self._locked_state:
            s[i] = 0.0
        _, _, _, qw, qx, qy, qz, u, v, w, p, q, r = s
        # rotation from the normalised quaternion (RK4 stages are slightly off the unit sphere)
        k = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        a, b, c, d = qw * k, qx * k, qy * k, qz * k
        R11, R12, R13 = 1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - d * a), 2.0 * (b * d + c * a)
        R21, R22, R23 = 2.0 * (b * c + d * a), 1.0 - 2.0 * (b * b + d * d), 2.0 * (c * d - b * a)
        R31, R32, R33 = 2.0 * (b * d - c * a), 2.0 * (c * d + b * a), 1.0 - 2.0 * (b * b + c * c)

        p_dot = [R11 * u + R12 * v + R13 * w, R21 * u + R22 * v + R23 * w, R31 * u + R32 * v + R33 * w]
        q_dot = [
            0.5 * (-qx * p - qy * q - qz * r),
            0.5 * (qw * p + qy * r - qz * q),
            0.5 * (qw * q - qx * r + qz * p),
            0.5 * (qw * r + qx * q - qy * p),
        ]

        rhs = tau.tolist() if isinstance(tau, np.ndarray) else [float(t) for t in tau]
        if tau_env is not None:
            env = tau_env.tolist() if isinstance(tau_env, np.ndarray) else tau_env
            rhs = [rhs[i] + env[i] for i in range(6)]

        # C_RB(ν) ν, Kirchhoff form: [ω × P1; ν1 × P1 + ω × P2] with P = M_RB ν
        P = [m0 * u + m1 * v + m2 * w + m3 * p + m4 * q + m5 * r for m0, m1, m2, m3, m4, m5 in self._M_rb]
        rhs[0] -= q * P[2] - r * P[1]
        rhs[1] -= r * P[0] - p * P[2]
        rhs[2] -= p * P[1] - q * P[0]
        rhs[3] -= v * P[2] - w * P[1] + q * P[5] - r * P[4]
        rhs[4] -= w * P[0] - u * P[2] + r * P[3] - p * P[5]
        rhs[5] -= u * P[1] - v * P[0] + p * P[4] - q * P[3]

        ur, vr, wr = u, v, w
        if current_ned is not None:
            cn, ce, cd = (current_ned.tolist() if isinstance(current_ned, np.ndarray) else current_ned)
            cx = R11 * cn + R21 * ce + R31 * cd  # v_c in body axes, R^T v_c
            cy = R12 * cn + R22 * ce + R32 * cd
            cz = R13 * cn + R23 * ce + R33 * cd
            ur, vr, wr = u - cx, v - cy, w - cz
            # + M_A ν̇_c with ν̇_c = [-ω × v_c^b; 0]: added mass reacts to the relative acceleration
            ax, ay, az = -(q * cz - r * cy), -(r * cx - p * cz), -(p * cy - q * cx)
            for i, row in enumerate(self._M_a):
                rhs[i] += row[0] * ax + row[1] * ay + row[2] * az

        # C_A(ν_r) ν_r, same form with P = M_A ν_r
        P = [m0 * ur + m1 * vr + m2 * wr + m3 * p + m4 * q + m5 * r for m0, m1, m2, m3, m4, m5 in self._M_a]
        rhs[0] -= q * P[2] - r * P[1]
        rhs[1] -= r * P[0] - p * P[2]
        rhs[2] -= p * P[1] - q * P[0]
        rhs[3] -= vr * P[2] - wr * P[1] + q * P[5] - r * P[4]
        rhs[4] -= wr * P[0] - ur * P[2] + r * P[3] - p * P[5]
        rhs[5] -= ur * P[1] - vr * P[0] + p * P[4] - q * P[3]

        # D(ν_r) ν_r
        for i, n in enumerate((ur, vr, wr, p, q, r)):
            rhs[i] -= (self._d_lin[i] + self._d_quad[i] * abs(n)) * n

        # -g(η) = [(W - B) k; (W r_g - B r_b) × k], k = R^T e_z = (R31, R32, R33)
        dw = self._net_weight
        ax, ay, az = self._arm
        rhs[0] += dw * R31
        rhs[1] += dw * R32
        rhs[2] += dw * R33
        rhs[3] += ay * R33 - az * R32
        rhs[4] += az * R31 - ax * R33
        rhs[5] += ax * R32 - ay * R31

        f0, f1, f2, f3, f4, f5 = rhs
        nu_dot = [m0 * f0 + m1 * f1 + m2 * f2 + m3 * f3 + m4 * f4 + m5 * f5 for m0, m1, m2, m3, m4, m5 in self._M_inv]
        return p_dot, nu_dot, q_dot

"""NPS AUV II / SDV Mk 9: the nonlinear 6-DOF Gertler–Hagen model of Chism (1990)'s listing, in SI.

Why a second model beside fossen.py: the thesis's plant is not M ν̇ + C ν + D ν + g = τ with
diagonal drag, but the "standard submarine equations" of its FORTRAN listing (Appendix A, FP(1)–FP(6)):
94 prime coefficients (three of them zero), cross-flow drag by strip integration over nine
stations and an rpm-driven propeller law. The coefficients mean something only in that form, and
the thesis's linear design model (a11 … b2) and autopilot gains were derived from it.
Reading notes: shared/reference/notes/seed_000_notes.md §1.

    M ν̇_r = F(ν_r, η, δr, δs, δb, n),   ν̇ = ν̇_r + [-ω × v_c^b; 0]

The hydrodynamics, the rigid-body terms and the propeller all see the velocity relative to the
water, ν_r = ν - [R^T v_c; 0], as the listing's u, v, w are. For a uniform current constant in NED
this is exact (the rigid-body equations keep their form in ν_r) and Galilean invariant; the
thesis adds the current to the position rates instead, which is the same motion.

Units: the equations are unit-consistent once A0 is read as the propeller disc area (notes §1.7),
so the prime coefficients stay nondimensional and scale with (ρ/2)L^k in whatever units ρ and L are
given; the loader converts the thesis's ft–slug–lbf file to SI.

Actuators: u = [δr rudder, δs stern planes, δb bow planes (rad), n propeller (rpm)]. Commands
beyond the listing's limits (±0.4 rad, ±500 rpm) are clipped inside the model, as the listing
clips DR, DS and RPM; the listing's bow-plane law DB = -DS is the autopilot's job, and actuator
dynamics (servo lag, shaft inertia) are not modelled here.

Deliberate departures from the FORTRAN (each changes nothing the thesis evaluates):
* the listing's minimum-speed guard overwrites the state U with 0.1 ft/s; here it only enters the
  propeller law (η, Re, ε and the (ρ/2)L²u²X_prop term), the state is left alone;
* the listing drops the whole cross-flow drag when any station's cross-flow speed is below 1e-6;
  here only that station's integrand is zero (its limit anyway), so the drag stays continuous;
* the Euler-angle kinematics and first-order Euler integration become the simulator's quaternion
  and RK4.
The propeller law is the thesis's forward-flight fit: for u < 0 it is not physical (η flips sign).

This Python is the reference; compiled_nps_auv2.py mirrors the hot path to the bit in numba, and the
`physics` option (or AUV_PHYSICS, physics_backend.py) picks which one runs.
"""


from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_common.nps_auv2_params import ACTUATOR_KINDS, ACTUATOR_NAMES, MODEL, POWER, NpsAuv2Params
from auv_dynamics.physics_backend import COMPILED, kernel_vector, optional_vector, resolve_physics


def trapezoid_weights(x: np.ndarray) -> np.ndarray:
    """w with Σ w_k f_k = the trapezoid rule over the stations x (the listing's TRAP)."""
    x = np.asarray(x, dtype=float)
    w = np.zeros_like(x)
    h = np.diff(x)
    w[:-1] += 0.5 * h
    w[1:] += 0.5 * h
    return w


class NpsAuv2Model:
    """Equations of motion of one NPS AUV II; construct once, call derivative() per RK4 stage.

    physics: "python" (the reference), "compiled" (numba, same bits) or "auto"; None reads AUV_PHYSICS.
    """

    actuator_names = ACTUATOR_NAMES
    actuator_kinds = ACTUATOR_KINDS

    def __init__(self, params: NpsAuv2Params, physics: str | None = None) -> None:
        if params.model != MODEL:
            raise ValueError(f"NpsAuv2Model cannot simulate model {params.model!r}")
        self.params = params
        self.physics = resolve_physics(physics)
        self.M = params.mass_matrix
        self.M_inv = np.linalg.inv(self.M)
        self._M_inv = tuple(tuple(float(v) for v in row) for row in self.M_inv)
        p = params
        c = {name: p.dimensional(name) for name in POWER}  # every coefficient with its (ρ/2)L^k
        self._x = (
            c["Xpp"], c["Xqq"], c["Xrr"], c["Xpr"], c["Xwq"], c["Xvp"], c["Xvr"], c["Xqds"], c["Xqdb"], c["Xrdr"],
            c["Xvv"], c["Xww"], c["Xvdr"], c["Xwds"], c["Xwdb"], c["Xdsds"], c["Xdbdb"], c["Xdrdr"],
            c["Xqdsn"], c["Xwdsn"], c["Xdsdsn"],
        )
        self._y = (c["Ypq"], c["Yqr"], c["Yp"], c["Yr"], c["Yvq"], c["Ywp"], c["Ywr"], c["Yv"], c["Yvw"], c["Ydr"])
        self._z = (
            c["Zpp"], c["Zpr"], c["Zrr"], c["Zq"], c["Zvp"], c["Zvr"], c["Zw"], c["Zvv"], c["Zds"], c["Zdb"],
            c["Zqn"], c["Zwn"], c["Zdsn"],
        )
        self._k = (
            c["Kpq"], c["Kqr"], c["Kp"], c["Kr"], c["Kvq"], c["Kwp"], c["Kwr"], c["Kv"], c["Kvw"], c["Kpn"],
            c["Kdb"], c["Kprop"],
        )
        self._m = (
            c["Mpp"], c["Mpr"], c["Mrr"], c["Mq"], c["Mvp"], c["Mvr"], c["Mw"], c["Mvv"], c["Mds"], c["Mdb"],
            c["Mqn"], c["Mwn"], c["Mdsn"],
        )
        self._n = (
            c["Npq"], c["Nqr"], c["Np"], c["Nr"], c["Nvq"], c["Nwp"], c["Nwr"], c["Nv"], c["Nvw"], c["Ndr"],
            c["Nprop"],
        )
        I = p.inertia
        self._inertia = (I[0, 0], I[1, 1], I[2, 2], -I[0, 1], -I[0, 2], -I[1, 2])  # Ix Iy Iz Ixy Ixz Iyz
        self._m_rg = (p.mass, *(float(v) for v in p.r_g))
        self._net_weight = p.weight - p.buoyancy
        self._arm = tuple(float(v) for v in p.weight * p.r_g - p.buoyancy * p.r_b)  # (W r_g - B r_b)
        # Strip integral: trapezoid weights folded into C_D·h and C_D·b; empty end stations dropped.
        w = trapezoid_weights(p.stations)
        self._strips = tuple(
            (float(x), float(p.cdy * h * wk), float(p.cdz * b * wk))
            for x, h, b, wk in zip(p.stations, p.heights, p.breadths, w, strict=True)
            if p.cdy * h * wk != 0.0 or p.cdz * b * wk != 0.0
        )
        self._half_rho = 0.5 * p.rho
        self._r2 = p.scale(2)
        self._ct_scale = p.thrust_coefficient * p.length**2 / p.disc_area
        self._ct1_root = math.sqrt(abs(self._ct_scale) + 1.0) - 1.0
        self._limits = (*p.fin_limits, p.max_rpm)
        if self.physics == COMPILED:
            from auv_dynamics import compiled_nps_auv2

            self._kernels = compiled_nps_auv2.KERNELS
            self._constants, self._strip_table = compiled_nps_auv2.pack(self)

    # -- public, readable forms (tests, linearisation, documentation) --------------------------------

    def clamp(self, u: Sequence[float]) -> np.ndarray:
        """The actuator vector the model applies: δ within ±fin limit, n within ±max_rpm."""
        return np.array([max(-lim, min(lim, float(v))) for v, lim in zip(u, self._limits, strict=True)])

    def propulsion(self, u_r: float, rpm: float) -> tuple[float, float]:
        """(X_prop, ε) of the listing's propeller law at relative surge speed u_r and shaft speed n."""
        p = self.params
        sign_u = -1.0 if u_r < 0.0 else 1.0
        up = u_r if abs(u_r) >= p.min_speed else p.min_speed
        eta = p.speed_per_rpm * rpm / up
        ee = eta * abs(eta)
        reynolds = up * p.length / p.viscosity
        cd0 = p.cd0 + p.cd2 * (reynolds - p.reynolds0) ** 2
        sign_n = -1.0 if rpm < 0.0 else 1.0
        eps = -1.0 + sign_n / sign_u * (math.sqrt(abs(self._ct_scale * ee) + 1.0) - 1.0) / self._ct1_root
        return cd0 * (ee - 1.0), eps

    def cross_flow(self, v: float, w: float, q: float, r: float) -> tuple[float, float, float, float]:
        """(Y, Z, M, N) cross-flow drag: the listing's strip integral of C_D·h·(v+xr)² + C_D·b·(w-xq)²."""
        sway = heave = pitch = yaw = 0.0
        for x, ay, az in self._strips:
            vx = v + x * r
            wx = w - x * q
            ucf = math.sqrt(vx * vx + wx * wx)
            if ucf < 1e-6:
                continue
            f = (ay * vx * vx + az * wx * wx) / ucf
            sway += f * vx
            heave += f * wx
            yaw += f * vx * x
            pitch += f * wx * x
        k = self._half_rho
        return -k * sway, -k * heave, k * pitch, -k * yaw

    def generalized_force(
        self, x: np.ndarray, u: Sequence[float], current_ned: Sequence[float] | None = None
    ) -> np.ndarray:
        """F (6,) with M ν̇_r = F: the listing's FP(1)-FP(6) at the clamped actuators (N, N·m)."""
        return np.array(self._evaluate(x, u, current_ned, None)[3])

    # -- hot path -------------------------------------------------------------------------------------

    def acceleration(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ν̇ (6,) in FRD for actuators u = [δr, δs, δb, n] and an extra wrench τ_env (FRD)."""
        if self.physics == COMPILED:
            return self._kernels.acceleration(*self._kernel_args(x, u, current_ned, tau_env))
        return np.array(self._evaluate(x, u, current_ned, tau_env)[1])

    def derivative(
        self,
        x: np.ndarray,
        u: Sequence[float],
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """ẋ (13,) = [R(q) ν1, ½ q ⊗ [0, ω], ν̇]."""
        if self.physics == COMPILED:
            return self._kernels.derivative(*self._kernel_args(x, u, current_ned, tau_env))
        p_dot, nu_dot, q_dot, _ = self._evaluate(x, u, current_ned, tau_env)
        return np.array(p_dot + q_dot + nu_dot)

    def compiled_step(
        self,
        x: np.ndarray,
        u: Sequence[float],
        dt: float,
        current_ned: Sequence[float] | None = None,
        tau_env: Sequence[float] | None = None,
    ) -> np.ndarray:
        """integrator.step_vehicle in one kernel call (physics == "compiled" only): the RK4 step, renormalised."""
        x, u, current, has_current, env, has_env, k, strips = self._kernel_args(x, u, current_ned, tau_env)
        return self._kernels.step(x, u, float(dt), current, has_current, env, has_env, k, strips)

    def _kernel_args(self, x, u, current_ned, tau_env) -> tuple:
        current, has_current = optional_vector(current_ned, 3, "current_ned")
        env, has_env = optional_vector(tau_env, 6, "tau_env")
        return (kernel_vector(x, 13, "state"), kernel_vector(u, 4, "actuators"), current, has_current, env, has_env,
                self._constants, self._strip_table)

    def _evaluate(self, x, act, current_ned, tau_env):
        s = x.tolist() if isinstance(x, np.ndarray) else list(x)
        _, _, _, qw, qx, qy, qz, u, v, w, p, q, r = s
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

        # clamp the actuators to the listing's limits
        lr, ls, lb, ln = self._limits
        a0, a1, a2, a3 = act.tolist() if isinstance(act, np.ndarray) else act
        dr = -lr if a0 < -lr else (lr if a0 > lr else float(a0))
        ds = -ls if a1 < -ls else (ls if a1 > ls else float(a1))
        db = -lb if a2 < -lb else (lb if a2 > lb else float(a2))
        n = -ln if a3 < -ln else (ln if a3 > ln else float(a3))

        # velocity relative to the water: everything below is the listing with u, v, w := u_r, v_r, w_r
        cx = cy = cz = 0.0
        if current_ned is not None:
            cn, ce, cd = current_ned.tolist() if isinstance(current_ned, np.ndarray) else current_ned
            cx = R11 * cn + R21 * ce + R31 * cd
            cy = R12 * cn + R22 * ce + R32 * cd
            cz = R13 * cn + R23 * ce + R33 * cd
            u, v, w = u - cx, v - cy, w - cz

        xprop, eps = self.propulsion(u, n)
        up = u if abs(u) >= self.params.min_speed else self.params.min_speed
        Y_cf, Z_cf, M_cf, N_cf = self.cross_flow(v, w, q, r)

        m, xg, yg, zg = self._m_rg
        Ix, Iy, Iz, Ixy, Ixz, Iyz = self._inertia
        dw = self._net_weight
        ax, ay, az = self._arm
        uu = u * u

        (Xpp, Xqq, Xrr, Xpr, Xwq, Xvp, Xvr, Xqds, Xqdb, Xrdr, Xvv, Xww, Xvdr, Xwds, Xwdb, Xdsds, Xdbdb, Xdrdr,
         Xqdsn, Xwdsn, Xdsdsn) = self._x
        X = (
            m * (v * r - w * q + xg * (q * q + r * r) - yg * p * q - zg * p * r)
            + Xpp * p * p + Xqq * q * q + Xrr * r * r + Xpr * p * r
            + Xwq * w * q + Xvp * v * p + Xvr * v * r + u * q * (Xqds * ds + Xqdb * db) + Xrdr * u * r * dr
            + Xvv * v * v + Xww * w * w + Xvdr * u * v * dr + u * w * (Xwds * ds + Xwdb * db)
            + uu * (Xdsds * ds * ds + Xdbdb * db * db + Xdrdr * dr * dr)
            + (Xqdsn * u * q * ds + Xwdsn * u * w * ds + Xdsdsn * uu * ds * ds) * eps
            + self._r2 * up * up * xprop
            + dw * R31
        )

        Ypq, Yqr, Yp, Yr, Yvq, Ywp, Ywr, Yv, Yvw, Ydr = self._y
        Y = (
            m * (w * p - u * r + yg * (r * r + p * p) - zg * q * r - xg * p * q)
            + Ypq * p * q + Yqr * q * r
            + Yp * u * p + Yr * u * r + Yvq * v * q + Ywp * w * p + Ywr * w * r
            + Yv * u * v + Yvw * v * w + Ydr * uu * dr
            + Y_cf + dw * R32
        )

        Zpp, Zpr, Zrr, Zq, Zvp, Zvr, Zw, Zvv, Zds, Zdb, Zqn, Zwn, Zdsn = self._z
        Z = (
            m * (u * q - v * p + zg * (p * p + q * q) - xg * p * r - yg * q * r)
            + Zpp * p * p + Zpr * p * r + Zrr * r * r
            + Zq * u * q + Zvp * v * p + Zvr * v * r
            + Zw * u * w + Zvv * v * v + uu * (Zds * ds + Zdb * db)
            + (Zqn * u * q + Zwn * u * w + Zdsn * uu * ds) * eps
            + Z_cf + dw * R33
        )

        Kpq, Kqr, Kp, Kr, Kvq, Kwp, Kwr, Kv, Kvw, Kpn, Kdb, Kprop = self._k
        K = (
            (Iy - Iz) * q * r - Ixy * p * r + Iyz * (q * q - r * r) + Ixz * p * q
            + m * (yg * (u * q - v * p) - zg * (w * p - u * r))
            + Kpq * p * q + Kqr * q * r
            + Kp * u * p + Kr * u * r + Kvq * v * q + Kwp * w * p + Kwr * w * r
            + Kv * u * v + Kvw * v * w + Kdb * uu * db
            + Kpn * u * p * eps + Kprop * uu
            + ay * R33 - az * R32
        )

        Mpp, Mpr, Mrr, Mq, Mvp, Mvr, Mw, Mvv, Mds, Mdb, Mqn, Mwn, Mdsn = self._m
        M_ = (
            (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q - Ixz * (p * p - r * r)
            + m * (xg * (v * p - u * q) + zg * (v * r - w * q))
            + Mpp * p * p + Mpr * p * r + Mrr * r * r
            + Mq * u * q + Mvp * v * p + Mvr * v * r
            + Mw * u * w + Mvv * v * v + uu * (Mds * ds + Mdb * db)
            + (Mqn * u * q + Mwn * u * w + Mdsn * uu * ds) * eps
            + M_cf + az * R31 - ax * R33
        )

        Npq, Nqr, Np, Nr, Nvq, Nwp, Nwr, Nv, Nvw, Ndr, Nprop = self._n
        N = (
            (Ix - Iy) * p * q + Ixy * (p * p - q * q) + Iyz * p * r - Ixz * q * r
            + m * (xg * (w * p - u * r) + yg * (w * q - v * r))
            + Npq * p * q + Nqr * q * r
            + Np * u * p + Nr * u * r + Nvq * v * q + Nwp * w * p + Nwr * w * r
            + Nv * u * v + Nvw * v * w + Ndr * uu * dr
            + Nprop * uu
            + N_cf + ax * R32 - ay * R31
        )

        F = [X, Y, Z, K, M_, N]
        rhs = F
        if tau_env is not None:
            env = tau_env.tolist() if isinstance(tau_env, np.ndarray) else tau_env
            rhs = [F[i] + env[i] for i in range(6)]
        f0, f1, f2, f3, f4, f5 = rhs
        nu_dot = [m0 * f0 + m1 * f1 + m2 * f2 + m3 * f3 + m4 * f4 + m5 * f5 for m0, m1, m2, m3, m4, m5 in self._M_inv]
        if current_ned is not None:  # ν̇ = ν̇_r + ν̇_c, ν̇_c = [-ω × v_c^b; 0]
            nu_dot[0] -= q * cz - r * cy
            nu_dot[1] -= r * cx - p * cz
            nu_dot[2] -= p * cy - q * cx
        return p_dot, nu_dot, q_dot, F




__all__ = ["NpsAuv2Model", "trapezoid_weights"]

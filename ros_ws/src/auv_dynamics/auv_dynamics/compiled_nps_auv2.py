"""numba kernels of NpsAuv2Model's hot path (ẋ, ν̇, one RK4 step), bit-identical to nps_auv2.py's reference.

Why a line-by-line mirror: nps_auv2.NpsAuv2Model._evaluate stays the reference; the Gertler–Hagen
sums below are its text, in its order (Python sums left to right; LLVM without fast-math, numba's
default, neither reassociates nor fuses a*b + c into an FMA, and the tests check the machine code).

One libm call needs care: the reference's `(Re - Re0) ** 2` is CPython's float pow, i.e. the C
library's pow(x, 2.0), which is not always x*x (glibc's pow is not correctly rounded: about 1 value
in 1200 differs in the last bit). numba's `**` and LLVM's own pow would both become x*x, so the
kernel calls the process's libm pow through a symbol of its own name, which LLVM cannot recognise
and rewrite. math.sqrt is correctly rounded on both sides.

Self-contained on purpose (numba's cache checks only the defining file); no rclpy, no model objects:
constants come in one packed float64 array and the strip table in another (pack()).
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from llvmlite import binding as llvm
from numba import njit, types

_POW_SYMBOL = "auv_dynamics_libm_pow"
llvm.add_symbol(_POW_SYMBOL, ctypes.cast(ctypes.CDLL(None).pow, ctypes.c_void_p).value)  # the pow CPython calls
libm_pow = types.ExternalFunction(_POW_SYMBOL, types.float64(types.float64, types.float64))

# Layout of the packed constants: M⁻¹ row-major, the six dimensional coefficient groups in the
# reference's tuple order, inertia (Ix Iy Iz Ixy Ixz Iyz), (m, x_g, y_g, z_g), W - B, restoring arm,
# the propeller and strip scalars, actuator limits, and the propeller law's parameters.
M_INV = 0
XC, YC, ZC, KC, MC, NC = 36, 57, 67, 80, 92, 105
INERTIA = 116
M_RG = 122
NET_WEIGHT = 126
ARM = 127
HALF_RHO, R2, CT_SCALE, CT1_ROOT = 130, 131, 132, 133
LIMITS = 134
MIN_SPEED, SPEED_PER_RPM, LENGTH, VISCOSITY, CD0, CD2, REYNOLDS0 = 138, 139, 140, 141, 142, 143, 144
SIZE = 145


def pack(model) -> tuple[np.ndarray, np.ndarray]:
    """(constants, strips (n, 3)) of one NpsAuv2Model, from the very floats its reference reads."""
    p = model.params
    k = np.zeros(SIZE)
    k[M_INV:XC] = np.asarray(model._M_inv, dtype=float).ravel()
    for start, group in zip((XC, YC, ZC, KC, MC, NC), (model._x, model._y, model._z, model._k, model._m, model._n),
                            strict=True):
        k[start:start + len(group)] = group
    if NC + len(model._n) != INERTIA or XC + len(model._x) != YC:
        raise AssertionError("coefficient groups do not fit the packed layout")
    k[INERTIA:M_RG] = model._inertia
    k[M_RG:NET_WEIGHT] = model._m_rg
    k[NET_WEIGHT] = model._net_weight
    k[ARM:HALF_RHO] = model._arm
    k[HALF_RHO], k[R2], k[CT_SCALE], k[CT1_ROOT] = model._half_rho, model._r2, model._ct_scale, model._ct1_root
    k[LIMITS:MIN_SPEED] = model._limits
    k[MIN_SPEED:SIZE] = (p.min_speed, p.speed_per_rpm, p.length, p.viscosity, p.cd0, p.cd2, p.reynolds0)
    strips = np.array(model._strips, dtype=float).reshape(-1, 3)
    return k, strips


@njit(cache=True)
def propulsion(u_r, rpm, k):
    """(X_prop, ε) = NpsAuv2Model.propulsion."""
    sign_u = -1.0 if u_r < 0.0 else 1.0
    up = u_r if abs(u_r) >= k[MIN_SPEED] else k[MIN_SPEED]
    eta = k[SPEED_PER_RPM] * rpm / up
    ee = eta * abs(eta)
    reynolds = up * k[LENGTH] / k[VISCOSITY]
    cd0 = k[CD0] + k[CD2] * libm_pow(reynolds - k[REYNOLDS0], 2.0)
    sign_n = -1.0 if rpm < 0.0 else 1.0
    eps = -1.0 + sign_n / sign_u * (math.sqrt(abs(k[CT_SCALE] * ee) + 1.0) - 1.0) / k[CT1_ROOT]
    return cd0 * (ee - 1.0), eps


@njit(cache=True)
def cross_flow(v, w, q, r, strips, half_rho):
    """(Y, Z, M, N) = NpsAuv2Model.cross_flow."""
    sway = heave = pitch = yaw = 0.0
    for j in range(strips.shape[0]):
        x, ay, az = strips[j, 0], strips[j, 1], strips[j, 2]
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
    k = half_rho
    return -k * sway, -k * heave, k * pitch, -k * yaw


@njit(cache=True)
def _clamp(a, lim):
    return -lim if a < -lim else (lim if a > lim else a)


@njit(cache=True)
def _derivative(x, act, current, has_current, env, has_env, k, strips, out):
    """ẋ into out (13,): [p_dot, q_dot, ν̇], NpsAuv2Model._evaluate statement by statement."""
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    u, v, w, p, q, r = x[7], x[8], x[9], x[10], x[11], x[12]
    s = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    a, b, c, d = qw * s, qx * s, qy * s, qz * s
    R11, R12, R13 = 1.0 - 2.0 * (c * c + d * d), 2.0 * (b * c - d * a), 2.0 * (b * d + c * a)
    R21, R22, R23 = 2.0 * (b * c + d * a), 1.0 - 2.0 * (b * b + d * d), 2.0 * (c * d - b * a)
    R31, R32, R33 = 2.0 * (b * d - c * a), 2.0 * (c * d + b * a), 1.0 - 2.0 * (b * b + c * c)
    out[0] = R11 * u + R12 * v + R13 * w
    out[1] = R21 * u + R22 * v + R23 * w
    out[2] = R31 * u + R32 * v + R33 * w
    out[3] = 0.5 * (-qx * p - qy * q - qz * r)
    out[4] = 0.5 * (qw * p + qy * r - qz * q)
    out[5] = 0.5 * (qw * q - qx * r + qz * p)
    out[6] = 0.5 * (qw * r + qx * q - qy * p)

    dr = _clamp(act[0], k[LIMITS])
    ds = _clamp(act[1], k[LIMITS + 1])
    db = _clamp(act[2], k[LIMITS + 2])
    n = _clamp(act[3], k[LIMITS + 3])

    cx = cy = cz = 0.0
    if has_current:
        cn, ce, cd = current[0], current[1], current[2]
        cx = R11 * cn + R21 * ce + R31 * cd
        cy = R12 * cn + R22 * ce + R32 * cd
        cz = R13 * cn + R23 * ce + R33 * cd
        u, v, w = u - cx, v - cy, w - cz

    xprop, eps = propulsion(u, n, k)
    up = u if abs(u) >= k[MIN_SPEED] else k[MIN_SPEED]
    Y_cf, Z_cf, M_cf, N_cf = cross_flow(v, w, q, r, strips, k[HALF_RHO])
    r2 = k[R2]

    m, xg, yg, zg = k[M_RG], k[M_RG + 1], k[M_RG + 2], k[M_RG + 3]
    Ix, Iy, Iz, Ixy, Ixz, Iyz = k[INERTIA:INERTIA + 6]
    dw = k[NET_WEIGHT]
    ax, ay, az = k[ARM], k[ARM + 1], k[ARM + 2]
    uu = u * u

    (Xpp, Xqq, Xrr, Xpr, Xwq, Xvp, Xvr, Xqds, Xqdb, Xrdr, Xvv, Xww, Xvdr, Xwds, Xwdb, Xdsds, Xdbdb, Xdrdr,
     Xqdsn, Xwdsn, Xdsdsn) = k[XC:YC]
    X = (
        m * (v * r - w * q + xg * (q * q + r * r) - yg * p * q - zg * p * r)
        + Xpp * p * p + Xqq * q * q + Xrr * r * r + Xpr * p * r
        + Xwq * w * q + Xvp * v * p + Xvr * v * r + u * q * (Xqds * ds + Xqdb * db) + Xrdr * u * r * dr
        + Xvv * v * v + Xww * w * w + Xvdr * u * v * dr + u * w * (Xwds * ds + Xwdb * db)
        + uu * (Xdsds * ds * ds + Xdbdb * db * db + Xdrdr * dr * dr)
        + (Xqdsn * u * q * ds + Xwdsn * u * w * ds + Xdsdsn * uu * ds * ds) * eps
        + r2 * up * up * xprop
        + dw * R31
    )

    Ypq, Yqr, Yp, Yr, Yvq, Ywp, Ywr, Yv, Yvw, Ydr = k[YC:ZC]
    Y = (
        m * (w * p - u * r + yg * (r * r + p * p) - zg * q * r - xg * p * q)
        + Ypq * p * q + Yqr * q * r
        + Yp * u * p + Yr * u * r + Yvq * v * q + Ywp * w * p + Ywr * w * r
        + Yv * u * v + Yvw * v * w + Ydr * uu * dr
        + Y_cf + dw * R32
    )

    Zpp, Zpr, Zrr, Zq, Zvp, Zvr, Zw, Zvv, Zds, Zdb, Zqn, Zwn, Zdsn = k[ZC:KC]
    Z = (
        m * (u * q - v * p + zg * (p * p + q * q) - xg * p * r - yg * q * r)
        + Zpp * p * p + Zpr * p * r + Zrr * r * r
        + Zq * u * q + Zvp * v * p + Zvr * v * r
        + Zw * u * w + Zvv * v * v + uu * (Zds * ds + Zdb * db)
        + (Zqn * u * q + Zwn * u * w + Zdsn * uu * ds) * eps
        + Z_cf + dw * R33
    )

    Kpq, Kqr, Kp, Kr, Kvq, Kwp, Kwr, Kv, Kvw, Kpn, Kdb, Kprop = k[KC:MC]
    K = (
        (Iy - Iz) * q * r - Ixy * p * r + Iyz * (q * q - r * r) + Ixz * p * q
        + m * (yg * (u * q - v * p) - zg * (w * p - u * r))
        + Kpq * p * q + Kqr * q * r
        + Kp * u * p + Kr * u * r + Kvq * v * q + Kwp * w * p + Kwr * w * r
        + Kv * u * v + Kvw * v * w + Kdb * uu * db
        + Kpn * u * p * eps + Kprop * uu
        + ay * R33 - az * R32
    )

    Mpp, Mpr, Mrr, Mq, Mvp, Mvr, Mw, Mvv, Mds, Mdb, Mqn, Mwn, Mdsn = k[MC:NC]
    M_ = (
        (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q - Ixz * (p * p - r * r)
        + m * (xg * (v * p - u * q) + zg * (v * r - w * q))
        + Mpp * p * p + Mpr * p * r + Mrr * r * r
        + Mq * u * q + Mvp * v * p + Mvr * v * r
        + Mw * u * w + Mvv * v * v + uu * (Mds * ds + Mdb * db)
        + (Mqn * u * q + Mwn * u * w + Mdsn * uu * ds) * eps
        + M_cf + az * R31 - ax * R33
    )

    Npq, Nqr, Np, Nr, Nvq, Nwp, Nwr, Nv, Nvw, Ndr, Nprop = k[NC:INERTIA]
    N = (
        (Ix - Iy) * p * q + Ixy * (p * p - q * q) + Iyz * p * r - Ixz * q * r
        + m * (xg * (w * p - u * r) + yg * (w * q - v * r))
        + Npq * p * q + Nqr * q * r
        + Np * u * p + Nr * u * r + Nvq * v * q + Nwp * w * p + Nwr * w * r
        + Nv * u * v + Nvw * v * w + Ndr * uu * dr
        + Nprop * uu
        + N_cf + ax * R32 - ay * R31
    )

    f0, f1, f2, f3, f4, f5 = X, Y, Z, K, M_, N
    if has_env:
        f0, f1, f2, f3, f4, f5 = f0 + env[0], f1 + env[1], f2 + env[2], f3 + env[3], f4 + env[4], f5 + env[5]
    for i in range(6):
        o = M_INV + 6 * i
        out[7 + i] = k[o] * f0 + k[o + 1] * f1 + k[o + 2] * f2 + k[o + 3] * f3 + k[o + 4] * f4 + k[o + 5] * f5
    if has_current:  # ν̇ = ν̇_r + ν̇_c, ν̇_c = [-ω × v_c^b; 0]
        out[7] -= q * cz - r * cy
        out[8] -= r * cx - p * cz
        out[9] -= p * cy - q * cx


@njit(cache=True)
def derivative(x, act, current, has_current, env, has_env, k, strips):
    """ẋ (13,) = NpsAuv2Model.derivative."""
    out = np.empty(13)
    _derivative(x, act, current, has_current, env, has_env, k, strips, out)
    return out


@njit(cache=True)
def acceleration(x, act, current, has_current, env, has_env, k, strips):
    """ν̇ (6,) = NpsAuv2Model.acceleration."""
    out = np.empty(13)
    _derivative(x, act, current, has_current, env, has_env, k, strips, out)
    return out[7:].copy()


@njit(cache=True)
def step(x, act, dt, current, has_current, env, has_env, k, strips):
    """integrator.step_vehicle: one RK4 step, actuators, current and τ_env held, quaternion renormalised."""
    h = 0.5 * dt
    k1, k2, k3, k4, xs = np.empty(13), np.empty(13), np.empty(13), np.empty(13), np.empty(13)
    _derivative(x, act, current, has_current, env, has_env, k, strips, k1)
    for i in range(13):
        xs[i] = x[i] + h * k1[i]
    _derivative(xs, act, current, has_current, env, has_env, k, strips, k2)
    for i in range(13):
        xs[i] = x[i] + h * k2[i]
    _derivative(xs, act, current, has_current, env, has_env, k, strips, k3)
    for i in range(13):
        xs[i] = x[i] + dt * k3[i]
    _derivative(xs, act, current, has_current, env, has_env, k, strips, k4)
    sixth = dt / 6.0
    out = np.empty(13)
    for i in range(13):
        out[i] = x[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    norm = math.sqrt(out[3] * out[3] + out[4] * out[4] + out[5] * out[5] + out[6] * out[6])
    for i in range(3, 7):
        out[i] = out[i] / norm
    return out



class Kernels(NamedTuple):
    """The entry points a model holds (numba dispatchers, unlike a module, deep-copy and pickle)."""

    derivative: Callable[..., np.ndarray]
    acceleration: Callable[..., np.ndarray]
    step: Callable[..., np.ndarray]


KERNELS = Kernels(derivative, acceleration, step)

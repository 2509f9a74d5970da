"""numba kernels of FossenModel's hot path (ẋ, ν̇, one RK4 step), bit-identical to fossen.py's reference.

Why a line-by-line mirror: fossen.FossenModel._evaluate stays the reference, and the compiled path is
only worth having if it gives the same bits. Every expression below is the reference's, in its
order: Python evaluates a + b + c left to right on IEEE doubles, and LLVM without fast-math (numba's
default, kept) neither reassociates nor contracts a*b + c into an FMA (tests check the machine code
for FMA instructions). math.sqrt is correctly rounded on both sides; no other libm call is made.
The RK4 combination mirrors integrator.rk4_step's numpy expression element by element, and the
quaternion renormalisation integrator.normalize_quaternion's explicit scalar sum.

Self-contained on purpose: numba's cache checks only the source file that defines a kernel, so a
helper imported from another module could change without invalidating the cached machine code.
No rclpy, no model objects: constants come in one packed float64 array (pack()).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from numba import njit

# Layout of the packed constants: three 6x6 matrices row-major, damping, W - B, restoring arm, and
# one flag per velocity (1.0 = a locked DOF: its ν entry is read as 0).
M_RB, M_A, M_INV = 0, 36, 72
D_LIN, D_QUAD = 108, 114
NET_WEIGHT = 120
ARM = 121
LOCKED = 124
SIZE = 130


def pack(
    M_rb: Sequence[Sequence[float]],
    M_a: Sequence[Sequence[float]],
    M_inv: Sequence[Sequence[float]],
    d_lin: Sequence[float],
    d_quad: Sequence[float],
    net_weight: float,
    arm: Sequence[float],
    locked_state: Sequence[int],
) -> np.ndarray:
    """The constants of one FossenModel as the kernels read them (the model's own float tuples)."""
    k = np.zeros(SIZE)
    k[M_RB:M_A] = np.asarray(M_rb, dtype=float).ravel()
    k[M_A:M_INV] = np.asarray(M_a, dtype=float).ravel()
    k[M_INV:D_LIN] = np.asarray(M_inv, dtype=float).ravel()
    k[D_LIN:D_QUAD] = d_lin
    k[D_QUAD:NET_WEIGHT] = d_quad
    k[NET_WEIGHT] = net_weight
    k[ARM:LOCKED] = arm
    for i in locked_state:  # state indices 7 + DOF
        k[LOCKED + i - 7] = 1.0
    return k


@njit(cache=True)
def _row6(k, o, a0, a1, a2, a3, a4, a5):
    """m0 * a0 + m1 * a1 + ... + m5 * a5 of the row at k[o:o+6], summed left to right like the reference."""
    return k[o] * a0 + k[o + 1] * a1 + k[o + 2] * a2 + k[o + 3] * a3 + k[o + 4] * a4 + k[o + 5] * a5


@njit(cache=True)
def _derivative(x, tau, current, has_current, env, has_env, k, out):
    """ẋ into out (13,): [p_dot, q_dot, ν̇], FossenModel._evaluate statement by statement."""
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    u = 0.0 if k[LOCKED] != 0.0 else x[7]
    v = 0.0 if k[LOCKED + 1] != 0.0 else x[8]
    w = 0.0 if k[LOCKED + 2] != 0.0 else x[9]
    p = 0.0 if k[LOCKED + 3] != 0.0 else x[10]
    q = 0.0 if k[LOCKED + 4] != 0.0 else x[11]
    r = 0.0 if k[LOCKED + 5] != 0.0 else x[12]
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

    f0, f1, f2, f3, f4, f5 = tau[0], tau[1], tau[2], tau[3], tau[4], tau[5]
    if has_env:
        f0, f1, f2, f3, f4, f5 = f0 + env[0], f1 + env[1], f2 + env[2], f3 + env[3], f4 + env[4], f5 + env[5]

    # C_RB(ν) ν, P = M_RB ν
    P0 = _row6(k, M_RB, u, v, w, p, q, r)
    P1 = _row6(k, M_RB + 6, u, v, w, p, q, r)
    P2 = _row6(k, M_RB + 12, u, v, w, p, q, r)
    P3 = _row6(k, M_RB + 18, u, v, w, p, q, r)
    P4 = _row6(k, M_RB + 24, u, v, w, p, q, r)
    P5 = _row6(k, M_RB + 30, u, v, w, p, q, r)
    f0 -= q * P2 - r * P1
    f1 -= r * P0 - p * P2
    f2 -= p * P1 - q * P0
    f3 -= v * P2 - w * P1 + q * P5 - r * P4
    f4 -= w * P0 - u * P2 + r * P3 - p * P5
    f5 -= u * P1 - v * P0 + p * P4 - q * P3

    ur, vr, wr = u, v, w
    if has_current:
        cn, ce, cd = current[0], current[1], current[2]
        cx = R11 * cn + R21 * ce + R31 * cd
        cy = R12 * cn + R22 * ce + R32 * cd
        cz = R13 * cn + R23 * ce + R33 * cd
        ur, vr, wr = u - cx, v - cy, w - cz
        ax, ay, az = -(q * cz - r * cy), -(r * cx - p * cz), -(p * cy - q * cx)
        f0 += k[M_A] * ax + k[M_A + 1] * ay + k[M_A + 2] * az
        f1 += k[M_A + 6] * ax + k[M_A + 7] * ay + k[M_A + 8] * az
        f2 += k[M_A + 12] * ax + k[M_A + 13] * ay + k[M_A + 14] * az
        f3 += k[M_A + 18] * ax + k[M_A + 19] * ay + k[M_A + 20] * az
        f4 += k[M_A + 24] * ax + k[M_A + 25] * ay + k[M_A + 26] * az
        f5 += k[M_A + 30] * ax + k[M_A + 31] * ay + k[M_A + 32] * az

    # C_A(ν_r) ν_r, P = M_A ν_r
    P0 = _row6(k, M_A, ur, vr, wr, p, q, r)
    P1 = _row6(k, M_A + 6, ur, vr, wr, p, q, r)
    P2 = _row6(k, M_A + 12, ur, vr, wr, p, q, r)
    P3 = _row6(k, M_A + 18, ur, vr, wr, p, q, r)
    P4 = _row6(k, M_A + 24, ur, vr, wr, p, q, r)
    P5 = _row6(k, M_A + 30, ur, vr, wr, p, q, r)
    f0 -= q * P2 - r * P1
    f1 -= r * P0 - p * P2
    f2 -= p * P1 - q * P0
    f3 -= vr * P2 - wr * P1 + q * P5 - r * P4
    f4 -= wr * P0 - ur * P2 + r * P3 - p * P5
    f5 -= ur * P1 - vr * P0 + p * P4 - q * P3

    # D(ν_r) ν_r
    f0 -= (k[D_LIN] + k[D_QUAD] * abs(ur)) * ur
    f1 -= (k[D_LIN + 1] + k[D_QUAD + 1] * abs(vr)) * vr
    f2 -= (k[D_LIN + 2] + k[D_QUAD + 2] * abs(wr)) * wr
    f3 -= (k[D_LIN + 3] + k[D_QUAD + 3] * abs(p)) * p
    f4 -= (k[D_LIN + 4] + k[D_QUAD + 4] * abs(q)) * q
    f5 -= (k[D_LIN + 5] + k[D_QUAD + 5] * abs(r)) * r

    # -g(η)
    dw = k[NET_WEIGHT]
    ax, ay, az = k[ARM], k[ARM + 1], k[ARM + 2]
    f0 += dw * R31
    f1 += dw * R32
    f2 += dw * R33
    f3 += ay * R33 - az * R32
    f4 += az * R31 - ax * R33
    f5 += ax * R32 - ay * R31

    for i in range(6):
        out[7 + i] = _row6(k, M_INV + 6 * i, f0, f1, f2, f3, f4, f5)


@njit(cache=True)
def derivative(x, tau, current, has_current, env, has_env, k):
    """ẋ (13,) = FossenModel.derivative."""
    out = np.empty(13)
    _derivative(x, tau, current, has_current, env, has_env, k, out)
    return out


@njit(cache=True)
def acceleration(x, tau, current, has_current, env, has_env, k):
    """ν̇ (6,) = FossenModel.acceleration."""
    out = np.empty(13)
    _derivative(x, tau, current, has_current, env, has_env, k, out)
    return out[7:].copy()


@njit(cache=True)
def step(x, tau, dt, current, has_current, env, has_env, k):
    """integrator.step_vehicle: one RK4 step, τ, current and τ_env held, quaternion renormalised."""
    h = 0.5 * dt
    k1, k2, k3, k4, xs = np.empty(13), np.empty(13), np.empty(13), np.empty(13), np.empty(13)
    _derivative(x, tau, current, has_current, env, has_env, k, k1)
    for i in range(13):
        xs[i] = x[i] + h * k1[i]
    _derivative(xs, tau, current, has_current, env, has_env, k, k2)
    for i in range(13):
        xs[i] = x[i] + h * k2[i]
    _derivative(xs, tau, current, has_current, env, has_env, k, k3)
    for i in range(13):
        xs[i] = x[i] + dt * k3[i]
    _derivative(xs, tau, current, has_current, env, has_env, k, k4)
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

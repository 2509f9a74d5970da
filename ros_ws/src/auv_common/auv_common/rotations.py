"""Attitude helpers for the dynamics core: quaternions [w, x, y, z] body(FRD) -> NED.

The simulator state carries a quaternion (no gimbal lock when the vehicle tumbles); Euler
angles (ZYX, Fossen's roll/pitch/yaw) are only produced for people and for tests.
"""

from __future__ import annotations

import math

import numpy as np

from auv_common.frames import quat_multiply

__all__ = [
    "euler_from_quaternion",
    "quat_multiply",
    "quaternion_from_euler",
    "quaternion_rate",
    "rotation_matrix",
    "rotation_matrix_from_euler",
    "skew",
]


def skew(v: np.ndarray) -> np.ndarray:
    """S(v) with S(v) @ b = v x b (Fossen's cross-product operator)."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation_matrix(q: np.ndarray) -> np.ndarray:
    """R(q), body -> NED (Fossen eq. 2.72); q is normalised first so RK4 stages stay orthonormal."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
            [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
            [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


def rotation_matrix_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R_nb(Θ) = Rz(ψ) Ry(θ) Rx(φ) written out (thesis eq. 2.4): an independent check of R(q)."""
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def quaternion_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion of the ZYX Euler angles (q = qz(ψ) ⊗ qy(θ) ⊗ qx(φ))."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def euler_from_quaternion(q: np.ndarray) -> tuple[float, float, float]:
    """ZYX (roll, pitch, yaw) in rad; pitch is clamped at ±90° where roll and yaw are not unique."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quaternion_rate(q: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """q̇ = ½ q ⊗ [0, ω] with ω the body (FRD) rate: the same as Fossen's T_q(q) ω."""
    return 0.5 * quat_multiply(np.asarray(q, dtype=float), np.concatenate(([0.0], np.asarray(omega, float))))

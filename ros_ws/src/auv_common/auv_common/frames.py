"""The one place where marine NED/FRD meets ROS ENU/FLU (REP-103/105).

Cores integrate and control in NED (world) / FRD (body), as in Fossen and the seeds.
Every public topic is ENU (`map`) / FLU (`base_link`). Nodes convert with these
functions only, so a sign error can live in exactly one file.
"""

from __future__ import annotations

import math

import numpy as np

# REP-105 frame ids: the default of every node's `frames.map` / `frames.base_link` parameter.
MAP_FRAME = "map"
BASE_FRAME = "base_link"

# Proper rotations (det = +1) between the conventions. Both are their own inverse.
R_ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
R_FLU_FROM_FRD = np.diag([1.0, -1.0, -1.0])

# The same rotations as unit quaternions [w, x, y, z].
_Q_ENU_FROM_NED = np.array([0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0])
_Q_FRD_FROM_FLU = np.array([0.0, 1.0, 0.0, 0.0])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of quaternions stored [w, x, y, z]."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def _canonical(q: np.ndarray) -> np.ndarray:
    """Unit quaternion with w >= 0, so that equal rotations give equal numbers."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    return -q if q[0] < 0.0 else q


def ned_to_enu(v_ned: np.ndarray) -> np.ndarray:
    """World vector (position, velocity) from NED to ENU."""
    v = np.asarray(v_ned, dtype=float)
    return np.array([v[1], v[0], -v[2]])


def enu_to_ned(v_enu: np.ndarray) -> np.ndarray:
    """World vector from ENU to NED (the map is its own inverse)."""
    return ned_to_enu(v_enu)


def frd_to_flu(v_frd: np.ndarray) -> np.ndarray:
    """Body vector (velocity, rate, force, moment) from FRD to FLU."""
    v = np.asarray(v_frd, dtype=float)
    return np.array([v[0], -v[1], -v[2]])


def flu_to_frd(v_flu: np.ndarray) -> np.ndarray:
    """Body vector from FLU to FRD (the map is its own inverse)."""
    return frd_to_flu(v_flu)


def wrench_frd_to_flu(tau_frd: np.ndarray) -> np.ndarray:
    """Six-vector [force, moment] from FRD to FLU."""
    tau = np.asarray(tau_frd, dtype=float)
    return np.concatenate([frd_to_flu(tau[:3]), frd_to_flu(tau[3:])])


def wrench_flu_to_frd(tau_flu: np.ndarray) -> np.ndarray:
    """Six-vector [force, moment] (or twist [linear, angular]) from FLU to FRD."""
    return wrench_frd_to_flu(tau_flu)


def quat_ned_frd_to_enu_flu(q_ned_frd: np.ndarray) -> np.ndarray:
    """Attitude body(FRD)->NED as the ROS attitude body(FLU)->ENU, both [w, x, y, z]."""
    q = quat_multiply(quat_multiply(_Q_ENU_FROM_NED, np.asarray(q_ned_frd, float)), _Q_FRD_FROM_FLU)
    return _canonical(q)


def quat_enu_flu_to_ned_frd(q_enu_flu: np.ndarray) -> np.ndarray:
    """Inverse of quat_ned_frd_to_enu_flu."""
    q = quat_multiply(quat_multiply(_Q_ENU_FROM_NED, np.asarray(q_enu_flu, float)), _Q_FRD_FROM_FLU)
    return _canonical(q)


def yaw_ned_to_enu(psi_ned: float) -> float:
    """Heading (0 = north, clockwise) as ROS yaw (0 = east, counter-clockwise), wrapped."""
    return wrap_angle(math.pi / 2.0 - psi_ned)


def yaw_enu_to_ned(yaw_enu: float) -> float:
    """ROS yaw as marine heading, wrapped to (-pi, pi]."""
    return wrap_angle(math.pi / 2.0 - yaw_enu)


def covariance_ned_to_enu(cov_ned: np.ndarray) -> np.ndarray:
    """3x3 covariance of a world vector from NED to ENU."""
    return R_ENU_FROM_NED @ np.asarray(cov_ned, float) @ R_ENU_FROM_NED.T


def covariance_frd_to_flu(cov_frd: np.ndarray) -> np.ndarray:
    """3x3 covariance of a body vector from FRD to FLU."""
    return R_FLU_FROM_FRD @ np.asarray(cov_frd, float) @ R_FLU_FROM_FRD.T


def wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi

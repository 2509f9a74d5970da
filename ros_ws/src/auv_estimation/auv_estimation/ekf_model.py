"""Kinematic process model of the 12-state EKF and its analytic Jacobian.

State x = [N, E, D, roll, pitch, yaw, u, v, w, p, q, r] (NED world, FRD body):
    d(N,E,D)/dt      = R(roll, pitch, yaw) [u, v, w]
    d(rpy)/dt        = T(roll, pitch) [p, q, r]
    d[u, v, w]/dt    = 0, or f + R^T g_ned - omega x nu1 with the IMU specific force f
    d[p, q, r]/dt    = 0
Body velocities held constant make a constant-rate turn an exact solution, which is how
an AUV mostly moves; everything else is left to the white acceleration noise in Q.
"""

from __future__ import annotations

import math

import numpy as np

N_STATES = 12
POS = slice(0, 3)
ATT = slice(3, 6)
LIN = slice(6, 9)
ANG = slice(9, 12)

# The Euler-rate map T has 1/cos(pitch); an AUV never flies vertically, so near ±90 deg the
# rates saturate at this cosine instead of diverging (the estimate stays finite, not exact).
MIN_COS_PITCH = math.cos(math.radians(89.0))


def _trig(x: np.ndarray) -> tuple[float, ...]:
    """sin/cos of roll, pitch, yaw, with cos(pitch) kept away from zero."""
    sphi, cphi = math.sin(x[3]), math.cos(x[3])
    sth, cth = math.sin(x[4]), math.cos(x[4])
    if abs(cth) < MIN_COS_PITCH:
        cth = math.copysign(MIN_COS_PITCH, cth)
    spsi, cpsi = math.sin(x[5]), math.cos(x[5])
    return sphi, cphi, sth, cth, spsi, cpsi


def rotation_from_euler(sphi: float, cphi: float, sth: float, cth: float, spsi: float, cpsi: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), body FRD -> NED."""
    return np.array(
        [
            [cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth],
            [spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi],
            [-sth, cth * sphi, cth * cphi],
        ]
    )


def derivative(x: np.ndarray, specific_force: np.ndarray | None, gravity: float) -> np.ndarray:
    """dx/dt of the process model; specific_force None means constant body velocity.

    Written out in scalars (no temporary matrices): RK4 calls it four times per sub-step.
    """
    sphi, cphi, sth, cth, spsi, cpsi = _trig(x)
    u, v, w, p, q, r = (float(c) for c in x[6:12])
    # body velocity in the yaw-pitch-roll chain: first roll, then pitch, then yaw
    v1 = cphi * v - sphi * w
    w1 = sphi * v + cphi * w
    u2 = cth * u + sth * w1
    a = sphi * q + cphi * r
    dx = [
        cpsi * u2 - spsi * v1,
        spsi * u2 + cpsi * v1,
        -sth * u + cth * w1,
        p + a * sth / cth,
        cphi * q - sphi * r,
        a / cth,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ]
    if specific_force is not None:
        # kinematic body acceleration = f + R^T g - omega x nu1 (the IMU's specific force, auv_common.samples.ImuSample)
        dx[6] = specific_force[0] - gravity * sth - (q * w - r * v)
        dx[7] = specific_force[1] + gravity * cth * sphi - (r * u - p * w)
        dx[8] = specific_force[2] + gravity * cth * cphi - (p * v - q * u)
    return np.array(dx)


def jacobian(x: np.ndarray, specific_force: np.ndarray | None, gravity: float) -> np.ndarray:
    """A = d(derivative)/dx, analytic (checked against finite differences in the tests)."""
    sphi, cphi, sth, cth, spsi, cpsi = _trig(x)
    u, v, w, p, q, r = x[6:12]
    R = rotation_from_euler(sphi, cphi, sth, cth, spsi, cpsi)
    A = np.zeros((N_STATES, N_STATES))
    ned_dot = R @ x[LIN]
    # position w.r.t. roll, pitch, yaw
    A[0, 3] = (spsi * sphi + cpsi * sth * cphi) * v + (spsi * cphi - cpsi * sphi * sth) * w
    A[1, 3] = (-cpsi * sphi + cphi * sth * spsi) * v + (-cpsi * cphi - sth * spsi * sphi) * w
    A[2, 3] = cth * cphi * v - cth * sphi * w
    A[0, 4] = cpsi * (-sth * u + cth * sphi * v + cth * cphi * w)
    A[1, 4] = spsi * (-sth * u + cth * sphi * v + cth * cphi * w)
    A[2, 4] = -cth * u - sth * sphi * v - sth * cphi * w
    A[0, 5] = -ned_dot[1]
    A[1, 5] = ned_dot[0]
    A[POS, LIN] = R
    # Euler rates w.r.t. roll, pitch and body rates
    a = sphi * q + cphi * r
    b = cphi * q - sphi * r
    tth = sth / cth
    A[3, 3] = b * tth
    A[3, 4] = a / (cth * cth)
    A[4, 3] = -a
    A[5, 3] = b / cth
    A[5, 4] = a * tth / cth
    A[3, 9:12] = (1.0, sphi * tth, cphi * tth)
    A[4, 9:12] = (0.0, cphi, -sphi)
    A[5, 9:12] = (0.0, sphi / cth, cphi / cth)
    if specific_force is not None:
        # gravity in body axes g [-sth, cth sphi, cth cphi] and -omega x nu1
        A[6, 4] = -gravity * cth
        A[7, 3] = gravity * cth * cphi
        A[7, 4] = -gravity * sth * sphi
        A[8, 3] = -gravity * cth * sphi
        A[8, 4] = -gravity * sth * cphi
        # d(-omega x nu1)/d nu1 = -[omega]x ; d/d omega = +[nu1]x
        A[6:9, 6:9] = [[0.0, r, -q], [-r, 0.0, p], [q, -p, 0.0]]
        A[6:9, 9:12] = [[0.0, -w, v], [w, 0.0, -u], [-v, u, 0.0]]
    return A


def rk4_step(x: np.ndarray, h: float, specific_force: np.ndarray | None, gravity: float) -> np.ndarray:
    """Mean propagation over h with the input held constant (4th-order Runge-Kutta)."""
    k1 = derivative(x, specific_force, gravity)
    k2 = derivative(x + 0.5 * h * k1, specific_force, gravity)
    k3 = derivative(x + 0.5 * h * k2, specific_force, gravity)
    k4 = derivative(x + h * k3, specific_force, gravity)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def euler_rate_matrix(roll: float, pitch: float) -> np.ndarray:
    """T with d(rpy)/dt = T [p, q, r]; also maps a small body rotation vector to Euler errors."""
    sphi, cphi = math.sin(roll), math.cos(roll)
    sth, cth = math.sin(pitch), math.cos(pitch)
    if abs(cth) < MIN_COS_PITCH:
        cth = math.copysign(MIN_COS_PITCH, cth)
    tth = sth / cth
    return np.array([[1.0, sphi * tth, cphi * tth], [0.0, cphi, -sphi], [0.0, sphi / cth, cphi / cth]])

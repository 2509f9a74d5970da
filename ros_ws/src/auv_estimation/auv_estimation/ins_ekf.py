"""Inertial navigation filter: strapdown mechanisation driven by the IMU, error-state EKF (NED/FRD).

Why error-state. The nominal state (position, NED velocity, attitude quaternion, gyro and
accelerometer biases; 16 numbers) is integrated exactly from the IMU; the filter estimates only
the small error between it and the truth (15 numbers: δp, δv, δθ, δb_g, δb_a). The attitude error
is a body rotation vector, three numbers with no constraint and no singularity, so the covariance
stays 15 x 15 and well conditioned, while the quaternion is never linearised (a full-state EKF over
a quaternion carries a rank-deficient 4 x 4 block and has to renormalise after each update).
Errors stay small between updates, so first-order error dynamics are accurate and the Jacobians
are a handful of closed-form 3 x 3 blocks. Euler angles appear only in outputs.

Process model (gyro rate ω_m and specific force f_m are inputs, not measurements):
    ω = ω_m − b_g,  f = f_m − b_a,  q̇ = ½ q ⊗ [0, ω],  v̇ = R(q) f + g,  ṗ = v,  ḃ = white noise.
Each IMU interval is integrated with the mean of its two samples and the mid-interval attitude.
Error dynamics: δṗ = δv, δv̇ = −R [f]× δθ − R δb_a, δθ̇ = −[ω]× δθ − δb_g, and the discrete noise
is the IMU's own white noise (the variance each sample reports, times its interval) plus the
INS_SETTINGS random walks. The AHRS attitude in each IMU sample is a measurement (it makes the
gyro bias observable); the DVL velocity makes the accelerometer bias observable.

Measurements, with the vehicle file's geometry (auv_common.sensor_geometry):
    DVL   z = Cᵀ (Rᵀ v + ω × r)      attitude  z = q (innovation 2 vec(q̂⁻¹ ⊗ z))
    USBL  z = p + R r                depth     z = p_D (pressure through the water density)
    GPS   z = p_N, p_E (only while the estimated depth is below gps_max_depth)
Correction: Mahalanobis gate per measurement (counted), P ← P − K S Kᵀ (symmetrised at each predict), the error
injected into the nominal state (the O(δθ²) covariance reset is neglected).

Robustness: a measurement rejected `lockout` times in a row re-initialises its states from
itself (the filter, not a sensor that agrees with itself for seconds, is then wrong; recorded in
`events` for /diagnostics); `health(t)` reports sensors silent past their timeout. Meanwhile the
covariance grows by the process model alone, which is the honest growth.

Water current (config.current_states, on for a vehicle whose DVL has a water track): two more error
states δc_N, δc_E (nominal c_N, c_E), the horizontal current over ground, as in ArduPilot's 24-state
EKF's wind N, E (Mehdi 2017 notes §3.1), a random walk (or first-order Gauss–Markov with
current_time_constant > 0). The bottom track sees the velocity over ground, the water track the
velocity through the water: their difference is the current, so only the water track carries it.
    water track  z = Cᵀ (Rᵀ (v − c) + ω × r),  c = [c_N, c_E, 0]
    H = [0, Cᵀ Rᵀ, Cᵀ [Rᵀ (v − c)]×, Cᵀ [r]×, 0, −Cᵀ Rᵀ[:, 0:2]]
The vertical water velocity is not a state: its spread (current_vertical_sigma) is added to the
water-track noise along NED down. Without current states the filter is the 15-state one, bit for bit.

Late measurements (USBL fixes arrive after their ping): every fused event is kept for
`history_window` seconds with the filter state before it. A measurement stamped before the filter
time rolls the filter back to that stamp, fuses there and re-applies the later events: exactly
what an on-time fix would have given. Older than the window (or window 0): fused into the current
state as if fresh, counted as `late_as_fresh`.
"""

from __future__ import annotations

import bisect
import copy
import dataclasses
import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from auv_common.geodesy import geodetic_to_ned
from auv_common.nav_types import NavState
from auv_common.rotations import euler_from_quaternion
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample, WaterTrackSample
from auv_estimation.constant_velocity_ekf import MeasurementCounters, UpdateStatus
from auv_estimation.depth import depth_from_pressure, depth_variance
from auv_estimation.ekf_config import INS_MEASUREMENTS, WATER_TRACK, EkfConfig

N_ERR = 15  # without current states; with them 17 (InsEkf.n_err)
N_CURRENT = 2
EP, EV, ETH, EBG, EBA = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 15)
EC = slice(15, 17)  # current error states c_N, c_E (only with config.current_states)
# nominal x (16 Python floats, 18 with the current): p 0:3, v (NED) 3:6, q [w x y z] 6:10, b_g 10:13,
# b_a 13:16, c_N, c_E 16:18.
# IMU input u (Python floats): ω_m 0:3, f_m 3:6, gyro var 6, accel var 7, sample interval 8, present 9, stamp 10.
_POSE = np.r_[0:3, 6:9]
_TWIST = np.r_[3:9]


def _f_blocks(n: int) -> np.ndarray:
    """Flat indices in F (n x n) of the blocks refreshed each predict: [δv, δθ], [δv, δb_a], [δθ, δθ] (9 each)."""
    return np.array([r * n + c for r0, c0 in ((3, 6), (3, 12), (6, 6))
                     for r in range(r0, r0 + 3) for c in range(c0, c0 + 3)])


@dataclass
class InsCounters(MeasurementCounters):
    """The constant-velocity filter's fates (reinitialised: lock-out broken, states re-initialised from the
    measurement), and one more the INS filter's history adds."""

    late: int = 0  # fused at their own (past) stamp through the history
    late_as_fresh: int = 0  # older than the history: fused into the current state
    ignored: int = 0  # e.g. a GPS fix while the estimate is submerged


def _skew(v) -> np.ndarray:  # noqa: ANN001 - three numbers
    x, y, z = v
    return np.array(((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0)))


def _rot9(w: float, x: float, y: float, z: float) -> tuple[float, ...]:
    """R(q) body -> NED, row-major, for a unit quaternion."""
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w),
            2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
            2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y))


def _rot(q) -> np.ndarray:  # noqa: ANN001 - four numbers
    return np.array(_rot9(*q)).reshape(3, 3)


def _qmul(a, b) -> tuple[float, float, float, float]:  # noqa: ANN001 - quaternions [w x y z]
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def _qexp(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """Unit quaternion of the rotation vector (x, y, z)."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-9:
        return (1.0, 0.5 * x, 0.5 * y, 0.5 * z)
    s = math.sin(0.5 * angle) / angle
    return (math.cos(0.5 * angle), s * x, s * y, s * z)


def _unit(q) -> tuple[float, float, float, float]:  # noqa: ANN001
    w, x, y, z = q
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    return (w * n, x * n, y * n, z * n)


def _inverse(S: list[list[float]]) -> list[list[float]] | None:
    """Closed-form inverse of a 1, 2 or 3 square matrix (nested lists), None if singular."""
    n = len(S)
    if n == 1:
        return [[1.0 / S[0][0]]] if S[0][0] > 0.0 else None
    if n == 2:
        (a, b), (c, d) = S
        det = a * d - b * c
        return [[d / det, -b / det], [-c / det, a / det]] if det > 0.0 else None
    (a, b, c), (d, e, f), (g, h, i) = S
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * A + b * B + c * C
    if not det > 0.0:
        return None
    k = 1.0 / det
    return [[A * k, (c * h - b * i) * k, (b * f - c * e) * k],
            [B * k, (a * i - c * g) * k, (c * d - a * f) * k],
            [C * k, (b * g - a * h) * k, (a * e - b * d) * k]]


def _finite_time(t: object) -> bool:
    return isinstance(t, int | float | np.integer | np.floating) and not isinstance(t, bool) and math.isfinite(t)


def _floats(value: object, n: int) -> list[float] | None:
    """value as n finite Python floats, or None."""
    try:
        v = value.tolist() if isinstance(value, np.ndarray) else [float(c) for c in value]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        return None
    if len(v) != n or any(isinstance(c, list) for c in v):
        return None
    try:
        return v if math.isfinite(math.fsum(v)) else None
    except (TypeError, OverflowError):
        return None


def _variances(value: object, n: int) -> list[float] | None:
    """n finite non-negative variances; a scalar applies to every axis."""
    if isinstance(value, int | float | np.floating | np.integer) and not isinstance(value, bool):
        v = [float(value)] * n
    else:
        if isinstance(value, np.ndarray) and value.ndim == 0:
            value = [float(value)] * n
        v = _floats(value, n)
        if v is None:
            return None
    return v if math.isfinite(sum(v)) and min(v) >= 0.0 else None


class InsEkf:
    """The inertial filter. Feed samples with `process` (stamp order), or call `predict_to` / `update_*`."""

    can_estimate_current = True  # water-current states when config.current_states (filters.NavigationFilter)

    def __init__(self, config: EkfConfig | None = None) -> None:
        self.config = config or EkfConfig()
        c = self.config
        s = c.ins
        self._g = float(c.gravity)
        self._gates2 = {m: c.gate_sigma[m] ** 2 for m in INS_MEASUREMENTS}
        self._lockout = dict(c.lockout)
        self._window = float(s["history_window"])
        self._gps_max_depth = float(s["gps_max_depth"])
        self._timeout_error = float(s["timeout_error_factor"])
        self._min_var = float(c.min_variance)
        self.has_current = bool(c.current_states)
        self.n_err = n = N_ERR + (N_CURRENT if self.has_current else 0)
        self._f_blocks = _f_blocks(n)
        self._current_tau = float(s["current_time_constant"])
        self._current_vertical_var = float(s["current_vertical_sigma"]) ** 2
        self._current_qd: tuple[float, float, float] | None = None  # (h, φ, discrete variance) of the last h
        self._q_rates = np.zeros(n)  # random-walk variance rates (per s), error-state order
        self._q_rates[EP] = s["ins_position_noise"] ** 2
        self._q_rates[EV] = s["ins_velocity_noise"] ** 2
        self._q_rates[ETH] = s["ins_attitude_noise"] ** 2
        self._q_rates[EBG] = s["gyro_bias_walk"] ** 2
        self._q_rates[EBA] = s["accel_bias_walk"] ** 2
        self._qd = np.zeros(n)
        self._p0 = np.zeros(n)
        self._p0[EP] = s["initial_position_sigma"] ** 2
        self._p0[EV] = s["initial_velocity_sigma"] ** 2
        self._p0[ETH] = s["initial_attitude_sigma"] ** 2
        self._p0[EBG] = s["initial_gyro_bias_sigma"] ** 2
        self._p0[EBA] = s["initial_accel_bias_sigma"] ** 2
        if self.has_current:
            self._q_rates[EC] = s["current_walk"] ** 2
            self._p0[EC] = s["initial_current_sigma"] ** 2
        dvl, usbl = c.dvl_geometry, c.usbl_geometry
        self._dvl_r = np.array(dvl.lever_arm, dtype=float)
        self._dvl_ct = np.array(dvl.rotation, dtype=float).T  # body -> DVL axes
        self._dvl_rx = _skew(self._dvl_r)
        self._dvl_rxx = self._dvl_ct @ self._dvl_rx @ self._dvl_rx.T @ self._dvl_ct.T
        self._usbl_r = np.array(usbl.lever_arm, dtype=float)
        self._usbl_rx = _skew(self._usbl_r)
        self._F = np.eye(n)
        self._F_flat = self._F.reshape(-1)
        self._F_h = 0.0
        self.counters = {m: InsCounters() for m in INS_MEASUREMENTS}
        self.events: list[str] = []
        self.reset()

    def reset(self) -> None:
        """Back to the start: nothing known, history and streaks cleared (counters kept)."""
        self._x = [0.0] * (self.n_err + 1)
        self._x[6] = 1.0
        self._P = np.diag(self._p0)
        self._u = [0.0] * 11
        self._known = [False] * 5  # N, E, D, attitude, velocity
        self._streak = [0] * len(INS_MEASUREMENTS)
        self._t: float | None = None
        self._history: deque[tuple] = deque()
        self._history_t: deque[float] = deque()
        self._replaying = False
        self.last_seen: dict[str, float] = {}

    def __deepcopy__(self, memo: dict) -> InsEkf:
        """An independent filter (a forecast copy) that shares the immutable parts: config and history entries."""
        new = copy.copy(self)
        new._x, new._u, new._known, new._streak = list(self._x), list(self._u), list(self._known), list(self._streak)
        new._P, new._qd, new._F = self._P.copy(), self._qd.copy(), self._F.copy()
        new._F_flat = new._F.reshape(-1)
        new._history, new._history_t = deque(self._history), deque(self._history_t)
        new.counters = {m: dataclasses.replace(c) for m, c in self.counters.items()}
        new.events, new.last_seen = list(self.events), dict(self.last_seen)
        return new

    # ----------------------------------------------------------------- queries
    @property
    def time(self) -> float | None:
        return self._t

    @property
    def initialised(self) -> bool:
        """True once position (N, E, D) and attitude have each been set by a measurement."""
        k = self._known
        return k[0] and k[1] and k[2] and k[3]

    @property
    def rejections(self) -> dict[str, int]:
        return {m: c.rejected for m, c in self.counters.items()}

    def statistics(self) -> dict[str, int]:
        """Flat counters for diagnostics: '<measurement>_<fate>' (the unused 'rates' left out, and the water
        track without current states)."""
        return {f"{m}_{k}": v for m, c in self.counters.items()
                if m != "rates" and (m != WATER_TRACK or self.has_current) for k, v in vars(c).items()}

    def nominal(self) -> np.ndarray:
        """[p (3), v NED (3), q (4), b_g (3), b_a (3)] (+ [c_N, c_E] with current states)."""
        return np.array(self._x)

    def biases(self) -> tuple[np.ndarray, np.ndarray]:
        """Estimated (gyro, accelerometer) biases, FRD."""
        return np.array(self._x[10:13]), np.array(self._x[13:16])

    def covariance(self) -> np.ndarray:
        """Copy of the 15 x 15 error covariance [δp, δv, δθ (body), δb_g, δb_a] (17 x 17 with [δc_N, δc_E])."""
        return self._P.copy()

    def current_ned(self) -> np.ndarray | None:
        """Estimated water current [c_N, c_E, 0] (m/s, NED; the vertical is not a state), None without the states."""
        return np.array([self._x[16], self._x[17], 0.0]) if self.has_current else None

    def current_covariance_ned(self) -> np.ndarray | None:
        """2 x 2 covariance of [c_N, c_E], None without the states."""
        return self._P[EC, EC].copy() if self.has_current else None

    def _omega(self) -> list[float]:
        u, x = self._u, self._x
        return [u[0] - x[10], u[1] - x[11], u[2] - x[12]] if u[9] else [0.0, 0.0, 0.0]

    def _body_velocity(self) -> np.ndarray:
        return _rot(self._x[6:10]).T @ np.array(self._x[3:6])

    def state(self) -> np.ndarray:
        """[N, E, D, roll, pitch, yaw, u, v, w, p, q, r], for reading (Euler angles only here)."""
        return np.concatenate([self._x[0:3], euler_from_quaternion(np.array(self._x[6:10])), self._body_velocity(),
                               self._omega()])

    def nav_state(self) -> NavState:
        return NavState(position_ned=np.array(self._x[0:3]), quaternion=np.array(self._x[6:10]),
                        velocity_body=np.concatenate([self._body_velocity(), self._omega()]),
                        current_ned=self.current_ned())

    def pose_covariance_ned(self) -> np.ndarray:
        """6 x 6 over [N, E, D] and the attitude error as a body rotation vector."""
        return self._P[np.ix_(_POSE, _POSE)]

    def twist_covariance_body(self) -> np.ndarray:
        """6 x 6 over [u, v, w] (Rᵀ v through velocity and attitude errors) and [p, q, r] (bias + gyro noise)."""
        R = _rot(self._x[6:10])
        J = np.hstack([R.T, _skew(self._body_velocity())])
        out = np.zeros((6, 6))
        out[0:3, 0:3] = J @ self._P[np.ix_(_TWIST, _TWIST)] @ J.T
        out[3:6, 3:6] = self._P[EBG, EBG] + np.eye(3) * self._u[6]
        return out

    def health(self, t: float) -> list[tuple[int, str, float]]:
        """(level 1 WARN / 2 ERROR, sensor, silence s) for each seen sensor silent past its timeout at t."""
        out = []
        for sensor, last in self.last_seen.items():
            limit = self.config.timeouts.get(sensor, 0.0)
            age = t - last
            if limit > 0.0 and age > limit:
                out.append((2 if age > self._timeout_error * limit else 1, sensor, age))
        return out

    def take_events(self) -> list[str]:
        """Lock-out re-initialisations since the last call, as /diagnostics messages."""
        events, self.events = self.events, []
        return events

    # ----------------------------------------------------------------- set pose
    def set_pose(self, t: float, position_ned: np.ndarray, quaternion: np.ndarray, cov6: np.ndarray) -> bool:
        """Impose position and attitude (cov over [N, E, D, body rotation vector]); history cleared."""
        p, q = _floats(position_ned, 3), _floats(quaternion, 4)
        cov = np.asarray(cov6, dtype=float)
        if p is None or q is None or cov.shape != (6, 6) or not np.isfinite(cov).all() or not _finite_time(t):
            return False
        if sum(c * c for c in q) < 1e-12:
            return False
        self._predict_to(float(t))
        self._x[0:3] = p
        self._x[6:10] = _unit(q)
        self._P[_POSE, :] = 0.0
        self._P[:, _POSE] = 0.0
        self._P[np.ix_(_POSE, _POSE)] = 0.5 * (cov + cov.T) + np.eye(6) * self._min_var
        self._known[0:4] = [True] * 4
        self._history.clear()
        self._history_t.clear()
        return True

    # ----------------------------------------------------------------- predict
    def predict_to(self, t: float) -> bool:
        """Propagate to t with the last IMU input held. Earlier or equal t: no-op; non-finite: False."""
        if not _finite_time(t):
            return False
        t = float(t)
        if self._window > 0.0 and not self._replaying and self._t is not None and t > self._t:
            self._remember(t, "predict", None)
        self._predict_to(t)
        return True

    def _predict_to(self, t: float) -> None:
        if self._t is None:
            self._t = t
            return
        h = t - self._t
        if h > 0.0:
            u = self._u
            self._propagate(h, u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7])
            self._t = t

    def _fuse_predict(self, t: float, _sample: None) -> None:
        self._predict_to(t)

    def _current_step(self, h: float) -> tuple[float, float, float]:
        """(h, φ, variance) of the current over h: random walk σ² h, or Gauss–Markov σ² T (1 − φ²)/2."""
        q = float(self._q_rates[15])
        tau = self._current_tau
        if tau <= 0.0:
            return h, 1.0, q * h
        phi = math.exp(-h / tau)
        return h, phi, q * 0.5 * tau * (1.0 - phi * phi)

    def _propagate(self, h: float, wx: float, wy: float, wz: float, fx: float, fy: float, fz: float,
                   gyro_var: float, accel_var: float) -> None:
        """Strapdown step of h s with the input held (rates, specific force: raw IMU), and P <- F P Fᵀ + Q."""
        x = self._x
        qw, qx, qy, qz = x[6:10]
        if self._u[9]:
            wx, wy, wz = wx - x[10], wy - x[11], wz - x[12]
            fx, fy, fz = fx - x[13], fy - x[14], fz - x[15]
        else:  # no IMU yet: hold attitude and velocity
            r = _rot9(qw, qx, qy, qz)
            wx = wy = wz = 0.0
            fx, fy, fz = -self._g * r[6], -self._g * r[7], -self._g * r[8]
        dq = _qexp(wx * h, wy * h, wz * h)
        q1 = _unit(_qmul((qw, qx, qy, qz), dq))
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rot9(*_unit((qw + q1[0], qx + q1[1], qy + q1[2], qz + q1[3])))
        ax = r00 * fx + r01 * fy + r02 * fz
        ay = r10 * fx + r11 * fy + r12 * fz
        az = r20 * fx + r21 * fy + r22 * fz + self._g
        hh = 0.5 * h * h
        x[0] += x[3] * h + ax * hh
        x[1] += x[4] * h + ay * hh
        x[2] += x[5] * h + az * hh
        x[3] += ax * h
        x[4] += ay * h
        x[5] += az * h
        x[6:10] = q1
        F = self._F
        if h != self._F_h:
            F[0, 3] = F[1, 4] = F[2, 5] = h
            F[6, 9] = F[7, 10] = F[8, 11] = -h
            self._F_h = h
            if self.has_current:
                self._current_qd = self._current_step(h)
                F[15, 15] = F[16, 16] = self._current_qd[1]
        if self.has_current and self._current_tau > 0.0:
            x[16] *= self._current_qd[1]
            x[17] *= self._current_qd[1]
        d00, d01, d02, d10, d11, d12, d20, d21, d22 = _rot9(*dq)
        m = -h
        # rows of -h R [f]x are -h (R_i x f); then -h R; then R(dq)ᵀ (exact attitude-error transition)
        self._F_flat[self._f_blocks] = (
            m * (r01 * fz - r02 * fy), m * (r02 * fx - r00 * fz), m * (r00 * fy - r01 * fx),
            m * (r11 * fz - r12 * fy), m * (r12 * fx - r10 * fz), m * (r10 * fy - r11 * fx),
            m * (r21 * fz - r22 * fy), m * (r22 * fx - r20 * fz), m * (r20 * fy - r21 * fx),
            m * r00, m * r01, m * r02, m * r10, m * r11, m * r12, m * r20, m * r21, m * r22,
            d00, d10, d20, d01, d11, d21, d02, d12, d22,
        )
        P = F @ self._P @ F.T
        qd = self._qd
        np.multiply(self._q_rates, h, out=qd)
        if self._u[9]:
            interval = self._u[8]
            qd[3:6] += accel_var * h * interval
            qd[6:9] += gyro_var * h * interval
        if self.has_current:
            qd[15] = qd[16] = self._current_qd[2]
        P.reshape(-1)[::self.n_err + 1] += qd
        P += P.T
        P *= 0.5
        self._P = P

    # ----------------------------------------------------------------- events
    def process(self, samples: Iterable[object]) -> list[UpdateStatus | tuple[UpdateStatus, UpdateStatus]]:
        """Fuse samples in stamp order (stable for equal stamps); one status per sample, in that order."""

        def stamp(s: object) -> float:
            t = getattr(s, "t", math.nan)
            return float(t) if _finite_time(t) else -math.inf

        return [self.fuse(s) for s in sorted(samples, key=stamp)]

    def fuse(self, sample: object) -> UpdateStatus | tuple[UpdateStatus, UpdateStatus]:
        """One sample: at its own stamp (re-propagating the history if it is late)."""
        kind = _KINDS.get(type(sample))
        if kind is None:
            raise TypeError(f"no update for samples of type {type(sample).__name__}")
        t = getattr(sample, "t", math.nan)
        if not _finite_time(t):
            return self._invalid(kind)
        t = float(t)
        if self._t is not None and t < self._t:
            if self._window > 0.0 and self._history_t and self._history_t[0] <= t:
                return self._fuse_late(kind, t, sample)
            if kind != "imu":
                self.counters[_MEASUREMENT_OF[kind]].late_as_fresh += 1
            t = self._t
        if self._window > 0.0:
            self._remember(t, kind, sample)
        return _FUSE[kind](self, t, sample)

    def _remember(self, t: float, kind: str, sample: object) -> None:
        hist, stamps = self._history, self._history_t
        hist.append((t, kind, sample, self._t, self._x.copy(), self._P.copy(), self._u.copy(),
                     self._known.copy(), self._streak.copy()))
        stamps.append(t)
        horizon = t - self._window
        while stamps[0] < horizon:
            hist.popleft()
            stamps.popleft()

    def _fuse_late(self, kind: str, t: float, sample: object):
        """Roll back to stamp t, fuse there, re-apply what came after, return to the current time."""
        t_now = self._t
        i = bisect.bisect_right(self._history_t, t)
        later = [self._history[k] for k in range(i, len(self._history))]
        _t0, _k, _s, self._t, x, P, u, known, streak = later[0]
        self._x, self._P, self._u, self._known, self._streak = x.copy(), P.copy(), u.copy(), known.copy(), streak.copy()
        for _ in range(len(later)):
            self._history.pop()
            self._history_t.pop()
        self._remember(t, kind, sample)
        status = _FUSE[kind](self, t, sample)
        if kind != "imu":
            self.counters[_MEASUREMENT_OF[kind]].late += 1
        self._replaying = True
        try:
            for t_e, k_e, s_e, *_ in later:
                self._remember(t_e, k_e, s_e)
                _FUSE[k_e](self, t_e, s_e)
        finally:
            self._replaying = False
        self._predict_to(t_now)
        return status

    # ----------------------------------------------------------------- sensor updates
    def update_imu(self, sample: ImuSample):
        return self.fuse(sample)

    def update_dvl(self, sample: DvlSample):
        return self.fuse(sample)

    def update_water_track(self, sample: WaterTrackSample):
        return self.fuse(sample)

    def update_pressure(self, sample: PressureSample):
        return self.fuse(sample)

    def update_usbl(self, sample: UsblSample):
        return self.fuse(sample)

    def update_gps(self, t: float, lat: float, lon: float, var_h: float):
        return self.fuse(GpsSample(t, lat, lon, 0.0, var_h))

    def _seen(self, sensor: str, t: float) -> None:
        if not self._replaying:
            self.last_seen[sensor] = t

    def _fuse_imu(self, t: float, s: ImuSample) -> tuple[UpdateStatus, UpdateStatus]:
        w = _floats(s.angular_velocity, 3)
        f = _floats(s.linear_acceleration, 3)
        gv, av = _variances(s.gyro_var, 3), _variances(s.accel_var, 3)
        if w is None or f is None or gv is None or av is None:
            return self._invalid("attitude"), UpdateStatus.INVALID
        self._seen("imu", t)
        u = self._u
        if self._t is None:
            self._t = t
        h = t - self._t
        gyro_var, accel_var = max(gv), max(av)
        if u[9] and t > u[10]:
            u[8] = t - u[10]  # the interval this sample closes: scales its white noise
        if h > 0.0:
            if u[9]:
                self._propagate(h, 0.5 * (u[0] + w[0]), 0.5 * (u[1] + w[1]), 0.5 * (u[2] + w[2]),
                                0.5 * (u[3] + f[0]), 0.5 * (u[4] + f[1]), 0.5 * (u[5] + f[2]), gyro_var, accel_var)
            else:
                self._propagate(h, *w, *f, 0.0, 0.0)
            self._t = t
        u[0:6] = (*w, *f)
        u[6] = gyro_var
        u[7] = accel_var
        u[9] = 1.0
        u[10] = t
        q = _floats(s.quaternion, 4)
        ov = _variances(s.orientation_var, 3)
        if q is None or ov is None or sum(c * c for c in q) < 1e-12:
            return self._invalid("attitude"), UpdateStatus.ACCEPTED
        return self._attitude(_unit(q), [max(v, self._min_var) for v in ov]), UpdateStatus.ACCEPTED

    def _attitude(self, q: tuple[float, ...], var: list[float]) -> UpdateStatus:
        if not self._known[3]:
            return self._init_attitude(q, var, "attitude")
        qw, qx, qy, qz = self._x[6:10]
        e = _qmul((qw, -qx, -qy, -qz), q)
        k = 2.0 if e[0] >= 0.0 else -2.0
        PHt = self._P[:, ETH]
        S = PHt[ETH].tolist()
        S[0][0] += var[0]
        S[1][1] += var[1]
        S[2][2] += var[2]
        return self._correct("attitude", PHt, S, [k * e[1], k * e[2], k * e[3]], self._init_attitude, (q, var))

    def _fuse_dvl(self, t: float, s: DvlSample) -> UpdateStatus:
        z, var = _floats(s.velocity, 3), _variances(s.var, 3)
        if z is None or var is None or not getattr(s, "bottom_lock", True):
            return self._invalid("dvl")
        self._seen("dvl", t)
        self._predict_to(t)
        Rm = np.diag([max(v, self._min_var) for v in var]) + self._dvl_rxx * self._u[6]
        if not self._known[4]:
            return self._init_velocity(z, Rm, "dvl")
        R = _rot(self._x[6:10])
        vb = R.T @ np.array(self._x[3:6])
        ct = self._dvl_ct
        y = np.array(z) - ct @ (vb + np.cross(self._omega(), self._dvl_r))
        H = np.zeros((3, self.n_err))
        H[:, EV] = ct @ R.T
        H[:, ETH] = ct @ _skew(vb)
        H[:, EBG] = ct @ self._dvl_rx
        PHt = self._P @ H.T
        S = H @ PHt + Rm
        return self._correct("dvl", PHt, S.tolist(), y.tolist(), self._init_velocity, (z, Rm))

    def _fuse_water_track(self, t: float, s: WaterTrackSample) -> UpdateStatus:
        """The through-water velocity: with the bottom track's velocity, it observes the current."""
        z, var = _floats(s.velocity, 3), _variances(s.var, 3)
        if z is None or var is None or not getattr(s, "valid", True):
            return self._invalid(WATER_TRACK)
        self._seen("dvl_water", t)
        if not self.has_current:
            self._count(WATER_TRACK, "ignored")
            return UpdateStatus.REJECTED
        self._predict_to(t)
        if not (self._known[3] and self._known[4]):  # the current is the difference with a known velocity
            self._count(WATER_TRACK, "ignored")
            return UpdateStatus.REJECTED
        R = _rot(self._x[6:10])
        ct = self._dvl_ct
        ctrt = ct @ R.T
        Rm = (np.diag([max(v, self._min_var) for v in var]) + self._dvl_rxx * self._u[6]
              + self._current_vertical_var * np.outer(ctrt[:, 2], ctrt[:, 2]))
        x = self._x
        relative = R.T @ np.array([x[3] - x[16], x[4] - x[17], x[5]])  # Rᵀ (v − c), FRD
        y = np.array(z) - ct @ (relative + np.cross(self._omega(), self._dvl_r))
        H = np.zeros((3, self.n_err))
        H[:, EV] = ctrt
        H[:, ETH] = ct @ _skew(relative)
        H[:, EBG] = ct @ self._dvl_rx
        H[:, EC] = -ctrt[:, 0:2]
        PHt = self._P @ H.T
        S = H @ PHt + Rm
        return self._correct(WATER_TRACK, PHt, S.tolist(), y.tolist(), self._init_current, (z, Rm))

    def _fuse_pressure(self, t: float, s: PressureSample) -> UpdateStatus:
        c = self.config
        try:
            pressure, pvar = float(s.pressure_pa), float(s.var)
        except (TypeError, ValueError):
            return self._invalid("depth")
        if not (math.isfinite(pressure) and math.isfinite(pvar) and pvar >= 0.0):
            return self._invalid("depth")
        self._seen("pressure", t)
        self._predict_to(t)
        depth = depth_from_pressure(pressure, c.atmospheric_pressure, c.water_density, c.gravity)
        return self._depth(depth, max(depth_variance(pvar, c.water_density, c.gravity), self._min_var))

    def update_depth(self, t: float, depth: float, var: float) -> UpdateStatus:
        """Depth D (m, down) directly."""
        if not (_finite_time(t) and math.isfinite(depth) and math.isfinite(var) and var >= 0.0):
            return self._invalid("depth")
        self._predict_to(float(t))
        return self._depth(float(depth), max(float(var), self._min_var))

    def _depth(self, depth: float, var: float) -> UpdateStatus:
        if not self._known[2]:
            return self._init_depth(depth, var, "depth")
        PHt = self._P[:, 2:3]
        return self._correct("depth", PHt, [[float(PHt[2, 0]) + var]], [depth - self._x[2]], self._init_depth,
                             (depth, var))

    def _fuse_usbl(self, t: float, s: UsblSample) -> UpdateStatus:
        z, var = _floats(s.position_ned, 3), _variances(s.var, 3)
        if z is None or var is None:
            return self._invalid("position")
        self._seen("usbl", t)
        self._predict_to(t)
        Rm = np.diag([max(v, self._min_var) for v in var])
        R = _rot(self._x[6:10])
        arm = (R @ self._usbl_r).tolist()
        p = [z[0] - arm[0], z[1] - arm[1], z[2] - arm[2]]
        if not (self._known[0] and self._known[1]):
            depth_known = self._known[2]
            status = self._init_position(p, Rm, "position", horizontal_only=depth_known)
            if depth_known:  # correct the known depth with the fix's D
                PHt = self._P[:, 2:3]
                self._correct("position", PHt, [[float(PHt[2, 0]) + Rm[2, 2]]], [p[2] - self._x[2]], None, None,
                              count=False)
            return status
        H = np.zeros((3, self.n_err))
        H[:, EP] = np.eye(3)
        H[:, ETH] = -R @ self._usbl_rx
        PHt = self._P @ H.T
        S = H @ PHt + Rm
        x = self._x
        return self._correct("position", PHt, S.tolist(), [p[0] - x[0], p[1] - x[1], p[2] - x[2]],
                             self._init_position, (p, Rm))

    def _fuse_gps(self, t: float, s: GpsSample) -> UpdateStatus:
        ll = _floats([s.latitude, s.longitude], 2)
        var = _variances(s.var_horizontal, 1)
        if ll is None or var is None or abs(ll[0]) > 90.0:
            return self._invalid("gps")
        self._seen("gps", t)
        self._predict_to(t)
        if self._known[2] and self._x[2] > self._gps_max_depth:
            self._count("gps", "ignored")
            return UpdateStatus.REJECTED
        n, e, _ = geodetic_to_ned(ll[0], ll[1], 0.0, self.config.datum_latitude, self.config.datum_longitude)
        v = max(var[0], self._min_var)
        Rm = np.diag([v, v, 0.0])
        if not (self._known[0] and self._known[1]):
            return self._init_position([n, e, 0.0], Rm, "gps", horizontal_only=True)
        PHt = self._P[:, 0:2]
        S = PHt[0:2].tolist()
        S[0][0] += v
        S[1][1] += v
        return self._correct("gps", PHt, S, [n - self._x[0], e - self._x[1]], self._init_horizontal, ([n, e, 0.0], Rm))

    # ----------------------------------------------------------------- correction
    def _count(self, name: str, field: str) -> None:
        if not self._replaying:
            c = self.counters[name]
            setattr(c, field, getattr(c, field) + 1)

    def _invalid(self, name: str) -> UpdateStatus:
        self._count(_MEASUREMENT_OF[name], "invalid")
        return UpdateStatus.INVALID

    def _correct(self, name: str, PHt: np.ndarray, S: list[list[float]], y: list[float], reinit, args,
                 count: bool = True) -> UpdateStatus:
        """Gated correction; after `lockout` rejections in a row, reinit(*args) instead.

        PHt = P Hᵀ, S = H P Hᵀ + R (nested lists), y the innovation. P <- P − K S Kᵀ = P − K (P Hᵀ)ᵀ.
        """
        k = _INDEX[name]
        S_inv = _inverse(S)
        n = len(y)
        d2 = math.nan if S_inv is None else sum(y[i] * S_inv[i][j] * y[j] for i in range(n) for j in range(n))
        if not (0.0 <= d2 < self._gates2[name]):  # also refuses NaN and a non-positive-definite S
            if not count:
                return UpdateStatus.REJECTED
            self._count(name, "rejected")
            self._streak[k] += 1
            if reinit is None or self._streak[k] < self._lockout[name]:
                return UpdateStatus.REJECTED
            self._streak[k] = 0
            reinit(*args, None)
            self._count(name, "reinitialised")
            if not self._replaying:
                sigma = math.sqrt(d2) if d2 >= 0.0 else math.nan
                self.events.append(f"{name}: {self._lockout[name]} rejections in a row (last {sigma:.1f} sigma): "
                                   f"states re-initialised from the measurement at {self._t:.3f} s")
            return UpdateStatus.REINITIALISED
        self._streak[k] = 0
        K = PHt @ np.array(S_inv)
        dx = (K @ np.array(y)).tolist()
        self._P = self._P - K @ PHt.T
        self._inject(dx)
        if count:
            self._count(name, "accepted")
        return UpdateStatus.ACCEPTED

    def _inject(self, dx: list[float]) -> None:
        x = self._x
        for i in range(6):
            x[i] += dx[i]
        x[6:10] = _unit(_qmul(x[6:10], _qexp(dx[6], dx[7], dx[8])))
        for i in range(9, self.n_err):
            x[i + 1] += dx[i]

    # ----------------------------------------------------------------- (re-)initialisation
    def _set_block(self, sl: slice, R: np.ndarray) -> None:
        self._P[sl, :] = 0.0
        self._P[:, sl] = 0.0
        self._P[sl, sl] = R

    def _done(self, name: str | None) -> UpdateStatus:
        if name is not None:
            self._count(name, "initialised")
        return UpdateStatus.INITIALISED

    def _init_attitude(self, q, var, name: str | None) -> UpdateStatus:  # noqa: ANN001 - quaternion, variances
        self._x[6:10] = q
        self._set_block(ETH, np.diag(var))
        self._known[3] = True
        return self._done(name)

    def _init_velocity(self, z: list[float], Rm: np.ndarray, name: str | None) -> UpdateStatus:
        R = _rot(self._x[6:10])
        RC = R @ self._dvl_ct.T
        self._x[3:6] = (R @ (self._dvl_ct.T @ np.array(z) - np.cross(self._omega(), self._dvl_r))).tolist()
        self._set_block(EV, RC @ Rm @ RC.T)
        self._known[4] = True
        return self._done(name)

    def _init_current(self, z: list[float], Rm: np.ndarray, name: str | None) -> UpdateStatus:
        """c = v − R (C z − ω × r) (horizontal), from the velocity over ground and the water track."""
        R = _rot(self._x[6:10])
        RC = R @ self._dvl_ct.T
        through_water = R @ (self._dvl_ct.T @ np.array(z) - np.cross(self._omega(), self._dvl_r))
        self._x[16] = self._x[3] - float(through_water[0])
        self._x[17] = self._x[4] - float(through_water[1])
        self._set_block(EC, (RC @ Rm @ RC.T)[0:2, 0:2] + self._P[3:5, 3:5])
        return self._done(name)

    def _init_depth(self, depth: float, var: float, name: str | None) -> UpdateStatus:
        self._x[2] = depth
        self._set_block(slice(2, 3), np.array(((var,),)))
        self._known[2] = True
        return self._done(name)

    def _init_position(self, p: list[float], Rm: np.ndarray, name: str | None,
                       horizontal_only: bool = False) -> UpdateStatus:
        n = 2 if horizontal_only else 3
        self._x[0:n] = p[0:n]
        self._set_block(slice(0, n), Rm[0:n, 0:n])
        self._known[0:n] = [True] * n
        return self._done(name)

    def _init_horizontal(self, p: list[float], Rm: np.ndarray, name: str | None) -> UpdateStatus:
        return self._init_position(p, Rm, name, horizontal_only=True)


_KINDS = {ImuSample: "imu", DvlSample: "dvl", WaterTrackSample: "dvl_water", PressureSample: "pressure",
          UsblSample: "usbl", GpsSample: "gps"}
_FUSE = {"imu": InsEkf._fuse_imu, "dvl": InsEkf._fuse_dvl, "dvl_water": InsEkf._fuse_water_track,
         "pressure": InsEkf._fuse_pressure,
         "usbl": InsEkf._fuse_usbl, "gps": InsEkf._fuse_gps, "predict": InsEkf._fuse_predict}
_MEASUREMENT_OF = {"imu": "attitude", "dvl": "dvl", "dvl_water": WATER_TRACK, "pressure": "depth",
                   "usbl": "position", "gps": "gps", **{m: m for m in INS_MEASUREMENTS}}
_INDEX = {m: i for i, m in enumerate(INS_MEASUREMENTS)}

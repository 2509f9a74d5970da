"""12-state constant-velocity Extended Kalman Filter of an AUV in NED/FRD, after robot_localization's design.

State [N, E, D, roll, pitch, yaw, u, v, w, p, q, r]; model in `ekf_model`, tuning in `ekf_config`.
- Predict: RK4 mean, F = I + A h per sub-step, P = F (P + Q h/2) F^T + Q h/2 (Q is a rate).
- Correct: linear selection H, Joseph-form covariance, symmetrised P, Mahalanobis gate in
  sigmas (d^2 >= gate^2 rejects, counted per measurement), angle innovations wrapped.
- The first measurement of a state copies value and variance into x and P (cross terms zeroed)
  instead of a blind update, so a USBL fix far from the initial guess is not gated out.
- A non-finite value, variance or stamp is refused before anything is touched.
- No gate lock-out: a measurement rejected `config.lockout[name]` times in a row re-initialises
  its states from itself (counted as `reinitialised`), as the inertial filter does.
- Time only runs forward: a measurement stamped before the filter time is fused into the current
  state without predicting backwards (robot_localization with smooth_lagged_data off). With
  sensors a few ms apart this costs far less than the replay machinery it avoids.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from auv_common.frames import wrap_angle
from auv_common.geodesy import geodetic_to_ned
from auv_common.nav_types import NavState
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample, WaterTrackSample
from auv_estimation.depth import depth_from_pressure, depth_variance
from auv_estimation.ekf_config import MEASUREMENTS, EkfConfig, ekf_config_from_params
from auv_estimation.ekf_model import ANG, ATT, LIN, N_STATES, POS, euler_rate_matrix, jacobian, rk4_step
from auv_estimation.filter_base import WithoutOptionalCapabilities

_I = np.eye(N_STATES)
_NE = slice(0, 2)
_D = slice(2, 3)


class UpdateStatus(enum.Enum):
    """Outcome of one measurement."""

    ACCEPTED = "accepted"
    INITIALISED = "initialised"  # copied into previously unmeasured states
    REJECTED = "rejected"  # failed the Mahalanobis gate; state untouched
    INVALID = "invalid"  # non-finite or malformed input; state untouched
    REINITIALISED = "reinitialised"  # rejected too often in a row: states re-initialised from it (ins_ekf)


@dataclass
class MeasurementCounters:
    """How many measurements of one kind met each fate."""

    accepted: int = 0
    initialised: int = 0
    rejected: int = 0
    invalid: int = 0
    reinitialised: int = 0


def _finite_time(t: object) -> bool:
    return isinstance(t, int | float | np.integer | np.floating) and not isinstance(t, bool) and math.isfinite(t)


def _vector(value: object, n: int) -> np.ndarray | None:
    """value as a finite float vector of length n, or None."""
    try:
        v = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    return v if v.shape == (n,) and np.isfinite(v).all() else None


def _variances(value: object, n: int) -> np.ndarray | None:
    """n finite non-negative variances; a scalar applies to every axis."""
    try:
        v = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if v.ndim == 0:
        v = np.full(n, float(v))
    v = v.reshape(-1)
    return v if v.shape == (n,) and np.isfinite(v).all() and (v >= 0.0).all() else None


def _block(idx: slice | np.ndarray) -> tuple:
    """Index of the square sub-block P[idx, idx] for a slice or an index array."""
    return (idx, idx) if isinstance(idx, slice) else np.ix_(idx, idx)


class ConstantVelocityEkf(WithoutOptionalCapabilities):
    """The filter. Feed samples with `process`, or call `predict_to` / `update_*` directly. No set_pose, sensor
    timeouts or current states (filter_base.WithoutOptionalCapabilities)."""

    def __init__(self, config: EkfConfig | None = None) -> None:
        self.config = config or EkfConfig()
        self._q = np.asarray(self.config.process_noise, dtype=float)
        self.counters = {m: MeasurementCounters() for m in MEASUREMENTS}
        self.reset()

    def reset(self) -> None:
        """Back to the configured initial state: nothing known, streaks cleared (counters kept)."""
        self._x = np.array(self.config.initial_state, dtype=float)
        self._wrap()
        self._P = np.diag(np.asarray(self.config.initial_covariance, dtype=float))
        self._known = np.zeros(N_STATES, dtype=bool)
        self._t: float | None = None
        self._force: np.ndarray | None = None
        self._streak = dict.fromkeys(MEASUREMENTS, 0)

    # ----------------------------------------------------------------- queries
    @property
    def time(self) -> float | None:
        """Stamp of the current estimate (s), None before the first measurement or predict."""
        return self._t

    @property
    def initialised(self) -> bool:
        """True once position (N, E, D) and attitude have each been set by a measurement."""
        return bool(self._known[0:6].all())

    @property
    def rejections(self) -> dict[str, int]:
        """Gate rejections per measurement name."""
        return {m: c.rejected for m, c in self.counters.items()}

    def statistics(self) -> dict[str, int]:
        """Flat counters for diagnostics: '<measurement>_<accepted|initialised|rejected|invalid>'."""
        return {f"{m}_{k}": v for m, c in self.counters.items() for k, v in vars(c).items()}

    def state(self) -> np.ndarray:
        """Copy of x = [N, E, D, roll, pitch, yaw, u, v, w, p, q, r]."""
        return self._x.copy()

    def covariance(self) -> np.ndarray:
        """Copy of the 12 x 12 covariance P in state order."""
        return self._P.copy()

    def pose_covariance_ned(self) -> np.ndarray:
        """6 x 6 covariance over [N, E, D, roll, pitch, yaw] (Euler angles, NED)."""
        return self._P[0:6, 0:6].copy()

    def twist_covariance_body(self) -> np.ndarray:
        """6 x 6 covariance over [u, v, w, p, q, r] (FRD)."""
        return self._P[6:12, 6:12].copy()

    def nav_state(self) -> NavState:
        """The estimate as a NavState (attitude as quaternion body FRD -> NED)."""
        x = self._x
        return NavState(
            position_ned=x[POS].copy(),
            quaternion=quaternion_from_euler(x[3], x[4], x[5]),
            velocity_body=x[6:12].copy(),
        )

    # ----------------------------------------------------------------- predict
    def predict_to(self, t: float) -> bool:
        """Propagate to time t (s). Earlier or equal t is a no-op; non-finite t is refused (False)."""
        if not _finite_time(t):
            return False
        t = float(t)
        if self._t is None:
            self._t = t
            return True
        dt = t - self._t
        if dt <= 0.0:
            return True
        steps = max(1, math.ceil(dt / self.config.max_predict_step - 1e-9))
        h = dt / steps
        g = self.config.gravity
        half_q = np.diag(0.5 * h * self._q)
        for _ in range(steps):
            F = _I + jacobian(self._x, self._force, g) * h
            self._x = rk4_step(self._x, h, self._force, g)
            self._wrap()
            # Q h split around the transition (trapezoid of the integral of F Q F^T): second order
            # in h, so e.g. the position variance from white acceleration noise is q dt^3 / 3
            P = F @ (self._P + half_q) @ F.T + half_q
            self._P = 0.5 * (P + P.T)
        self._t = t
        return True

    # ----------------------------------------------------------------- updates
    def update_imu(self, sample: ImuSample) -> tuple[UpdateStatus, UpdateStatus]:
        """Attitude and body rates of one IMU sample (gated separately); holds its specific force as input."""
        att = self.update_attitude_quaternion(sample.t, sample.quaternion, sample.orientation_var)
        rates = self.update_rates(sample.t, sample.angular_velocity, sample.gyro_var)
        if self.config.use_imu_acceleration:
            force = _vector(sample.linear_acceleration, 3)
            if force is not None:
                self._force = force
        return att, rates

    def update_attitude_quaternion(self, t: float, quaternion: np.ndarray, var: np.ndarray | float) -> UpdateStatus:
        """Attitude from a quaternion whose error is a body rotation vector of per-axis variance var.

        The Euler-angle covariance is T var T^T (T: body rates -> Euler rates at the measured attitude).
        """
        q = _vector(quaternion, 4)
        v = _variances(var, 3)
        if q is None or v is None or not _finite_time(t) or np.linalg.norm(q) < 1e-6:
            return self._invalid("attitude")
        rpy = np.array(euler_from_quaternion(q))
        T = euler_rate_matrix(rpy[0], rpy[1])
        R = (T * np.maximum(v, self.config.min_variance)) @ T.T
        return self._measure("attitude", float(t), ATT, rpy, R)

    def update_attitude(self, t: float, rpy: np.ndarray, var: np.ndarray | float) -> UpdateStatus:
        """Roll, pitch, yaw (rad) with per-angle variances."""
        return self._measure_diag("attitude", t, ATT, rpy, var)

    def update_rates(self, t: float, pqr: np.ndarray, var: np.ndarray | float) -> UpdateStatus:
        """Body rates p, q, r (rad/s, FRD) from a gyro."""
        return self._measure_diag("rates", t, ANG, pqr, var)

    def update_dvl(self, sample: DvlSample) -> UpdateStatus:
        """Bottom-track velocity over ground (FRD)."""
        return self.update_velocity(sample.t, sample.velocity, sample.var)

    def update_velocity(self, t: float, uvw: np.ndarray, var: np.ndarray | float) -> UpdateStatus:
        """Body velocity u, v, w (m/s, FRD)."""
        return self._measure_diag("dvl", t, LIN, uvw, var)

    def update_pressure(self, sample: PressureSample) -> UpdateStatus:
        """Absolute pressure -> depth with the configured density, gravity and surface pressure."""
        c = self.config
        depth = depth_from_pressure(sample.pressure_pa, c.atmospheric_pressure, c.water_density, c.gravity)
        return self.update_depth(sample.t, depth, depth_variance(sample.var, c.water_density, c.gravity))

    def update_depth(self, t: float, depth: float, var: float) -> UpdateStatus:
        """Depth D (m, down)."""
        return self._measure_diag("depth", t, _D, [depth], var)

    def update_usbl(self, sample: UsblSample) -> UpdateStatus:
        """Acoustic fix of the vehicle's NED position."""
        return self.update_position(sample.t, sample.position_ned, sample.var)

    def update_position(self, t: float, pos_ned: np.ndarray, var3: np.ndarray | float) -> UpdateStatus:
        """Absolute NED position fix (USBL/LBL)."""
        return self._measure_diag("position", t, POS, pos_ned, var3)

    def update_gps(self, t: float, lat: float, lon: float, var_h: float) -> UpdateStatus:
        """Horizontal fix from WGS-84 degrees, mapped to N, E about the configured datum."""
        ll = _vector([lat, lon], 2)
        if ll is None or abs(ll[0]) > 90.0:
            return self._invalid("gps")
        n, e, _ = geodetic_to_ned(ll[0], ll[1], 0.0, self.config.datum_latitude, self.config.datum_longitude)
        return self._measure_diag("gps", t, _NE, [n, e], var_h)

    def process(self, samples: Iterable[object]) -> list[UpdateStatus | tuple[UpdateStatus, UpdateStatus]]:
        """Fuse samples in stamp order (stable for equal stamps); one status per sample, in that order."""

        def stamp(s: object) -> float:
            t = float(getattr(s, "t", math.nan))
            return t if math.isfinite(t) else -math.inf

        results: list[UpdateStatus | tuple[UpdateStatus, UpdateStatus]] = []
        for s in sorted(samples, key=stamp):
            if isinstance(s, ImuSample):
                results.append(self.update_imu(s))
            elif isinstance(s, DvlSample):
                results.append(self.update_dvl(s))
            elif isinstance(s, PressureSample):
                results.append(self.update_pressure(s))
            elif isinstance(s, UsblSample):
                results.append(self.update_usbl(s))
            elif isinstance(s, GpsSample):
                results.append(self.update_gps(s.t, s.latitude, s.longitude, s.var_horizontal))
            elif isinstance(s, WaterTrackSample):  # no current states in this filter: nothing to observe
                results.append(UpdateStatus.REJECTED)
            else:
                raise TypeError(f"no update for samples of type {type(s).__name__}")
        return results

    # ----------------------------------------------------------------- internals
    def _invalid(self, name: str) -> UpdateStatus:
        self.counters[name].invalid += 1
        return UpdateStatus.INVALID

    def _measure_diag(self, name: str, t: float, sl: slice, z: object, var: object) -> UpdateStatus:
        """Validate a measurement of the states `sl` with independent errors, then fuse it."""
        k = sl.stop - sl.start
        zz = _vector(z, k)
        vv = _variances(var, k)
        if zz is None or vv is None or not _finite_time(t):
            return self._invalid(name)
        return self._measure(name, float(t), sl, zz, np.diag(np.maximum(vv, self.config.min_variance)))

    def _measure(self, name: str, t: float, sl: slice, z: np.ndarray, R: np.ndarray) -> UpdateStatus:
        """Predict to t, then initialise the unmeasured states of `sl` and correct the others."""
        self.predict_to(t)
        counters = self.counters[name]
        fresh = ~self._known[sl]
        if fresh.all():
            self._initialise(sl, z, R)
            counters.initialised += 1
            return UpdateStatus.INITIALISED
        status = UpdateStatus.ACCEPTED
        idx: slice | np.ndarray = sl
        if fresh.any():  # e.g. a USBL fix after depth is known: initialise N, E and correct D
            all_idx = np.arange(sl.start, sl.stop)
            self._initialise(all_idx[fresh], z[fresh], R[np.ix_(fresh, fresh)])
            keep = ~fresh
            idx, z, R = all_idx[keep], z[keep], R[np.ix_(keep, keep)]
            status = UpdateStatus.INITIALISED
        if not self._correct(name, idx, z, R, angular=sl == ATT):
            counters.rejected += 1
            self._streak[name] += 1
            if self._streak[name] < self.config.lockout[name]:
                return UpdateStatus.REJECTED
            self._streak[name] = 0
            self._initialise(idx, z, R)
            counters.reinitialised += 1
            return UpdateStatus.REINITIALISED
        self._streak[name] = 0
        if status is UpdateStatus.INITIALISED:
            counters.initialised += 1
        else:
            counters.accepted += 1
        return status

    def _initialise(self, idx: slice | np.ndarray, z: np.ndarray, R: np.ndarray) -> None:
        """First measurement of these states: x = z, P block = R, no correlation with the rest."""
        self._x[idx] = z
        self._P[idx, :] = 0.0
        self._P[:, idx] = 0.0
        self._P[_block(idx)] = R
        self._known[idx] = True
        self._wrap()

    def _correct(self, name: str, idx: slice | np.ndarray, z: np.ndarray, R: np.ndarray, angular: bool) -> bool:
        """Gated Kalman correction with Joseph-form covariance; False (state untouched) if gated."""
        P = self._P
        PHt = P[:, idx]
        S = PHt[idx, :] + R
        y = z - self._x[idx]
        if angular:
            for i in range(y.shape[0]):
                y[i] = wrap_angle(y[i])
        try:
            S_inv = np.linalg.inv(S)
        except np.linalg.LinAlgError:
            return False
        d2 = float(y @ S_inv @ y)
        gate = self.config.gate_sigma[name]
        if not (0.0 <= d2 < gate * gate):  # also refuses NaN and a non-positive-definite S
            return False
        K = PHt @ S_inv
        self._x = self._x + K @ y
        self._wrap()
        IKH = _I.copy()
        IKH[:, idx] -= K
        P = IKH @ P @ IKH.T + K @ R @ K.T
        self._P = 0.5 * (P + P.T)
        return True

    def _wrap(self) -> None:
        for i in range(ATT.start, ATT.stop):
            self._x[i] = wrap_angle(self._x[i])


__all__ = ["ConstantVelocityEkf", "EkfConfig", "MeasurementCounters", "UpdateStatus", "ekf_config_from_params"]

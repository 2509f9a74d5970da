"""Offline navigation runs: a kinematic vehicle, the simulator's sensor models, the estimator core.

No ROS graph: the truth comes from a small kinematic vehicle (surge, yaw rate and heave follow
commanded values through first-order lags, level attitude, no sway) integrated at the simulator's
100 Hz; `auv_dynamics.sensors.SensorSuite` measures it (noise, IMU biases, delays, lever arms as
configured) and the filter fuses each 0.1 s batch and predicts to the step end, exactly as the
estimator node does. Guidance sees the truth, so every filter setting flies the same trajectory.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auv_common.frames import quat_multiply, wrap_angle
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_dynamics.sensors import SensorSuite
from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.filters import make_filter

DT = 0.01  # physics step, s
SUBSTEPS = 10  # physics steps per 0.1 s control step

# iBubble's sensors (vehicle file) with IMU turn-on biases and bias walks on.
BIASED_SENSORS = {
    "imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02,
            "gyro_turn_on_bias": 0.002, "accel_turn_on_bias": 0.01, "gyro_bias_walk": 1e-4, "accel_bias_walk": 1e-3},
    "dvl": {"rate": 5.0, "noise": 0.003},
    "pressure": {"rate": 10.0, "noise": 50.0, "atmospheric": 101325.0},
    "usbl": {"rate": 1.0, "noise": 0.15},
    "gps": {"rate": 1.0, "noise": 1.5, "max_depth": 0.15},
}

Commands = Callable[[float, NavState], tuple[float, float, float]]  # (t, truth) -> (yaw, surge, depth)


@dataclass(frozen=True)
class Agility:
    """Lags and limits of the kinematic vehicle."""

    tau_yaw: float = 1.5  # s, heading error -> yaw rate demand
    tau_rate: float = 0.3  # s, yaw-rate lag
    max_rate: float = math.radians(20.0)
    tau_surge: float = 1.0
    max_accel: float = 0.5  # m/s^2
    tau_heave: float = 1.0


@dataclass
class NavRun:
    t: np.ndarray
    truth: np.ndarray  # N, E, D
    estimate: np.ndarray
    sigma_h: np.ndarray  # sqrt(P_NN + P_EE)
    nees: np.ndarray  # position + velocity + attitude (9 dof), nan before initialisation
    gyro_bias: np.ndarray  # estimated, per step
    accel_bias: np.ndarray
    true_gyro_bias: np.ndarray
    true_accel_bias: np.ndarray
    surge: np.ndarray  # true u
    filter: object
    true_current: np.ndarray | None = None  # NED, per step (with a current)
    current: np.ndarray | None = None  # estimated [c_N, c_E], nan without current states
    nees_current: np.ndarray | None = None  # [δc_N, δc_E] alone (2 dof)
    nees_full: np.ndarray | None = None  # position, velocity, attitude and current (11 dof)

    @property
    def current_error(self) -> np.ndarray:
        """|estimated − true horizontal current| per step (m/s)."""
        return np.hypot(*(self.current - self.true_current[:, :2]).T)

    @property
    def horizontal_error(self) -> np.ndarray:
        return np.hypot(*(self.estimate[:, :2] - self.truth[:, :2]).T)

    def window(self, start: float, end: float = math.inf) -> np.ndarray:
        return (self.t >= start) & (self.t < end)

    def rms(self, start: float, end: float = math.inf) -> tuple[float, float]:
        m = self.window(start, end)
        e = self.estimate[m] - self.truth[m]
        return math.sqrt(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2)), math.sqrt(np.mean(e[:, 2] ** 2))


def vehicle_with(sensors: dict):
    return dataclasses.replace(load_vehicle(vehicle_file("ibubble")), sensors=sensors)


def survey_commands() -> Commands:
    """The shipped default survey, through the way-point tracker on the true state."""
    from auv_guidance.mission import load_mission, mission_file
    from auv_guidance.tracker import WaypointTracker

    guidance = WaypointTracker(load_mission(mission_file("default_survey")), np.zeros(3))

    def commands(t: float, truth: NavState) -> tuple[float, float, float]:
        ref = guidance.update(t, truth).reference
        return ref.yaw, float(ref.velocity_body[0]), float(ref.position_ned[2])

    return commands


def fly(commands: Commands, duration: float, seed: int, sensors: dict | None = None, params: dict | None = None,
        agility: Agility = Agility(), filter_sensors: dict | None = None, yaw0: float = 0.0,
        depth0: float = 0.0, drop: Callable[[object], bool] | None = None,
        on_step: Callable[[float, object, NavState], None] | None = None,
        current: Callable[[float], np.ndarray] | None = None, seabed_depth: float | None = None) -> NavRun:
    """Fly `duration` s; the filter is configured from `params` over the vehicle file with `filter_sensors`
    (default: the simulated `sensors`), so a test can give the filter other geometry than the truth;
    `drop(sample)` True withholds a sample from the filter (an outage); `on_step(t, filter, truth)` runs
    after each control step (to poke the filter or read its health). `current(t)`: the water's velocity
    (NED) the vehicle flies in: it drifts with it (its surge and heave are through the water), and the
    water track sees the velocity relative to it."""
    sensors = sensors or BIASED_SENSORS
    vehicle = vehicle_with(sensors)
    suite = SensorSuite(sensors, seed, vehicle.rho, vehicle.gravity, vehicle.geodetic_origin, seabed_depth=seabed_depth)
    ekf = make_filter(ekf_config_from_params(params or {}, vehicle_with(filter_sensors or sensors)))
    n_pos = np.array([0.0, 0.0, depth0])
    psi, u, r, w = yaw0, 0.0, 0.0, 0.0
    cmd = (yaw0, 0.0, depth0)
    rows: dict[str, list] = {k: [] for k in ("t", "truth", "est", "sig", "nees", "bg", "ba", "tbg", "tba", "u",
                                             "tc", "c", "nees_c", "nees_full")}
    c_now = np.zeros(3) if current is None else np.asarray(current(0.0), dtype=float)
    steps = int(round(duration / DT))
    accel = np.zeros(3)
    for n in range(steps + 1):
        t = n * DT
        if n > 0:  # integrate the last physics step with the rates held at their midpoint values
            r_d = float(np.clip(wrap_angle(cmd[0] - psi) / agility.tau_yaw, -agility.max_rate, agility.max_rate))
            du = float(np.clip((cmd[1] - u) / agility.tau_surge, -agility.max_accel, agility.max_accel))
            dw = (float(np.clip((cmd[2] - n_pos[2]) / 2.0, -0.3, 0.3)) - w) / agility.tau_heave
            dr = (r_d - r) / agility.tau_rate
            um, rm, wm = u + 0.5 * du * DT, r + 0.5 * dr * DT, w + 0.5 * dw * DT
            psim = psi + 0.5 * (r + rm) * 0.5 * DT
            c_mid = c_now if current is None else np.asarray(current(t - 0.5 * DT), dtype=float)
            n_pos = n_pos + DT * (np.array([um * math.cos(psim), um * math.sin(psim), wm]) + c_mid)
            psi = wrap_angle(psi + rm * DT)
            u, r, w = u + du * DT, r + dr * DT, w + dw * DT
            c_now = c_now if current is None else np.asarray(current(t), dtype=float)
            accel = np.array([du, 0.0, dw])
        drift = _body_current(psi, c_now)  # R^T c: the current seen in body axes
        if current is not None and n > 0:  # d/dt (R^T c) = -omega x R^T c for a current steady over the step
            accel = accel - np.cross([0.0, 0.0, r], drift)
        truth = NavState(n_pos.copy(), quaternion_from_euler(0.0, 0.0, psi),
                         np.array([u + drift[0], drift[1], w + drift[2], 0.0, 0.0, r]))
        batch = suite.sample(n, DT, truth, accel, c_now)
        if drop is not None:
            batch = [smp for smp in batch if not drop(smp)]
        if n == 0:
            pending = list(batch)
        else:
            pending.extend(batch)
        if n % SUBSTEPS:
            continue
        ekf.process(pending)
        pending = []
        ekf.predict_to(t)
        if on_step is not None:
            on_step(t, ekf, truth)
        cmd = commands(t, truth)
        _record(rows, t, truth, ekf, suite)
        _record_current(rows, truth, ekf, c_now)
    return NavRun(np.array(rows["t"]), np.array(rows["truth"]), np.array(rows["est"]), np.array(rows["sig"]),
                  np.array(rows["nees"]), np.array(rows["bg"]), np.array(rows["ba"]), np.array(rows["tbg"]),
                  np.array(rows["tba"]), np.array(rows["u"]), ekf, np.array(rows["tc"]), np.array(rows["c"]),
                  np.array(rows["nees_c"]), np.array(rows["nees_full"]))


def _body_current(psi: float, c: np.ndarray) -> np.ndarray:
    """R(ψ)^T c for a level vehicle."""
    cs, sn = math.cos(psi), math.sin(psi)
    return np.array([cs * c[0] + sn * c[1], -sn * c[0] + cs * c[1], c[2]])


def _record_current(rows: dict, truth: NavState, ekf, c_true: np.ndarray) -> None:
    rows["tc"].append(c_true.copy())
    c_hat = getattr(ekf, "current_ned", lambda: None)()
    if c_hat is None or not ekf.initialised:
        rows["c"].append(np.full(2, math.nan))
        rows["nees_c"].append(math.nan)
        rows["nees_full"].append(math.nan)
        return
    P = ekf.covariance()
    ec = c_true[:2] - c_hat[:2]
    rows["c"].append(c_hat[:2].copy())
    rows["nees_c"].append(float(ec @ np.linalg.solve(P[15:17, 15:17], ec)))
    e9 = _errors(ekf, truth)
    e = np.concatenate([e9, ec])
    idx = np.r_[0:9, 15:17]
    rows["nees_full"].append(float(e @ np.linalg.solve(P[np.ix_(idx, idx)], e)))


def _record(rows: dict, t: float, truth: NavState, ekf, suite: SensorSuite) -> None:
    est = ekf.nav_state()
    P = ekf.covariance()
    rows["t"].append(t)
    rows["truth"].append(truth.position_ned.copy())
    rows["est"].append(est.position_ned.copy())
    rows["u"].append(float(truth.velocity_body[0]))
    tbg, tba = suite.imu_bias()
    rows["tbg"].append(tbg)
    rows["tba"].append(tba)
    if hasattr(ekf, "biases"):
        bg, ba = ekf.biases()
        rows["sig"].append(math.sqrt(P[0, 0] + P[1, 1]))
        rows["bg"].append(bg)
        rows["ba"].append(ba)
        rows["nees"].append(_nees(ekf, truth, P) if ekf.initialised else math.nan)
    else:
        rows["sig"].append(math.sqrt(P[0, 0] + P[1, 1]))
        rows["bg"].append(np.zeros(3))
        rows["ba"].append(np.zeros(3))
        rows["nees"].append(math.nan)


def _nees(ekf, truth: NavState, P: np.ndarray) -> float:
    """NEES of [δp, δv (NED), δθ (body)] with the truth against the filter's 9 x 9 covariance block."""
    e = _errors(ekf, truth)
    return float(e @ np.linalg.solve(P[0:9, 0:9], e))


def _errors(ekf, truth: NavState) -> np.ndarray:
    """[δp, δv (NED), δθ (body)]: truth minus estimate."""
    from auv_common.rotations import rotation_matrix

    x = ekf.nominal()
    q_hat = x[6:10]
    dq = quat_multiply(np.array([q_hat[0], -q_hat[1], -q_hat[2], -q_hat[3]]), truth.quaternion)
    dtheta = 2.0 * np.sign(dq[0] or 1.0) * dq[1:]
    v_true = rotation_matrix(truth.quaternion) @ truth.velocity_body[:3]
    return np.concatenate([truth.position_ned - x[0:3], v_true - x[3:6], dtheta])

"""Closed-loop accuracy: noisy SensorSuite data from an analytic trajectory through the EKF.

Truth: 0.5 m/s straight at 3 m depth, then a constant-rate turn. In body axes the whole run is a
constant velocity, so the filter's model is exact except at the onset of the turn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_dynamics.sensors import SensorSuite
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf, EkfConfig

pytestmark = pytest.mark.unit

SENSORS = {
    "imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
    "dvl": {"rate": 5.0, "noise": 0.003},
    "pressure": {"rate": 10.0, "noise": 50.0, "atmospheric": 101325.0},
    "usbl": {"rate": 1.0, "noise": 0.15},
    "gps": {"rate": 1.0, "noise": 1.5, "max_depth": 0.15},
}
DT = 0.01
U, DEPTH = 0.5, 3.0


def truth(t: float, psi0: float, t_turn: float, rate: float) -> tuple[NavState, float]:
    """State and (unwrapped) heading at t: straight along psi0 until t_turn, then yaw rate `rate`."""
    n1, e1 = U * min(t, t_turn) * math.cos(psi0), U * min(t, t_turn) * math.sin(psi0)
    if t <= t_turn:
        psi, r, n, e = psi0, 0.0, n1, e1
    else:
        psi, r = psi0 + rate * (t - t_turn), rate
        n = n1 + U / rate * (math.sin(psi) - math.sin(psi0))
        e = e1 - U / rate * (math.cos(psi) - math.cos(psi0))
    state = NavState(np.array([n, e, DEPTH]), quaternion_from_euler(0.0, 0.0, psi), np.array([U, 0, 0, 0, 0, r]))
    return state, psi


@dataclass
class RunResult:
    horizontal_rms: float
    depth_rms: float
    nees: float
    yaw_errors: np.ndarray
    truth_yaw: np.ndarray
    ekf: ConstantVelocityEkf


def fly(seed: int, duration: float, psi0: float, t_turn: float, rate: float, config: EkfConfig | None = None):
    suite = SensorSuite(SENSORS, seed, 1025.0, 9.81)
    ekf = ConstantVelocityEkf(config)
    errors, nees, yaw_err, yaw_true = [], [], [], []
    for n in range(int(round(duration / DT)) + 1):
        t = n * DT
        state, psi = truth(t, psi0, t_turn, rate)
        ekf.process(suite.sample(n, DT, state, np.zeros(3)))  # d(nu1)/dt = 0 all along
        if not ekf.initialised or n % 10:
            continue
        x = ekf.state()
        yaw_err.append(math.remainder(x[5] - psi, 2 * math.pi))
        yaw_true.append(math.remainder(psi, 2 * math.pi))
        if t >= 5.0:  # after the first USBL fixes have converged N, E
            e = x[0:3] - state.position_ned
            errors.append(e)
            nees.append(float(e @ np.linalg.solve(ekf.covariance()[0:3, 0:3], e)))
    err = np.array(errors)
    return RunResult(
        horizontal_rms=math.sqrt(np.mean(err[:, 0] ** 2 + err[:, 1] ** 2)),
        depth_rms=math.sqrt(np.mean(err[:, 2] ** 2)),
        nees=float(np.mean(nees)),
        yaw_errors=np.array(yaw_err),
        truth_yaw=np.array(yaw_true),
        ekf=ekf,
    )


@pytest.fixture(scope="module")
def straight_then_turn() -> RunResult:
    return fly(seed=42, duration=200.0, psi0=0.0, t_turn=60.0, rate=math.radians(3.0))


def test_position_accuracy(straight_then_turn):
    r = straight_then_turn
    assert r.horizontal_rms <= 0.25, r.horizontal_rms  # USBL alone: 0.15 * sqrt(2) = 0.21 m
    assert r.depth_rms <= 0.05, r.depth_rms


def test_position_covariance_is_consistent(straight_then_turn):
    """Average NEES of (N, E, D) within 0.3-3 times its dimension (3)."""
    assert 0.9 <= straight_then_turn.nees <= 9.0, straight_then_turn.nees


def test_nominal_run_rejects_nothing(straight_then_turn):
    ekf = straight_then_turn.ekf
    assert sum(ekf.rejections.values()) == 0
    assert ekf.counters["position"].accepted == 200 and ekf.counters["dvl"].accepted == 1000
    assert ekf.counters["gps"].accepted == 0  # submerged


def test_heading_wraps_across_180_degrees():
    r = fly(seed=3, duration=40.0, psi0=math.radians(170.0), t_turn=10.0, rate=math.radians(2.0))
    assert r.truth_yaw.max() > math.radians(179.0) and r.truth_yaw.min() < math.radians(-170.0)  # it crossed
    assert np.abs(r.yaw_errors).max() < math.radians(2.0), math.degrees(np.abs(r.yaw_errors).max())
    assert np.all(np.abs(r.ekf.state()[3:6]) <= math.pi)
    assert r.ekf.rejections["attitude"] == 0  # a 360 deg innovation would be gated, not fused
    assert r.horizontal_rms <= 0.25


def test_imu_acceleration_input_keeps_accuracy():
    r = fly(
        seed=7,
        duration=100.0,
        psi0=1.0,
        t_turn=30.0,
        rate=math.radians(-4.0),
        config=EkfConfig(use_imu_acceleration=True),
    )
    assert r.horizontal_rms <= 0.25 and r.depth_rms <= 0.05
    assert 0.9 <= r.nees <= 9.0

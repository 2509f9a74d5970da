"""EKF initialisation, prediction and measurement maps (cf. robot_localization's test_ekf.cpp)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.geodesy import ned_to_geodetic
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler
from auv_common.samples import ImuSample, PressureSample
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf, EkfConfig, UpdateStatus
from auv_estimation.depth import depth_from_pressure
from auv_estimation.ekf_model import derivative, jacobian

pytestmark = pytest.mark.unit


def test_first_position_initialises_exactly_and_p_block_is_r():
    ekf = ConstantVelocityEkf()
    var = np.array([0.04, 0.09, 0.01])
    assert ekf.update_position(0.0, [5.0, -3.0, 2.0], var) is UpdateStatus.INITIALISED
    x, P = ekf.state(), ekf.covariance()
    assert np.array_equal(x[0:3], [5.0, -3.0, 2.0])
    assert np.array_equal(P[0:3, 0:3], np.diag(var))
    assert np.all(P[0:3, 3:] == 0.0) and np.all(P[3:, 0:3] == 0.0)
    assert ekf.time == 0.0 and not ekf.initialised  # attitude still unknown


def test_second_accurate_measurement_pulls_the_state_to_it():
    ekf = ConstantVelocityEkf()
    ekf.update_position(0.0, [1.0, 2.0, 3.0], [1.0, 1.0, 1.0])
    status = ekf.update_position(0.1, [1.5, 2.5, 3.5], [1e-9, 1e-9, 1e-9])
    assert status is UpdateStatus.ACCEPTED
    assert np.allclose(ekf.state()[0:3], [1.5, 2.5, 3.5], atol=1e-3)
    assert np.all(np.diag(ekf.covariance())[0:3] < 1e-6)


def test_depth_first_then_usbl_initialises_ne_and_corrects_d():
    ekf = ConstantVelocityEkf()
    ekf.update_depth(0.0, 3.0, 1e-4)
    status = ekf.update_position(0.0, [10.0, 20.0, 3.3], [0.0225, 0.0225, 0.0225])
    assert status is UpdateStatus.INITIALISED
    x, P = ekf.state(), ekf.covariance()
    assert np.array_equal(x[0:2], [10.0, 20.0]) and np.allclose(P[0:2, 0:2], np.diag([0.0225, 0.0225]))
    # D fused as a 1-D Kalman update: weighted mean of 3.0 (var 1e-4) and 3.3 (var 0.0225)
    w = 0.0225 / (0.0225 + 1e-4)
    assert x[2] == pytest.approx(w * 3.0 + (1 - w) * 3.3, abs=1e-9)
    assert P[2, 2] == pytest.approx(1.0 / (1 / 1e-4 + 1 / 0.0225), rel=1e-9)


def test_pressure_is_converted_to_depth_in_the_estimator():
    assert depth_from_pressure(101325.0 + 1025.0 * 9.81 * 10.0, 101325.0, 1025.0, 9.81) == pytest.approx(10.0)
    ekf = ConstantVelocityEkf(EkfConfig(water_density=1025.0, gravity=9.81, atmospheric_pressure=101325.0))
    ekf.update_pressure(PressureSample(0.0, 101325.0 + 1025.0 * 9.81 * 10.0, 2500.0))
    assert ekf.state()[2] == pytest.approx(10.0, abs=1e-9)
    assert ekf.covariance()[2, 2] == pytest.approx(2500.0 / (1025.0 * 9.81) ** 2)


def test_gps_initialises_north_east_about_the_datum():
    cfg = EkfConfig(datum_latitude=43.0, datum_longitude=5.0)
    lat, lon, _ = ned_to_geodetic(-120.0, 340.0, 0.0, 43.0, 5.0)
    ekf = ConstantVelocityEkf(cfg)
    assert ekf.update_gps(0.0, lat, lon, 2.25) is UpdateStatus.INITIALISED
    assert np.allclose(ekf.state()[0:2], [-120.0, 340.0], atol=1e-6)
    assert np.allclose(ekf.covariance()[0:2, 0:2], 2.25 * np.eye(2))


def test_imu_initialises_attitude_and_rates_and_nav_state_round_trips():
    ekf = ConstantVelocityEkf()
    q = quaternion_from_euler(0.1, -0.05, 2.0)
    imu = ImuSample(0.0, q, np.array([0.0, 0.0, 0.02]), np.array([0, 0, -9.81]), np.full(3, 1e-4), 4e-6, 4e-4)
    assert ekf.update_imu(imu) == (UpdateStatus.INITIALISED, UpdateStatus.INITIALISED)
    assert np.allclose(ekf.state()[3:6], [0.1, -0.05, 2.0])
    ekf.update_position(0.0, [0.0, 0.0, 1.0], 0.01)
    assert ekf.initialised
    nav = ekf.nav_state()
    assert np.allclose(euler_from_quaternion(nav.quaternion), [0.1, -0.05, 2.0])
    assert np.allclose(nav.velocity_body[3:], [0.0, 0.0, 0.02])
    assert ekf.pose_covariance_ned().shape == (6, 6) and ekf.twist_covariance_body().shape == (6, 6)
    assert np.array_equal(ekf.pose_covariance_ned(), ekf.covariance()[:6, :6])
    assert np.array_equal(ekf.twist_covariance_body(), ekf.covariance()[6:, 6:])
    # attitude noise given as a body rotation vector maps to Euler covariance T var T^T (> var on yaw)
    assert ekf.covariance()[5, 5] > 1e-4 and ekf.covariance()[3, 3] > 1e-4


def _with_state(x: np.ndarray, cfg: EkfConfig | None = None) -> ConstantVelocityEkf:
    cfg = cfg or EkfConfig()
    return ConstantVelocityEkf(EkfConfig(**{**cfg.__dict__, "initial_state": x}))


def test_prediction_follows_a_constant_rate_turn():
    """u = 1 m/s, r = 0.1 rad/s from heading 90 deg: a circle of radius 10 m, exact for the model."""
    u, r, psi0, T = 1.0, 0.1, math.pi / 2, 20.0
    x0 = np.zeros(12)
    x0[5], x0[6], x0[11] = psi0, u, r
    ekf = _with_state(x0)
    ekf.predict_to(0.0)
    ekf.predict_to(T)
    psi = psi0 + r * T
    n = (u / r) * (math.sin(psi) - math.sin(psi0))
    e = -(u / r) * (math.cos(psi) - math.cos(psi0))
    x = ekf.state()
    assert np.allclose(x[0:2], [n, e], atol=1e-6)
    assert x[5] == pytest.approx(math.remainder(psi, 2 * math.pi), abs=1e-9)


def test_q_is_a_rate():
    """From a certain state at rest, P after dt is Q dt, plus the integrated white acceleration."""
    cfg = EkfConfig(initial_covariance=np.zeros(12))
    for dt in (0.01, 0.5, 2.0):
        ekf = _with_state(np.zeros(12), cfg)
        ekf.predict_to(0.0)
        ekf.predict_to(dt)
        P = ekf.covariance()
        q = cfg.process_noise
        # position and angles integrate the velocity/rate noise: q dt^3 / 3 (continuous white accel)
        expected = q * dt
        expected[0:6] += np.concatenate([q[6:9], q[9:12]]) * dt**3 / 3.0
        assert np.allclose(np.diag(P), expected, rtol=1e-2), dt
        assert P[0, 6] == pytest.approx(q[6] * dt**2 / 2.0, rel=1e-2)  # cross term of a random walk


@pytest.mark.parametrize("with_force", [False, True])
def test_jacobian_matches_finite_differences(with_force):
    rng = np.random.default_rng(5)
    f = np.array([0.3, -0.2, -9.7]) if with_force else None
    for _ in range(20):
        x = rng.normal(size=12)
        x[4] = rng.uniform(-1.2, 1.2)  # away from the pitch guard
        A = jacobian(x, f, 9.81)
        num = np.zeros((12, 12))
        h = 1e-6
        for j in range(12):
            dx = np.zeros(12)
            dx[j] = h
            num[:, j] = (derivative(x + dx, f, 9.81) - derivative(x - dx, f, 9.81)) / (2 * h)
        assert np.allclose(A, num, atol=1e-6), np.abs(A - num).max()


def test_pitch_near_90_degrees_stays_finite():
    x = np.zeros(12)
    x[4], x[9:12] = math.radians(89.999), [0.1, 0.1, 0.1]
    ekf = _with_state(x)
    ekf.predict_to(0.0)
    ekf.predict_to(1.0)
    assert np.all(np.isfinite(ekf.state())) and np.all(np.isfinite(ekf.covariance()))

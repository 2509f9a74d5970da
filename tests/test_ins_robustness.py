"""The inertial filter's robustness: lock-out recovery, timeouts, bad input, reset / set-pose, GPS
at the surface only, and every setting reachable by name (ROS parameter and reestimate --set)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, fly, vehicle_with

from auv_common.config import ConfigError
from auv_common.samples import DvlSample, GpsSample, ImuSample, UsblSample
from auv_estimation import ekf_config
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf, UpdateStatus
from auv_estimation.ekf_config import ekf_config_from_params
from auv_estimation.filters import make_filter
from auv_estimation.ins_ekf import InsEkf
from auv_estimation.parameters import ESTIMATOR_PARAMETERS

pytestmark = pytest.mark.unit


def straight(t: float, _truth) -> tuple[float, float, float]:
    return 0.5, 0.5, 2.0


def test_a_filter_pushed_5_m_off_and_over_confident_recovers_by_reinitialising_from_the_usbl():
    """After a wrong set-pose with a 1 cm sigma every USBL fix fails the gate; the 10th in a row re-initialises."""
    log = {}

    def poke(t: float, ekf, truth) -> None:
        if abs(t - 30.0) < 1e-9:
            ekf.set_pose(t, truth.position_ned + np.array([5.0, 0.0, 0.0]), truth.quaternion,
                         np.diag([1e-4] * 3 + [1e-6] * 3))
        if abs(t - 45.0) < 1e-9:
            log["events"] = ekf.take_events()
            log["error_45"] = float(np.linalg.norm(ekf.nav_state().position_ned[:2] - truth.position_ned[:2]))

    run = fly(straight, 60.0, seed=5, on_step=poke)
    c = run.filter.counters["position"]
    assert c.rejected >= 10 and c.reinitialised == 1
    assert log["events"] and log["events"][0].startswith("position: 10 rejections in a row")
    assert log["error_45"] < 0.5
    late = run.window(50.0)
    assert np.all(run.horizontal_error[late] <= 3.0 * run.sigma_h[late])


def test_the_constant_velocity_filter_is_still_selectable():
    cfg = ekf_config_from_params({"process_model": "constant_velocity"}, vehicle_with(BIASED_SENSORS))
    assert isinstance(make_filter(cfg), ConstantVelocityEkf)
    assert isinstance(make_filter(ekf_config_from_params({}, vehicle_with(BIASED_SENSORS))), InsEkf)


def test_a_silent_sensor_is_a_warning_after_its_timeout_then_an_error_and_its_covariance_grows():
    health = {}

    def watch(t: float, ekf, _truth) -> None:
        health[round(t, 1)] = {s: level for level, s, _age in ekf.health(t)}

    run = fly(straight, 70.0, seed=6, drop=lambda s: isinstance(s, DvlSample) and s.t >= 40.0, on_step=watch)
    assert "dvl" not in health[41.0]  # 1 s: within the 2 s timeout
    assert health[43.0]["dvl"] == 1  # WARN
    assert health[51.0]["dvl"] == 2  # ERROR after 5 x 2 s
    assert set(health[51.0]) == {"dvl"}
    P = run.filter.covariance()
    assert P[3, 3] > 1e-4  # velocity sigma > 1 cm/s with no DVL for 30 s (3 mm/s DVL: ~1e-6 before)


def _started() -> InsEkf:
    run = fly(straight, 12.0, seed=7)
    return run.filter


def test_non_finite_samples_are_refused_and_counted_without_touching_the_state():
    ekf = _started()
    x, P = ekf.nominal(), ekf.covariance()
    t = ekf.time
    nan3 = np.array([np.nan, 0.0, 0.0])
    imu = ImuSample(t + 0.02, np.array([1.0, 0, 0, 0]), nan3, np.zeros(3), 1e-5, 1e-6, 1e-4)
    assert ekf.fuse(imu)[0] is UpdateStatus.INVALID
    assert ekf.fuse(DvlSample(t + 0.02, np.array([np.inf, 0, 0]), 1e-5)) is UpdateStatus.INVALID
    assert ekf.fuse(UsblSample(t + 0.02, np.array([0.0, 0.0, 2.0]), np.array([np.nan] * 3))) is UpdateStatus.INVALID
    assert ekf.fuse(UsblSample(math.nan, np.zeros(3), np.ones(3))) is UpdateStatus.INVALID
    assert ekf.counters["dvl"].invalid == 1 and ekf.counters["position"].invalid == 2
    assert ekf.counters["attitude"].invalid == 1
    np.testing.assert_array_equal(ekf.nominal(), x)
    np.testing.assert_array_equal(ekf.covariance(), P)


def test_gps_is_used_only_while_the_estimate_is_at_the_surface():
    ekf = _started()  # 2 m deep
    lat, lon = ekf.config.datum_latitude, ekf.config.datum_longitude
    assert ekf.fuse(GpsSample(ekf.time, lat, lon, 0.0, 2.25)) is UpdateStatus.REJECTED
    assert ekf.counters["gps"].ignored == 1


def test_reset_forgets_everything_and_set_pose_imposes_a_pose_with_its_covariance():
    ekf = _started()
    assert ekf.initialised
    ekf.reset()
    assert not ekf.initialised and ekf.time is None
    q = np.array([math.cos(0.25), 0.0, 0.0, math.sin(0.25)])  # yaw 0.5 rad
    cov = np.diag([0.04, 0.09, 0.01, 1e-4, 1e-4, 4e-4])
    assert ekf.set_pose(3.0, np.array([1.0, 2.0, 3.0]), q, cov)
    assert ekf.initialised
    np.testing.assert_allclose(ekf.nav_state().position_ned, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(ekf.pose_covariance_ned(), cov + np.eye(6) * ekf.config.min_variance)
    assert not ekf.set_pose(3.0, np.array([np.nan, 0, 0]), q, cov)


def test_every_filter_setting_is_a_declared_ros_parameter_and_a_reestimate_key():
    declared = {spec.name for spec in ESTIMATOR_PARAMETERS}
    missing = [k for k in ekf_config._KEYS if f"ekf.{k}" not in declared]
    assert missing == []
    cfg = ekf_config_from_params({"lockout_rejections": 3, "timeout_dvl": 4.0, "history_window": 0.0,
                                  "dvl_lever_arm": [0.1, 0.0, 0.2]})
    assert cfg.lockout["dvl"] == 3 and cfg.timeouts["dvl"] == 4.0 and cfg.ins["history_window"] == 0.0
    np.testing.assert_array_equal(cfg.dvl_geometry.lever_arm, [0.1, 0.0, 0.2])
    with pytest.raises(ConfigError, match="lockout_rejections"):
        ekf_config_from_params({"lockout_rejections": 2.5})
    with pytest.raises(ConfigError, match="process_model"):
        ekf_config_from_params({"process_model": "ukf"})
    with pytest.raises(ConfigError, match="dvl_lever_arm"):
        ekf_config_from_params({"dvl_lever_arm": [0.1, 0.0]})


def test_a_deep_copy_forecasts_without_touching_the_original():
    """The free-running estimator forecasts on a deep copy; the copy shares no mutable state."""
    import copy

    ekf = _started()
    x, P, n = ekf.nominal(), ekf.covariance(), len(ekf._history)
    f = copy.deepcopy(ekf)
    f.predict_to(ekf.time + 1.0)
    f.fuse(UsblSample(ekf.time - 0.5, ekf.nav_state().position_ned + 0.1, np.full(3, 0.0225)))  # a late fix
    np.testing.assert_array_equal(ekf.nominal(), x)
    np.testing.assert_array_equal(ekf.covariance(), P)
    assert len(ekf._history) == n and ekf.counters["position"].late == 0
    assert f.counters["position"].late == 1 and f.time == ekf.time + 1.0

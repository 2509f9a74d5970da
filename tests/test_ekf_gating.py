"""Outlier gating, refusal of non-finite input, and time ordering of the EKF."""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
import pytest

from auv_common.rotations import quaternion_from_euler
from auv_common.samples import DvlSample, ImuSample, PressureSample, UsblSample
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf, EkfConfig, UpdateStatus, ekf_config_from_params

pytestmark = pytest.mark.unit

USBL_VAR = np.full(3, 0.15**2)


def _track(config: EkfConfig | None) -> ConstantVelocityEkf:
    ekf = ConstantVelocityEkf(config)
    q = quaternion_from_euler(0.0, 0.0, 0.3)
    for k in range(201):
        t = 0.1 * k
        ekf.update_imu(ImuSample(t, q, np.zeros(3), np.array([0, 0, -9.81]), np.full(3, 2.5e-5), 4e-6, 4e-4))
        if k % 2 == 0:
            ekf.update_dvl(DvlSample(t, np.zeros(3), np.full(3, 9e-6)))
        if k % 10 == 0:
            ekf.update_position(t, [10.0, 20.0, 3.0], USBL_VAR)
    return ekf


@functools.cache
def _default_tracked() -> ConstantVelocityEkf:
    return _track(None)


def tracking_filter(config: EkfConfig | None = None) -> ConstantVelocityEkf:
    """A (fresh copy of a) filter that has seen 20 s of consistent data at rest at (10, 20, 3)."""
    ekf = copy.deepcopy(_default_tracked()) if config is None else _track(config)
    assert ekf.initialised and sum(ekf.rejections.values()) == 0
    return ekf


def snapshot(ekf: ConstantVelocityEkf) -> tuple[np.ndarray, np.ndarray, float | None]:
    return ekf.state(), ekf.covariance(), ekf.time


def assert_untouched(ekf: ConstantVelocityEkf, before: tuple) -> None:
    x, P, t = before
    assert np.allclose(ekf.state(), x, atol=1e-9, rtol=0)
    assert np.allclose(ekf.covariance(), P, atol=1e-9, rtol=0)
    assert ekf.time == t


def test_outlier_usbl_fix_50_m_off_is_gated_and_counted():
    ekf = tracking_filter()
    before = snapshot(ekf)
    status = ekf.update_position(ekf.time, [60.0, 20.0, 3.0], USBL_VAR)
    assert status is UpdateStatus.REJECTED
    assert_untouched(ekf, before)
    assert ekf.rejections["position"] == 1 and ekf.counters["position"].accepted == 20
    assert ekf.statistics()["position_rejected"] == 1
    # an honest fix right after is still accepted
    assert ekf.update_position(ekf.time, [10.1, 20.0, 3.0], USBL_VAR) is UpdateStatus.ACCEPTED


def test_gate_is_configurable_per_measurement():
    ekf = tracking_filter(ekf_config_from_params({"gate_sigma_position": 1e6}))
    x0, P0 = ekf.state(), ekf.covariance()
    assert ekf.update_position(ekf.time, [60.0, 20.0, 3.0], USBL_VAR) is UpdateStatus.ACCEPTED
    # ungated, the outlier drags N by the Kalman gain P / (P + R) (P is diagonal in N, E, D here)
    gain = P0[0, 0] / (P0[0, 0] + USBL_VAR[0])
    assert ekf.state()[0] == pytest.approx(x0[0] + gain * (60.0 - x0[0]), rel=1e-6)


def test_gate_threshold_is_in_sigmas():
    """A depth innovation of 4.9 sigma passes a 5-sigma gate; 5.1 sigma does not."""
    for n_sigma, expected in ((4.9, UpdateStatus.ACCEPTED), (5.1, UpdateStatus.REJECTED)):
        ekf = tracking_filter()
        P_dd = ekf.covariance()[2, 2]
        var = 1e-3
        z = ekf.state()[2] + n_sigma * math.sqrt(P_dd + var)
        assert ekf.update_depth(ekf.time, z, var) is expected


NAN = math.nan


@pytest.mark.parametrize(
    ("update", "name"),
    [
        (lambda f, t: f.update_position(t, [NAN, 20.0, 3.0], USBL_VAR), "position"),
        (lambda f, t: f.update_position(t, [10.0, 20.0, 3.0], [0.1, math.inf, 0.1]), "position"),
        (lambda f, t: f.update_position(t, [10.0, 20.0, 3.0], [0.1, -0.1, 0.1]), "position"),
        (lambda f, t: f.update_position(NAN, [10.0, 20.0, 3.0], USBL_VAR), "position"),
        (lambda f, t: f.update_position(t, [10.0, 20.0], USBL_VAR), "position"),
        (lambda f, t: f.update_depth(t, NAN, 1e-4), "depth"),
        (lambda f, t: f.update_pressure(PressureSample(t, NAN, 2500.0)), "depth"),
        (lambda f, t: f.update_dvl(DvlSample(t, np.array([0.5, NAN, 0.0]), np.full(3, 1e-5))), "dvl"),
        (lambda f, t: f.update_gps(t, NAN, -4.4, 2.0), "gps"),
        (lambda f, t: f.update_attitude_quaternion(t, np.array([NAN, 0, 0, 0]), 1e-4), "attitude"),
        (lambda f, t: f.update_rates(t + 5.0, [0.0, math.inf, 0.0], 1e-4), "rates"),
    ],
)
def test_non_finite_input_is_refused_and_state_untouched(update, name):
    ekf = tracking_filter()
    before = snapshot(ekf)
    assert update(ekf, ekf.time) is UpdateStatus.INVALID
    assert_untouched(ekf, before)  # not even a predict to the (later) stamp happened
    assert ekf.counters[name].invalid == 1


def test_non_finite_predict_is_refused():
    ekf = tracking_filter()
    before = snapshot(ekf)
    assert ekf.predict_to(NAN) is False
    assert_untouched(ekf, before)


def test_late_sample_is_fused_without_predicting_backwards():
    ekf = tracking_filter()
    t = ekf.time
    assert ekf.update_depth(t - 0.5, 3.01, 1e-4) is UpdateStatus.ACCEPTED
    assert ekf.time == t
    assert ekf.predict_to(t - 1.0) and ekf.time == t


def test_process_sorts_by_stamp_and_dispatches_by_type():
    ekf = ConstantVelocityEkf()
    q = quaternion_from_euler(0.0, 0.0, 1.0)
    samples = [
        UsblSample(0.2, np.array([1.0, 2.0, 3.0]), USBL_VAR),
        ImuSample(0.0, q, np.zeros(3), np.array([0, 0, -9.81]), np.full(3, 1e-4), 4e-6, 4e-4),
        PressureSample(0.1, 101325.0 + 1025.0 * 9.81 * 3.0, 100.0),
    ]
    results = ekf.process(samples)
    assert results[0] == (UpdateStatus.INITIALISED, UpdateStatus.INITIALISED)  # IMU at t = 0 came first
    assert results[1] is UpdateStatus.INITIALISED  # depth
    assert results[2] is UpdateStatus.INITIALISED  # USBL N, E (and D updated)
    assert ekf.time == pytest.approx(0.2) and ekf.initialised
    with pytest.raises(TypeError):
        ekf.process([object()])

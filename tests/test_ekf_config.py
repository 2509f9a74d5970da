"""EKF tuning from plain parameters: defaults, overrides and errors that name the field."""

from __future__ import annotations

import array
from types import SimpleNamespace

import numpy as np
import pytest

from auv_common.config import ConfigError
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf
from auv_estimation.ekf_config import DEFAULT_PROCESS_NOISE, INS_MEASUREMENTS, EkfConfig, ekf_config_from_params

pytestmark = pytest.mark.unit


def test_empty_params_give_the_defaults():
    cfg = ekf_config_from_params({})
    ref = EkfConfig()
    assert np.array_equal(cfg.process_noise, DEFAULT_PROCESS_NOISE)
    assert cfg.gate_sigma == dict.fromkeys(INS_MEASUREMENTS, 5.0)
    assert (cfg.water_density, cfg.gravity, cfg.atmospheric_pressure) == (1025.0, 9.81, 101325.0)
    assert (cfg.datum_latitude, cfg.datum_longitude) == (ref.datum_latitude, ref.datum_longitude)


def test_overrides_and_ros_double_arrays():
    q = array.array("d", [1e-5] * 12)  # what rclpy returns for a double[] parameter
    cfg = ekf_config_from_params({"process_noise": q, "gate_sigma": 4.0, "gate_sigma_gps": 3.0, "water_density": 1000})
    assert np.allclose(cfg.process_noise, 1e-5)
    assert cfg.gate_sigma["gps"] == 3.0 and cfg.gate_sigma["dvl"] == 4.0
    assert cfg.water_density == 1000.0
    ConstantVelocityEkf(cfg)  # usable


def test_vehicle_supplies_the_physical_constants_and_datum():
    vehicle = SimpleNamespace(
        rho=998.0, gravity=9.80665, geodetic_origin=(43.1, 5.9), sensors={"pressure": {"atmospheric": 100000.0}}
    )
    cfg = ekf_config_from_params({}, vehicle)
    assert (cfg.water_density, cfg.gravity, cfg.atmospheric_pressure) == (998.0, 9.80665, 100000.0)
    assert (cfg.datum_latitude, cfg.datum_longitude) == (43.1, 5.9)
    assert ekf_config_from_params({"water_density": 1030.0}, vehicle).water_density == 1030.0


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"proces_noise": [0.0] * 12}, "proces_noise"),
        ({"process_noise": [0.1] * 11}, "process_noise"),
        ({"process_noise": [0.1] * 3 + [-1.0] + [0.1] * 8}, "process_noise[3]"),
        ({"initial_covariance": [0.1] * 5 + [float("nan")] + [0.1] * 6}, "initial_covariance[5]"),
        ({"gate_sigma": 0.0}, "gate_sigma"),
        ({"gate_sigma_dvl": -2.0}, "gate_sigma_dvl"),
        ({"use_imu_acceleration": 1}, "use_imu_acceleration"),
        ({"datum_latitude": 95.0}, "datum_latitude"),
        ({"max_predict_step": 0.0}, "max_predict_step"),
    ],
)
def test_bad_params_name_the_field(params, field):
    with pytest.raises(ConfigError) as err:
        ekf_config_from_params(params, source="estimator.yaml")
    assert err.value.field == field and err.value.source == "estimator.yaml"


def test_direct_construction_is_checked():
    with pytest.raises(ValueError):
        EkfConfig(process_noise=np.ones(11))
    with pytest.raises(ValueError):
        EkfConfig(gate_sigma={"dvl": 5.0})

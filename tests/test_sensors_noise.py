"""Sensor physics and noise statistics: numbers from hydrostatics and rigid-body kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.config import ConfigError
from auv_common.frames import quat_multiply
from auv_common.geodesy import geodetic_to_ned
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_common.samples import GpsSample, ImuSample
from auv_dynamics.sensors import SensorSuite, specific_force

pytestmark = pytest.mark.unit

RHO, G, DT = 1025.0, 9.81, 0.01
SIGMA = {"orientation": 0.005, "gyro": 0.002, "accel": 0.02, "dvl": 0.003, "pressure": 50.0, "usbl": 0.15}
# Every sensor at the physics rate so that N steps give N samples of each.
FAST = {
    "imu": {"rate": 100.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
    "dvl": {"rate": 100.0, "noise": 0.003},
    "pressure": {"rate": 100.0, "noise": 50.0, "atmospheric": 101325.0},
    "usbl": {"rate": 100.0, "noise": 0.15},
}
N = 20000


def collect(config: dict, state: NavState, accel: np.ndarray | None = None, n: int = N, seed: int = 11) -> dict:
    suite = SensorSuite(config, seed, RHO, G)
    out: dict[str, list] = {}
    for k in range(n):
        for s in suite.sample(k, DT, state, np.zeros(3) if accel is None else accel):
            out.setdefault(type(s).__name__, []).append(s)
    return out


def rotation_vector(q: np.ndarray) -> np.ndarray:
    """log of a unit quaternion, as a rotation vector."""
    q = q if q[0] >= 0 else -q
    s = np.linalg.norm(q[1:])
    return 2.0 * math.atan2(s, q[0]) * q[1:] / s if s > 1e-15 else 2.0 * q[1:]


def check_white(errors: np.ndarray, sigma: float) -> None:
    """Per-axis std within 5 % of sigma and mean within 4 standard errors of 0."""
    errors = np.atleast_2d(errors.T).T
    std = errors.std(axis=0)
    assert np.all(np.abs(std / sigma - 1.0) < 0.05), (std, sigma)
    assert np.all(np.abs(errors.mean(axis=0)) < 4.0 * sigma / math.sqrt(len(errors))), errors.mean(axis=0)


STATE = NavState(
    position_ned=np.array([10.0, -4.0, 10.0]),
    quaternion=quaternion_from_euler(0.1, -0.2, 2.5),
    velocity_body=np.array([0.8, -0.1, 0.05, 0.01, -0.02, 0.05]),
)


@pytest.fixture(scope="module")
def samples() -> dict:
    return collect(FAST, STATE)


def test_imu_noise_matches_configuration(samples):
    imu = samples["ImuSample"]
    q_inv = STATE.quaternion * np.array([1.0, -1.0, -1.0, -1.0])
    att = np.array([rotation_vector(quat_multiply(q_inv, s.quaternion)) for s in imu])  # body-frame error
    check_white(att, SIGMA["orientation"])
    check_white(np.array([s.angular_velocity for s in imu]) - STATE.velocity_body[3:], SIGMA["gyro"])
    f_true = specific_force(STATE, np.zeros(3), G)
    check_white(np.array([s.linear_acceleration for s in imu]) - f_true, SIGMA["accel"])
    assert np.allclose(imu[0].orientation_var, SIGMA["orientation"] ** 2)
    assert np.allclose(imu[0].gyro_var, SIGMA["gyro"] ** 2) and np.allclose(imu[0].accel_var, SIGMA["accel"] ** 2)


def test_dvl_usbl_pressure_noise_match_configuration(samples):
    check_white(np.array([s.velocity for s in samples["DvlSample"]]) - STATE.velocity_body[:3], SIGMA["dvl"])
    check_white(np.array([s.position_ned for s in samples["UsblSample"]]) - STATE.position_ned, SIGMA["usbl"])
    p_true = 101325.0 + RHO * G * 10.0
    check_white(np.array([s.pressure_pa for s in samples["PressureSample"]]) - p_true, SIGMA["pressure"])
    assert samples["PressureSample"][0].var == pytest.approx(2500.0)
    assert np.allclose(samples["UsblSample"][0].var, 0.15**2)


def test_pressure_at_10_m_is_hydrostatic():
    quiet = {"pressure": {"rate": 10.0, "noise": 0.0, "atmospheric": 101325.0}}
    s = collect(quiet, NavState(position_ned=np.array([0.0, 0.0, 10.0])), n=1)["PressureSample"][0]
    assert s.pressure_pa == pytest.approx(101325.0 + 1025.0 * 9.81 * 10.0, abs=1e-9)  # 201877.5 Pa
    above = collect(quiet, NavState(position_ned=np.array([0.0, 0.0, -0.5])), n=1)["PressureSample"][0]
    assert above.pressure_pa == pytest.approx(101325.0)  # the port is in air


def test_level_vehicle_at_rest_reads_minus_g_in_frd():
    imu = collect({"imu": FAST["imu"]}, NavState(), n=5000)["ImuSample"]
    f = np.array([s.linear_acceleration for s in imu])
    assert np.allclose(f.mean(axis=0), [0.0, 0.0, -G], atol=4 * 0.02 / math.sqrt(len(f)))
    assert np.all(np.abs(f - [0.0, 0.0, -G]) < 5 * 0.02)  # every sample within 5 sigma


def test_specific_force_physics():
    """Pitched at rest: f = g [sin th, 0, -cos th]; turning at u, r: centripetal u r to starboard (+y)."""
    th = math.radians(20.0)
    pitched = NavState(quaternion=quaternion_from_euler(0.0, th, 1.0))
    assert np.allclose(specific_force(pitched, np.zeros(3), G), [G * math.sin(th), 0.0, -G * math.cos(th)])
    u, r = 1.5, 0.1
    turning = NavState(velocity_body=np.array([u, 0, 0, 0, 0, r]))
    assert np.allclose(specific_force(turning, np.zeros(3), G), [0.0, u * r, -G])
    accelerating = NavState()
    assert np.allclose(specific_force(accelerating, np.array([0.3, 0, 0]), G), [0.3, 0.0, -G])


def test_gps_only_at_the_surface_and_maps_back_to_ned():
    cfg = {"gps": {"rate": 1.0, "noise": 0.0, "max_depth": 0.15}}
    origin = (48.3904, -4.4861)
    submerged = NavState(position_ned=np.array([100.0, 50.0, 0.5]))
    assert "GpsSample" not in collect(cfg, submerged, n=1000)
    surfaced = NavState(position_ned=np.array([100.0, 50.0, 0.1]))
    gps = collect(cfg, surfaced, n=1000)["GpsSample"]
    assert len(gps) == 10 and all(isinstance(s, GpsSample) for s in gps)
    n, e, d = geodetic_to_ned(gps[0].latitude, gps[0].longitude, gps[0].altitude, *origin)
    assert np.allclose([n, e, d], [100.0, 50.0, 0.1], atol=1e-6)


def test_imu_samples_are_unit_quaternions(samples):
    imu: list[ImuSample] = samples["ImuSample"][:100]
    assert np.allclose([np.linalg.norm(s.quaternion) for s in imu], 1.0)


@pytest.mark.parametrize(
    ("config", "field"),
    [
        ({"imu": {**FAST["imu"], "rate": -50.0}}, "sensors.imu.rate"),
        ({"dvl": {"rate": 5.0}}, "sensors.dvl.noise"),
        ({"dvl": {"rate": 5.0, "noise": 0.01, "nosie": 0.1}}, "sensors.dvl.nosie"),
        ({"sonar": {"rate": 1.0}}, "sensors.sonar"),
        ({"usbl": {"rate": 1.0, "noise": -0.1}}, "sensors.usbl.noise"),
        ({"gps": {"rate": "fast", "noise": 1.0}}, "sensors.gps.rate"),
    ],
)
def test_config_errors_name_the_field(config, field):
    with pytest.raises(ConfigError) as err:
        SensorSuite(config, 0, RHO, G)
    assert err.value.field == field

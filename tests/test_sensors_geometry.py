"""Sensor lever arms and mounting rotations (vehicle file), in the simulator and in the filter."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, fly
from test_ins_manoeuvres import AGILE, zigzag

from auv_common.config import ConfigError
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler, rotation_matrix, rotation_matrix_from_euler
from auv_dynamics.sensors import SensorSuite

pytestmark = pytest.mark.unit

DVL_ARM, DVL_RPY, USBL_ARM = [-0.3, 0.1, 0.25], [0.0, 0.0, 45.0], [0.2, 0.0, -0.3]
GEOMETRY = {**BIASED_SENSORS,
            "dvl": {**BIASED_SENSORS["dvl"], "lever_arm": DVL_ARM, "mounting_rpy": DVL_RPY},
            "usbl": {**BIASED_SENSORS["usbl"], "lever_arm": USBL_ARM}}


def _noiseless(sensors: dict) -> dict:
    return {k: {**v, **{n: 0.0 for n in ("noise", "orientation_noise", "gyro_noise", "accel_noise")
                        if n in v}} for k, v in sensors.items()}


def test_the_simulated_dvl_and_usbl_measure_at_their_lever_arms_in_their_own_axes():
    suite = SensorSuite(_noiseless({k: GEOMETRY[k] for k in ("imu", "dvl", "usbl")}), 1, 1025.0, 9.81)
    q = quaternion_from_euler(0.1, -0.05, 1.2)
    nu = np.array([0.5, 0.1, -0.05, 0.2, -0.1, 0.6])
    state = NavState(np.array([10.0, -4.0, 3.0]), q, nu)
    dvl, usbl = [s for s in suite.sample(0, 0.01, state, np.zeros(3)) if not hasattr(s, "quaternion")]
    C = rotation_matrix_from_euler(*np.radians(DVL_RPY))
    expected = C.T @ (nu[:3] + np.cross(nu[3:], DVL_ARM))
    np.testing.assert_allclose(dvl.velocity, expected, atol=1e-12)
    assert abs(dvl.velocity[0] - nu[0]) > 0.05  # the geometry matters here
    np.testing.assert_allclose(usbl.position_ned, state.position_ned + rotation_matrix(q) @ USBL_ARM, atol=1e-12)


def test_a_bad_lever_arm_stops_the_sensor_suite_naming_the_field():
    bad = {"dvl": {"rate": 5.0, "noise": 0.01, "lever_arm": [0.1, "x", 0.0]}}
    with pytest.raises(ConfigError, match=r"dvl\.lever_arm"):
        SensorSuite(bad, 1, 1025.0, 9.81)


@pytest.fixture(scope="module")
def geometry_runs():
    return {
        "matched": fly(zigzag, 100.0, seed=8, sensors=GEOMETRY, agility=AGILE),
        "ignored": fly(zigzag, 100.0, seed=8, sensors=GEOMETRY, agility=AGILE, filter_sensors=BIASED_SENSORS),
    }


def test_the_filter_undoes_the_vehicle_files_geometry(geometry_runs):
    matched, ignored = geometry_runs["matched"], geometry_runs["ignored"]
    rms_m, rms_i = matched.rms(5.0)[0], ignored.rms(5.0)[0]
    print(f"\n150° turns, DVL 45° mounted with lever arm {DVL_ARM}, USBL arm {USBL_ARM}: horizontal RMS "
          f"{rms_m:.3f} m with the geometry, {rms_i:.3f} m without; DVL rejections "
          f"{matched.filter.rejections['dvl']} / {ignored.filter.rejections['dvl']}")
    m = matched.t >= 5.0
    assert matched.horizontal_error[m].max() <= 0.3
    assert np.all(matched.horizontal_error[m] <= 3.0 * matched.sigma_h[m])
    assert rms_i >= 2.0 * rms_m
    assert math.isfinite(rms_i)

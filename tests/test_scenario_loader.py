"""Scenario files: the shipped ones load and mean what they say; bad ones name the file and the field."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_common.config import ConfigError
from auv_common.frames import wrap_angle
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler
from auv_common.vehicle import VEHICLE_DIR
from auv_dynamics.environment import ConstantCurrent, GaussMarkovCurrent, GaussMarkovCurrentConfig
from auv_dynamics.scenario import SCENARIO_DIR, Scenario, load_scenario, merge_sensors, scenario_file
from auv_dynamics.sensors import SensorSuite
from auv_guidance.mission import load_mission, mission_file

pytestmark = pytest.mark.unit

SHIPPED = sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def test_the_three_required_scenarios_ship() -> None:
    assert {"default", "song2016_station_keeping", "ibubble_current"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_scenario_loads_with_its_vehicle_mission_and_sensors(name: str) -> None:
    scenario = load_scenario(name)
    assert isinstance(scenario, Scenario) and scenario.name == name
    assert scenario_file(name) == SCENARIO_DIR / f"{name}.yaml"
    vehicle = scenario.vehicle_params()
    if scenario.mission is not None:
        assert load_mission(mission_file(scenario.mission)).waypoints
    seabed = scenario.environment.seabed_depth
    SensorSuite(vehicle.sensors, scenario.seed, vehicle.rho, vehicle.gravity, seabed_depth=seabed)
    current = scenario.environment.make_current(scenario.seed)
    assert np.all(np.isfinite(current.velocity(0.5 * scenario.duration)))
    substeps = scenario.physics_rate / scenario.control_rate
    assert substeps == round(substeps) >= 1


def test_default_scenario_is_the_bringup_default() -> None:
    s = load_scenario("default")
    assert (s.vehicle, s.mission, s.duration, s.seed, s.control_rate, s.physics_rate) == (
        "ibubble", "default_survey", 160.0, 1, 10.0, 100.0)
    assert s.initial_state.pose == [0.0, 0.0, 0.0, 0.0]
    assert isinstance(s.environment.current, ConstantCurrent)
    assert not np.any(s.environment.current.velocity(0.0))
    assert s.environment.disturbance is None and s.environment.mismatch is None and s.sensors == {}


def test_song_station_keeping_reproduces_the_papers_initial_error() -> None:
    """e(0) = [10 m N, 10 m E, 10 m down, 1 rad]: from η(0) facing north to the station way-point and its heading."""
    s = load_scenario("song2016_station_keeping")
    assert s.vehicle == "jhurov" and s.controller == "robust_filter"
    station = load_mission(mission_file(s.mission)).waypoints[-1]
    assert station.station
    start = s.initial_nav_state()
    np.testing.assert_allclose(station.position_ned - start.position_ned, [10.0, 10.0, 10.0], atol=1e-12)
    yaw = euler_from_quaternion(start.quaternion)[2]
    assert yaw == pytest.approx(0.0, abs=1e-12)  # the paper's ψ(0) = 0
    assert wrap_angle(station.yaw - yaw) == pytest.approx(1.0, abs=1e-12)
    # eq. (39): 10 + 5 sin(0.2π t) N north; at t = 2.5 s, 15 N, seen from the start heading
    w = s.environment.disturbance.wrench(2.5, start.quaternion)
    np.testing.assert_allclose(w, [15.0 * math.cos(yaw), -15.0 * math.sin(yaw), 0, 0, 0, 0], atol=1e-12)
    assert s.environment.disturbance.wrench(7.5, quaternion_from_euler(0, 0, 0))[0] == pytest.approx(5.0)
    assert s.duration >= 251.6 and s.control_rate >= 50.0


def test_ibubble_current_is_gauss_markov_with_the_documented_spreads() -> None:
    s = load_scenario("ibubble_current")
    config = s.environment.current
    assert isinstance(config, GaussMarkovCurrentConfig)
    assert config.speed.stationary_std == pytest.approx(0.03, rel=1e-3)
    assert math.degrees(config.direction.stationary_std) == pytest.approx(15.0, rel=1e-3)
    assert config.vertical.stationary_std == pytest.approx(0.005, rel=1e-3)
    assert config.direction.mean == pytest.approx(math.pi / 2.0)  # toward the east
    v0 = s.environment.make_current(1).velocity(0.0)
    np.testing.assert_allclose(v0, [0.0, 0.15, 0.0], atol=1e-12)  # starts at the means, NED
    a, b = s.environment.make_current(1), s.environment.make_current(1)
    assert isinstance(a, GaussMarkovCurrent) and a is not b
    np.testing.assert_array_equal(a.velocity(100.0), b.velocity(100.0))


def write(tmp_path: Path, data: dict, name: str = "case.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


BASE = {
    "name": "case",
    "vehicle": "jhurov",
    "mission": "station_keeping_origin",
    "initial_state": {"x": 1.0, "y": 2.0, "depth": 3.0, "yaw": 0.5, "body_velocity": [0.1, 0.2, 0.0, 0, 0, 0.05]},
    "environment": {
        "current": {"type": "gauss_markov", "dt": 0.2,
                    "speed": {"mean": 0.1, "time_constant": 50.0, "noise": 0.01, "max": 0.3},
                    "direction": {"mean": 180.0, "time_constant": 100.0, "noise": 1.0},
                    "vertical_up": {"mean": 0.01, "time_constant": 20.0, "noise": 0.001, "min": 0.0, "max": 0.02}},
        "disturbance": {"frame": "body", "force": [[{"bias": 1.0}, {"amplitude": 2.0, "frequency_hz": 0.5}], 0.0, -3.0],
                        "torque": [0.0, 0.0, {"amplitude": 0.5, "frequency_hz": 0.1, "phase": 1.0}]},
        "parameter_variation": {"mass_gain": 0.2, "inertia_gain": 0.1, "omega": 0.2},
        "mismatch": {"factor": 1.25, "fields": ["added_mass", "quadratic_damping"]},
        "seabed_depth": 40.0,
    },
    "sensors": {"usbl": {"dropout": 0.1, "delay": 0.5}, "imu": {"gyro_bias_walk": 1e-4}, "dvl": None},
    "duration": 60.0,
    "seed": 3,
    "control_rate": 20.0,
    "physics_rate": 100.0,
}


def test_a_full_scenario_means_what_it_says(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, BASE))
    assert s.source.endswith("case.yaml") and s.control_rate == 20.0
    nav = s.initial_nav_state()
    np.testing.assert_allclose(nav.position_ned, [2.0, 1.0, 3.0])  # ENU x east, y north -> NED
    assert euler_from_quaternion(nav.quaternion)[2] == pytest.approx(math.pi / 2.0 - 0.5)
    np.testing.assert_allclose(nav.velocity_body, [0.1, -0.2, 0.0, 0.0, 0.0, -0.05])  # FLU -> FRD
    gm = s.environment.current
    assert gm.speed.minimum == 0.0 and gm.direction.mean == pytest.approx(math.pi)
    assert gm.vertical.mean == pytest.approx(-0.01)  # up in the file, down (NED) in the core
    assert (gm.vertical.minimum, gm.vertical.maximum) == (-0.02, -0.0)
    w = s.environment.disturbance.wrench(0.5, [1.0, 0, 0, 0])
    yaw_moment = 0.5 * math.sin(0.1 * math.pi + 1.0)
    np.testing.assert_allclose(w, [1.0 + 2.0 * math.sin(0.5 * math.pi), 0, -3.0, 0, 0, yaw_moment])
    assert s.environment.parameter_variation.scales(math.pi / 0.4) == pytest.approx((1.2, 1.1, 1.0))
    vehicle = s.vehicle_params()
    assert "dvl" not in vehicle.sensors
    assert vehicle.sensors["usbl"] == {"rate": 1.0, "noise": 0.1, "delay": 0.5, "dropout": 0.1}
    assert vehicle.sensors["imu"]["gyro_bias_walk"] == 1e-4 and vehicle.sensors["imu"]["rate"] == 50.0
    plant = s.plant(vehicle)
    np.testing.assert_allclose(plant.quadratic_damping, 1.25 * vehicle.quadratic_damping)
    np.testing.assert_array_equal(plant.linear_damping, vehicle.linear_damping)


def test_paths_resolve_against_the_scenario_directory(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "m.yaml").write_text(mission_file("station_keeping_origin").read_text())
    s = load_scenario(write(tmp_path, {**BASE, "mission": "sub/m.yaml"}))
    assert Path(s.mission) == tmp_path / "sub" / "m.yaml"
    minimal = load_scenario(write(tmp_path, {"vehicle": "ibubble", "duration": 10.0, "seed": 0}, "minimal.yaml"))
    assert minimal.name == "minimal" and minimal.mission is None and minimal.initial_state.pose == [0.0] * 4


def test_merge_sensors_replaces_keys_and_removes_null() -> None:
    base = {"imu": {"rate": 50.0, "gyro_noise": 0.1}, "gps": {"rate": 1.0}}
    merged = merge_sensors(base, {"imu": {"gyro_noise": 0.2}, "gps": None, "usbl": {"rate": 1.0, "noise": 0.1}})
    assert merged == {"imu": {"rate": 50.0, "gyro_noise": 0.2}, "usbl": {"rate": 1.0, "noise": 0.1}}
    assert base["imu"]["gyro_noise"] == 0.1  # the vehicle's mapping is not modified


def _set(data: dict, dotted: str, value) -> dict:
    """A deep copy of data with one dotted path set (value DELETE removes it)."""
    out = yaml.safe_load(yaml.safe_dump(data))
    node = out
    keys = dotted.split(".")
    for key in keys[:-1]:
        node = node[key]
    if value is DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return out


DELETE = object()


@pytest.mark.parametrize(
    ("dotted", "value", "field"),
    [
        ("colour", "red", "colour"),
        ("duration", 0.0, "duration"),
        ("duration", DELETE, "duration"),
        ("seed", -1, "seed"),
        ("seed", 1.5, "seed"),
        ("vehicle", "submarine", "vehicle"),
        ("mission", "missing/nowhere.yaml", "mission"),
        ("physics_rate", 90.0, "physics_rate"),
        ("initial_state.depth", -1.0, "initial_state.depth"),
        ("initial_state.heading", 0.0, "initial_state.heading"),
        ("initial_state.body_velocity", [0.0] * 5, "initial_state.body_velocity"),
        ("environment.wind", 3.0, "environment.wind"),
        ("environment.seabed_depth", -5.0, "environment.seabed_depth"),
        ("environment.current.type", "tidal", "environment.current.type"),
        ("environment.current.speed.min", 0.5, "environment.current.speed.max"),
        ("environment.current.speed.time_constant", -1.0, "environment.current.speed.time_constant"),
        ("environment.current.direction.sigma", 1.0, "environment.current.direction.sigma"),
        ("environment.current.speed.initial", 0.9, "environment.current.speed.initial"),
        ("environment.disturbance.frame", "enu", "environment.disturbance.frame"),
        ("environment.disturbance.force", [0.0, 0.0], "environment.disturbance.force"),
        ("environment.disturbance.torque", [0.0, 0.0, {"amplitude": 1.0, "freq": 0.1}],
         "environment.disturbance.torque[2].freq"),
        ("environment.disturbance.torque", [0.0, 0.0, "5*sin(t)"], "environment.disturbance.torque[2]"),
        ("environment.parameter_variation.omega", 0.0, "environment.parameter_variation.omega"),
        ("environment.mismatch.fields", ["added_mass", "drag"], "environment.mismatch.fields[1]"),
        ("environment.mismatch.factor", -0.8, "environment.mismatch.factor"),
        ("sensors.usbl", {"dropuot": 0.1}, "sensors.usbl.dropuot"),
        ("sensors.usbl", {"dropout": 1.5}, "sensors.usbl.dropout"),
        ("sensors.sonar", {"rate": 1.0}, "sensors.sonar"),
    ],
)
def test_bad_scenarios_name_the_file_and_field(tmp_path: Path, dotted: str, value, field: str) -> None:
    path = write(tmp_path, _set(BASE, dotted, value))
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert err.value.field == field, err.value
    assert err.value.source == str(path)


def test_unknown_packaged_scenario_lists_the_known_ones() -> None:
    with pytest.raises(ConfigError, match="default"):
        scenario_file("no_such_scenario")


@pytest.mark.skipif(not (VEHICLE_DIR / "sdv.yaml").is_file(), reason="no fin-and-propeller vehicle packaged")
def test_plant_variations_need_a_fossen_vehicle(tmp_path: Path) -> None:
    """The NPS AUV II (model nps_auv2) has no Fossen mass/damping terms to scale: refused at load."""
    plain = {"vehicle": "sdv", "duration": 10.0, "seed": 0}
    assert load_scenario(write(tmp_path, plain)).vehicle == "sdv"
    for key, value in (("mismatch", {"factor": 1.2}), ("parameter_variation", {"mass_gain": 0.1, "omega": 0.2})):
        with pytest.raises(ConfigError) as err:
            load_scenario(write(tmp_path, {**plain, "environment": {key: value}}))
        assert err.value.field == f"environment.{key}"

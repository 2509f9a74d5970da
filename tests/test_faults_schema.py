"""The scenario's `faults:` section: shipped fault scenarios mean what they say; bad ones name the file and field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from auv_common.config import ConfigError
from auv_common.vehicle import VEHICLE_DIR, load_vehicle, vehicle_file
from auv_dynamics.faults import FaultSchedule, SensorOutage, ThrusterFault, seconds_to_ns
from auv_dynamics.scenario import load_scenario

pytestmark = pytest.mark.unit

BASE = {
    "vehicle": "ibubble",
    "mission": "default_survey",
    "duration": 160.0,
    "seed": 1,
    "faults": {
        "thrusters": [
            {"thruster": "T3", "mode": "dead", "at": 30.0, "reported_after": 0.5},
            {"thruster": "T5", "mode": "stuck", "at": 10.0, "thrust": -5.0},
            {"thruster": "T6", "mode": "stuck", "at": 12.5},
        ],
        "sensor_outages": [
            {"sensor": "dvl", "start": 40.0, "end": 100.0},
            {"sensor": "dvl", "start": 100.0, "end": 110.0},  # touching windows do not overlap
            {"sensor": "usbl", "start": 0.0, "end": 5.0},
        ],
    },
}


def write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "faulty.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_shipped_fault_scenarios() -> None:
    failure = load_scenario("ibubble_thruster_failure").faults
    assert failure.thrusters == (ThrusterFault("T3", "dead", 30.0, None, 0.0),) and not failure.sensor_outages
    assert failure.reports() == [(30_000_000_000, "T3")]
    late = load_scenario("ibubble_thruster_failure_late_report").faults
    assert late.thrusters == (ThrusterFault("T3", "dead", 36.0, None, 0.5),)
    assert late.reports() == [(36_500_000_000, "T3")]
    horizontal = {t.name for t in load_vehicle(vehicle_file("ibubble")).thrusters if t.direction[2] == 0.0}
    assert "T3" in horizontal
    outage = load_scenario("ibubble_dvl_outage").faults
    assert outage.sensor_outages == (SensorOutage("dvl", 40.0, 100.0), SensorOutage("dvl_water", 40.0, 100.0))
    assert not outage.thrusters
    assert not load_scenario("default").faults and load_scenario("default").faults == FaultSchedule()


def test_a_full_faults_section_means_what_it_says(tmp_path: Path) -> None:
    faults = load_scenario(write(tmp_path, BASE)).faults
    dead, stuck, held = faults.thrusters
    assert (dead.mode, dead.at_ns, dead.reported_ns) == ("dead", 30_000_000_000, 30_500_000_000)
    assert (stuck.thrust, stuck.reported_ns) == (-5.0, None)  # never told
    assert held.thrust is None and held.at_ns == 12_500_000_000
    assert faults.reports() == [(30_500_000_000, "T3")]
    assert faults.in_outage("dvl", seconds_to_ns(40.0)) and faults.in_outage("dvl", seconds_to_ns(109.99))
    assert not faults.in_outage("dvl", seconds_to_ns(39.99)) and not faults.in_outage("dvl", seconds_to_ns(110.0))
    assert faults.in_outage("usbl", 0) and not faults.in_outage("imu", seconds_to_ns(50.0))


def _with(path: str, value) -> dict:
    """BASE with one entry replaced: path 'thrusters.1.thrust' (value DELETE removes the key)."""
    data = yaml.safe_load(yaml.safe_dump(BASE))
    node = data["faults"]
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if key.isdigit() else node[key]
    last = int(keys[-1]) if keys[-1].isdigit() else keys[-1]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return data


DELETE = object()


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        # unknown keys
        ("valves", [], "faults.valves"),
        ("thrusters.0.when", 3.0, "faults.thrusters[0].when"),
        ("sensor_outages.2.duration", 3.0, "faults.sensor_outages[2].duration"),
        # wrong types
        ("thrusters", {"thruster": "T3"}, "faults.thrusters"),
        ("thrusters.0", "T3 dead", "faults.thrusters[0]"),
        ("thrusters.0.at", "30 s", "faults.thrusters[0].at"),
        ("thrusters.0.thruster", 3, "faults.thrusters[0].thruster"),
        ("sensor_outages.0.end", [100.0], "faults.sensor_outages[0].end"),
        ("thrusters.0.reported_after", True, "faults.thrusters[0].reported_after"),
        # missing fields
        ("thrusters.0.mode", DELETE, "faults.thrusters[0].mode"),
        ("thrusters.0.at", DELETE, "faults.thrusters[0].at"),
        ("sensor_outages.0.end", DELETE, "faults.sensor_outages[0].end"),
        # names that do not exist on this vehicle / suite
        ("thrusters.0.thruster", "t3", "faults.thrusters[0].thruster"),
        ("thrusters.0.mode", "slow", "faults.thrusters[0].mode"),
        ("sensor_outages.0.sensor", "sonar", "faults.sensor_outages[0].sensor"),
        # impossible values
        ("thrusters.0.at", -1.0, "faults.thrusters[0].at"),
        ("thrusters.0.at", float("inf"), "faults.thrusters[0].at"),
        ("thrusters.0.at", float("nan"), "faults.thrusters[0].at"),
        ("thrusters.0.reported_after", -0.1, "faults.thrusters[0].reported_after"),
        ("thrusters.1.thrust", 40.0, "faults.thrusters[1].thrust"),  # T200 forward limit 36.3 N
        ("thrusters.1.thrust", -30.0, "faults.thrusters[1].thrust"),  # reverse limit -28.4 N
        ("thrusters.0.thrust", 0.0, "faults.thrusters[0].thrust"),  # a dead thruster takes no thrust
        ("thrusters.2.thruster", "T3", "faults.thrusters[2].thruster"),  # two faults on one thruster
        ("sensor_outages.0.start", -5.0, "faults.sensor_outages[0].start"),
        ("sensor_outages.0.end", 40.0, "faults.sensor_outages[0].end"),  # start < end
        ("sensor_outages.0.end", float("inf"), "faults.sensor_outages[0].end"),
        ("sensor_outages.1.start", 99.0, "faults.sensor_outages[1].start"),  # overlaps [40, 100)
    ],
)
def test_bad_faults_name_the_file_and_field(tmp_path: Path, path: str, value, field: str) -> None:
    source = write(tmp_path, _with(path, value))
    with pytest.raises(ConfigError) as err:
        load_scenario(source)
    assert err.value.field == field, err.value
    assert err.value.source == str(source)


def test_faults_must_be_a_mapping_and_an_outage_needs_a_configured_sensor(tmp_path: Path) -> None:
    source = write(tmp_path, {**BASE, "faults": [1, 2]})
    with pytest.raises(ConfigError) as err:
        load_scenario(source)
    assert err.value.field == "faults"
    # the scenario removes the GPS: an outage of it is then a mistake
    data = {**BASE, "sensors": {"gps": None}, "faults": {"sensor_outages": [{"sensor": "gps", "start": 0, "end": 1}]}}
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, data))
    assert err.value.field == "faults.sensor_outages[0].sensor"


@pytest.mark.skipif(not (VEHICLE_DIR / "sdv.yaml").is_file(), reason="no fin-and-propeller vehicle packaged")
def test_fins_propeller_vehicles_take_sensor_outages_but_no_thruster_faults(tmp_path: Path) -> None:
    plain = {"vehicle": "sdv", "duration": 10.0, "seed": 0}
    outage = {**plain, "faults": {"sensor_outages": [{"sensor": "imu", "start": 1.0, "end": 2.0}]}}
    assert load_scenario(write(tmp_path, outage)).faults.outages("imu") == (SensorOutage("imu", 1.0, 2.0),)
    fins = {**plain, "faults": {"thrusters": [{"thruster": "rudder", "mode": "stuck", "at": 1.0}]}}
    with pytest.raises(ConfigError) as err:
        load_scenario(write(tmp_path, fins))
    assert err.value.field == "faults.thrusters[0].thruster"


def test_bringup_tells_the_thruster_node_of_reported_faults_as_name_at_seconds() -> None:
    from auv_control.parameters import failure_reports_parameter, parse_failure_reports

    late = load_scenario("ibubble_thruster_failure_late_report").faults.reports()
    assert failure_reports_parameter(late) == ["T3@36.5"]
    assert parse_failure_reports(["T3@36.5"]) == late
    assert parse_failure_reports(["T1@2", "T3@0.3"]) == [(300_000_000, "T3"), (2_000_000_000, "T1")]
    for bad in ("T3", "@1.0", "T3@x", "T3@-1"):
        with pytest.raises(ValueError, match="failure_reports"):
            parse_failure_reports([bad])

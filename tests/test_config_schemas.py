"""Declarative config: shipped JSON Schemas are current, every packaged file validates against its
schema model, and the four kinds of defect (typo'd key, NaN, out-of-range, wrong type) each give
one line `file: field 'a.b[1].c': problem` for vehicles, missions and scenarios alike."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from conftest import load_script

from auv_bringup.fleet import FLEET_DIR, FleetModel
from auv_common.config import ConfigError, read_mapping
from auv_common.nps_auv2_params import NpsAuv2Model
from auv_common.schema import render_loc
from auv_common.vehicle import VEHICLE_DIR, VehicleModel, load_vehicle
from auv_dynamics.scenario import SCENARIO_DIR, ScenarioModel, load_scenario
from auv_guidance.mission import MISSIONS_DIR, MissionModel, load_mission

pytestmark = pytest.mark.unit
export_schemas = load_script("export_schemas")

REPO = Path(__file__).resolve().parents[1]
SCHEMAS = REPO / "schemas"
MODELINE = re.compile(r"\A# yaml-language-server: \$schema=(\S+)\n")


def _packaged() -> list[tuple[Path, str]]:
    files = []
    for path in sorted(VEHICLE_DIR.glob("*.yaml")):
        kind = "nps_auv2_vehicle" if read_mapping(path)[0].get("model") == "nps_auv2" else "vehicle"
        files.append((path, kind))
    files += [(p, "mission") for p in sorted(MISSIONS_DIR.glob("*.yaml"))]
    files += [(p, "scenario") for p in sorted(SCENARIO_DIR.glob("*.yaml"))]
    files += [(p, "fleet") for p in sorted(FLEET_DIR.glob("*.yaml"))]
    return files


PACKAGED = _packaged()
MODELS = {"vehicle": VehicleModel, "nps_auv2_vehicle": NpsAuv2Model, "mission": MissionModel,
          "scenario": ScenarioModel, "fleet": FleetModel}


def test_shipped_schemas_equal_a_fresh_export() -> None:
    fresh = export_schemas.schemas()
    assert sorted(fresh) == sorted(p.name for p in SCHEMAS.glob("*.schema.json"))
    for name, text in fresh.items():
        assert (SCHEMAS / name).read_text(encoding="utf-8") == text, f"{name} is stale: run scripts/export_schemas.py"
    assert export_schemas.main(["--check"]) == 0


@pytest.mark.parametrize(("path", "kind"), PACKAGED, ids=[p.name for p, _ in PACKAGED])
def test_every_packaged_file_names_its_schema_and_validates(path: Path, kind: str) -> None:
    match = MODELINE.match(path.read_text(encoding="utf-8"))
    assert match, f"{path.name}: first line must be the yaml-language-server $schema comment"
    assert (path.parent / match.group(1)).resolve() == SCHEMAS / f"{kind}.schema.json"
    data, _ = read_mapping(path)
    MODELS[kind].model_validate(data, context={"base": path.parent})  # the schema the file claims


def _objects(node):
    if isinstance(node, dict):
        if node.get("type") == "object" and "properties" in node:
            yield node
        for value in node.values():
            yield from _objects(value)
    elif isinstance(node, list):
        for value in node:
            yield from _objects(value)


@pytest.mark.parametrize("name", sorted(export_schemas.MODELS))
def test_schemas_are_closed_and_carry_the_ranges(name: str) -> None:
    schema = json.loads((SCHEMAS / f"{name}.schema.json").read_text(encoding="utf-8"))
    assert schema["$schema"].endswith("2020-12/schema")
    objects = list(_objects(schema))
    assert objects and all(o.get("additionalProperties") is False for o in objects)  # unknown keys refused
    if name == "vehicle":
        mass = schema["$defs"]["RigidBodyModel"]["properties"]["mass"]
        assert (mass["minimum"], mass["maximum"]) == (1e-3, 1e6)  # 1 g: the physical minimum
        assert schema["properties"]["thrusters"]["maxItems"] == 64
    if name == "mission":
        speed = schema["$defs"]["WaypointModel"]["properties"]["speed"]
        assert (speed["exclusiveMinimum"], speed["maximum"]) == (0.0, 2.0)
        assert schema["properties"]["waypoints"]["minItems"] == 1
    if name == "scenario":
        depth = schema["$defs"]["InitialStateModel"]["properties"]["depth"]
        assert (depth["minimum"], depth["maximum"]) == (0.0, 11_000.0)
        assert schema["$defs"]["SensorOutageModel"]["properties"]["sensor"]["enum"] == [
            "imu", "dvl", "dvl_water", "pressure", "usbl", "gps"]
    if name == "nps_auv2_vehicle":
        assert schema["$defs"]["XCoefficients"]["properties"]["Xudot"]["maximum"] == 0.0  # positive added mass


def test_loc_renders_as_dotted_path_with_indices() -> None:
    assert render_loc(("a", "b", 1, "c")) == "a.b[1].c"
    assert render_loc(("thrusters", 0, 2)) == "thrusters[0][2]"
    assert render_loc(()) == "<root>"


def _edit(source: Path, tmp_path: Path, old: str, new: str) -> Path:
    text = source.read_text(encoding="utf-8")
    assert text.count(old) >= 1, old
    path = tmp_path / f"edited_{source.name}"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


IBUBBLE, SDV = VEHICLE_DIR / "ibubble.yaml", VEHICLE_DIR / "sdv.yaml"
SURVEY, CURRENT = MISSIONS_DIR / "default_survey.yaml", SCENARIO_DIR / "ibubble_current.yaml"

# (loader, file, old, new, field, gist of the problem)
DEFECTS = [
    (load_vehicle, IBUBBLE, "quadratic_damping:", "quadratic_dampng:", "hydrodynamics.quadratic_dampng", "unknown"),
    (load_vehicle, IBUBBLE, "mass: 24.0", "mass: .nan", "rigid_body.mass", "finite"),
    (load_vehicle, IBUBBLE, "mass: 24.0", "mass: 2.0e+6", "rigid_body.mass", "<= 1e+06"),
    (load_vehicle, IBUBBLE, "mass: 24.0", "mass: '24.0'", "rigid_body.mass", "must be a number"),
    (load_vehicle, SDV, "    Xvv:", "    Xvvv:", "hydrodynamics.X.Xvvv", "unknown"),
    (load_vehicle, SDV, "length: 17.4", "length: .inf", "body.length", "finite"),
    (load_vehicle, SDV, "rudder: {limit: 0.4}", "rudder: {limit: -0.4}", "actuators.rudder.limit", "> 0"),
    (load_vehicle, SDV, "Nr: -1.6e-2", "Nr: true", "hydrodynamics.N.Nr", "must be a number"),
    (load_mission, SURVEY, "acceptance_radius:", "acceptance_raduis:", "acceptance_raduis", "unknown"),
    (load_mission, SURVEY, "lookahead: ", "lookahead: .nan #", "lookahead", "finite"),
    (load_mission, SURVEY, "speed: 0.5", "speed: 5.0", "waypoints[0].speed", "<= 2"),
    (load_mission, SURVEY, "speed: 0.5", "speed: fast", "waypoints[0].speed", "must be a number"),
    (load_scenario, CURRENT, "    dt: 0.1", "    dt: 0.1\n    dtt: 0.1", "environment.current.dtt", "unknown"),
    (load_scenario, CURRENT, "time_constant: 120.0", "time_constant: .nan", "environment.current.speed.time_constant",
     "finite"),
    (load_scenario, CURRENT, "mean: 90.0", "mean: 9000.0", "environment.current.direction.mean", "<= 3600"),
    (load_scenario, CURRENT, "seed: 1", "seed: '1'", "seed", "must be an integer"),
]


@pytest.mark.parametrize(("loader", "source", "old", "new", "field", "gist"), DEFECTS,
                         ids=[f"{d[1].stem}-{d[4]}-{d[5]}" for d in DEFECTS])
def test_each_defect_is_one_line_naming_file_and_field(
    tmp_path: Path, loader, source: Path, old: str, new: str, field: str, gist: str
) -> None:
    path = _edit(source, tmp_path, old, new)
    with pytest.raises(ConfigError) as err:
        loader(path)
    message = str(err.value)
    assert "\n" not in message
    assert err.value.field == field, message
    assert message.startswith(f"{path}: field '{field}': "), message
    assert gist in err.value.problem, message
    assert err.value.__cause__ is None and err.value.__suppress_context__  # no pydantic chain in a traceback


def test_a_scenario_fault_deep_in_a_list_is_located(tmp_path: Path) -> None:
    data = yaml.safe_load((SCENARIO_DIR / "ibubble_thruster_failure.yaml").read_text())
    data["faults"]["thrusters"][0]["at"] = "soon"
    path = tmp_path / "fault.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"fault\.yaml: field 'faults\.thrusters\[0\]\.at': must be a number"):
        load_scenario(path)

"""Several vehicles in one graph: the fleet file (strict), per-vehicle seeds, and the ibubble_jhurov
fleet flown through the whole graph twice (one simulator, one /clock, one bag; identical bags)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from conftest import bringup_refusal
from rosbags.rosbag2 import Reader

from auv_bringup.fleet import fleet_file, load_fleet, vehicle_seed
from auv_bringup.graph import GraphRun, RunOptions
from auv_bringup.run_report import bag_namespaces
from auv_common.config import ConfigError

pytestmark = pytest.mark.graph

SIM_TIME = 160.0
FLEET = "ibubble_jhurov"


def _write(tmp: Path, text: str) -> Path:
    path = tmp / "fleet.yaml"
    path.write_text(text)
    return path


def test_packaged_fleet_loads_with_two_vehicles():
    fleet = load_fleet(FLEET)
    assert fleet.namespaces == ("auv1", "auv2")
    assert fleet.vehicles[0].scenario == "default"
    assert (fleet.vehicles[1].vehicle, fleet.vehicles[1].mission) == ("jhurov", "jhurov_square")
    assert fleet.vehicles[1].initial_pose[:3] == (-20.0, 0.0, 0.0)
    assert fleet_file(FLEET).parent.name == "fleets"


@pytest.mark.parametrize(("text", "field", "problem"), [
    ("vehicles:\n  - {namespace: auv1, scenario: default, colour: red}\n", "vehicles[0].colour", "unknown field"),
    ("vehicle:\n  - {namespace: auv1, scenario: default}\n", "vehicle", "unknown field"),
    ("vehicles:\n  - {namespace: auv1, scenario: default}\n  - {namespace: /auv1/, scenario: default}\n",
     "vehicles[1].namespace", "already used"),
    ("vehicles:\n  - {namespace: 1auv, scenario: default}\n", "vehicles[0].namespace", "not a valid ROS namespace"),
    ("vehicles:\n  - {namespace: a__b, scenario: default}\n", "vehicles[0].namespace", "not a valid ROS namespace"),
    ("vehicles:\n  - {namespace: auv1, vehicle: jhurov}\n", "vehicles[0].mission", "is missing"),
    ("vehicles:\n  - {scenario: default}\n", "vehicles[0].namespace", "is missing"),
    ("vehicles: []\n", "vehicles", "1 to"),
    ("vehicles:\n  - {namespace: auv1, scenario: default, initial_pose: [0, 0, -1, 0]}\n",
     "vehicles[0].initial_pose", "depth"),
    ("vehicles:\n  - {namespace: auv1, scenario: default, initial_pose: [0, 0, 1]}\n",
     "vehicles[0].initial_pose", ""),
])
def test_malformed_fleet_is_refused_naming_file_and_field(tmp_path, text, field, problem):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_fleet(path)
    assert err.value.source == str(path)
    assert err.value.field == field
    assert problem in err.value.problem


def test_vehicle_seeds_are_deterministic_and_distinct_per_namespace():
    assert vehicle_seed(1, "auv1") == vehicle_seed(1, "/auv1/")
    seeds = {vehicle_seed(s, ns) for s in (1, 2) for ns in ("auv1", "auv2", "auv")}
    assert len(seeds) == 6
    assert all(0 <= s < 2**32 for s in seeds)


@pytest.mark.parametrize(("text", "args", "names"), [
    ("vehicles:\n  - {namespace: auv1, scenario: default}\n  - {namespace: auv1, scenario: default}\n", (),
     ("fleet.yaml", "vehicles[1].namespace", "already used")),
    ("vehicles:\n  - {namespace: auv1, scenario: default, speed: 2}\n", (), ("fleet.yaml", "vehicles[0].speed")),
    ("vehicles:\n  - {namespace: auv1, vehicle: no_such_vehicle, mission: default_survey}\n", (),
     ("no_such_vehicle",)),
    ("vehicles:\n  - {namespace: auv1, scenario: default}\n", ("--vehicle", "jhurov"), ("--vehicle", "--fleet")),
])
def test_bringup_refuses_a_malformed_fleet_before_any_node_starts(tmp_path, text, args, names):
    # in-process (bringup's parser and GraphRun's checks; one line, nothing written under runs/)
    line = bringup_refusal(tmp_path / "runs", "--name", "bad", "--fleet", str(_write(tmp_path, text)), *args)
    for name in names:
        assert name in line, line


@pytest.fixture(scope="module")
def fleet_runs(tmp_path_factory) -> dict[str, dict]:
    tmp = tmp_path_factory.mktemp("fleet_runs")
    options = RunOptions(fleet=FLEET, name="a", sim_time=SIM_TIME, seed=1, runs_dir=tmp, progress=False,
                         engine="batch")
    return {"a": GraphRun(options).execute()}


def _topic_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(bag) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def test_both_vehicles_complete_with_the_published_accuracy(fleet_runs):
    s = fleet_runs["a"]
    assert s["error"] is None, s["error"]
    assert s["ok"] is True and s["mission_status"] == "completed"
    assert not s["crashed_nodes"]
    assert set(s["vehicles"]) == {"auv1", "auv2"}
    assert s["vehicles"]["auv1"]["vehicle"] == "ibubble" and s["vehicles"]["auv2"]["vehicle"] == "jhurov"
    for ns, v in s["vehicles"].items():
        assert v["mission_status"] == "completed", ns
        assert v["mission_completed_at"] < SIM_TIME, ns
        assert v["sim_time"] == pytest.approx(SIM_TIME), ns
        assert v["cross_track_rms_straight"] <= 0.3, ns
        assert v["estimator_horizontal_rms"] <= 0.5, ns
    # one simulator node outside the namespaces, four nodes per vehicle in its namespace
    assert set(s["exit_codes"]) == {"simulator"} | {f"{ns}/{n}" for ns in ("auv1", "auv2")
                                                     for n in ("thrusters", "estimator", "planner", "controller")}


def test_one_bag_holds_both_namespaces_and_one_clock(fleet_runs):
    s = fleet_runs["a"]
    bag = Path(s["bag"])
    assert bag_namespaces(bag) == ["auv1", "auv2"]
    counts = s["message_counts"]
    for ns in ("auv1", "auv2"):
        for topic in ("imu/data", "ground_truth/odometry", "sim/step", "odometry/filtered", "guidance/reference",
                      "control/wrench", "actuators/state"):
            assert counts.get(f"/{ns}/{topic}", 0) > 0, f"/{ns}/{topic}"
        assert counts[f"/{ns}/actuators/state"] == 1601
    assert not any(t.startswith("/auv/") for t in counts)
    # one /clock per step for the whole fleet, each stamp once
    clock = _topic_messages(bag)["/clock"]
    assert len(clock) == 1601 == len({t for t, _ in clock})
    params = yaml.safe_load((Path(s["config"]).parent / "params.yaml").read_text())
    assert params["/simulator"]["ros__parameters"]["vehicles"] == ["auv1", "auv2"]
    assert "/auv2/controller" in params and "/auv1/planner" in params


# Same fleet, same seed, same bag: tests/test_batch_engine.py[fleet] flies it twice (the five-process graph
# and the batch engine) and compares the bags byte for byte, which a second batch run here only repeated.


def test_a_single_vehicle_is_a_fleet_of_one_on_the_same_code_path(tmp_path):
    """One run description per vehicle either way: a single run's only member is itself, and both graphs
    start the one simulator module; only where it lives differs (the vehicle's own node, or /simulator)."""
    single = GraphRun(RunOptions(name="one", runs_dir=tmp_path, progress=False, engine="batch"))
    fleet = GraphRun(RunOptions(name="two", runs_dir=tmp_path, progress=False, engine="batch", fleet=FLEET))
    assert single.members == {"auv": single} and single.namespaces() == ["auv"]
    assert list(fleet.members) == ["auv1", "auv2"] and fleet.namespaces() == ["auv1", "auv2"]
    modules = {run: {module for label, module, _ns in run.processes() if label == "simulator"}
               for run in (single, fleet)}
    assert modules[single] == modules[fleet] == {"auv_dynamics.simulator_node"}
    assert [ns for label, _m, ns in single.processes()] == ["/auv"] * 5
    assert [ns for label, _m, ns in fleet.processes()] == ["/"] + ["/auv1"] * 4 + ["/auv2"] * 4
    # the same parameter builder: the simulator's clock and length, each vehicle's four nodes by full name
    p1, p2 = single.parameters(), fleet.parameters()
    assert sorted(p1) == ["/auv/controller", "/auv/estimator", "/auv/planner", "/auv/simulator", "/auv/thrusters"]
    assert sorted(p2) == sorted(["/simulator"] + [f"/{ns}/{n}" for ns in ("auv1", "auv2")
                                                  for n in ("thrusters", "estimator", "planner", "controller")])
    own, shared = p1["/auv/simulator"]["ros__parameters"], p2["/simulator"]["ros__parameters"]
    assert "vehicles" not in own and own["scenario"].endswith("config/scenario.yaml")  # its own vehicle
    assert shared["vehicles"] == ["auv1", "auv2"] and len(shared["scenarios"]) == 2
    for key in ("seed", "control_rate", "physics_rate", "duration", "paused"):
        assert own[key] == shared[key], key
    assert p1["/auv/controller"]["ros__parameters"].keys() == p2["/auv1/controller"]["ros__parameters"].keys()
    # expected subscribers: a fleet's are the union of its members', each member's as a single run has them
    entries = set(p2["/auv1/planner"]["ros__parameters"]["lockstep.expected_subscribers"])
    assert entries == {e for m in fleet.members.values() for e in m.expected_subscribers()}
    assert p1["/auv/planner"]["ros__parameters"]["lockstep.expected_subscribers"] == single.expected_subscribers()

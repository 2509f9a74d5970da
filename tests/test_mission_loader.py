"""Mission files: the shipped missions load, and every malformed input names file and field."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from auv_common.config import ConfigError
from auv_guidance.mission import MISSIONS_DIR, Mission, load_mission, mission_file

pytestmark = pytest.mark.unit

GOOD = """\
name: test_mission
frame: map
acceptance_radius: 1.0
lookahead: 3.0
switching: predicted_cross_track
waypoints:
  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.5}
  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}
  - {x: 10.0, y: 10.0, depth: 2.5, speed: 0.5}
"""


def write(tmp_path: Path, text: str, name: str = "mission_under_test.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def replace_line(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_good_file_maps_enu_to_ned(tmp_path: Path) -> None:
    mission = load_mission(write(tmp_path, GOOD))
    assert isinstance(mission, Mission)
    assert mission.name == "test_mission"
    assert mission.switching == "predicted_cross_track"
    assert mission.end_action == "hold"
    third = mission.waypoints[2]
    # map/ENU x = east, y = north -> NED north = y, east = x; depth stays positive down
    assert (third.north, third.east, third.depth, third.speed) == (10.0, 10.0, 2.5, 0.5)
    second = mission.waypoints[1]
    np.testing.assert_allclose(second.position_ned, [10.0, 0.0, 2.0])


def test_optional_fields_take_documented_defaults(tmp_path: Path) -> None:
    text = GOOD.replace("switching: predicted_cross_track\n", "").replace("name: test_mission\n", "")
    mission = load_mission(write(tmp_path, text, "unnamed.yaml"))
    assert mission.name == "unnamed"  # the file stem
    assert mission.switching == "acceptance"
    assert mission.depth_acceptance > 0.0


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, depth: -1.0, speed: 0.5}",
         "waypoints[1].depth"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, depth: 2.0}", "waypoints[1].speed"),
        ("  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.5}", "  - {x: east, y: 0.0, depth: 2.0, speed: 0.5}",
         "waypoints[0].x"),
        ("  - {x: 10.0, y: 10.0, depth: 2.5, speed: 0.5}", "  - {x: 10.0, y: 10.0, depth: .nan, speed: 0.5}",
         "waypoints[2].depth"),
        ("  - {x: 10.0, y: 10.0, depth: 2.5, speed: 0.5}", "  - {x: 10.0, y: .inf, depth: 2.5, speed: 0.5}",
         "waypoints[2].y"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.0}",
         "waypoints[1].speed"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, depth: 2.0, speed: 3.0}",
         "waypoints[1].speed"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, depth: 2.0, speed: true}",
         "waypoints[1].speed"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - {x: 0.0, y: 10.0, z: 2.0, speed: 0.5}",
         "waypoints[1].z"),
        ("  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}", "  - [0.0, 10.0, 2.0, 0.5]", "waypoints[1]"),
        ("acceptance_radius: 1.0", "acceptance_radius: 0.0", "acceptance_radius"),
        ("acceptance_radius: 1.0", "acceptance_radius: -2", "acceptance_radius"),
        ("lookahead: 3.0", "lookahead: 0", "lookahead"),
        ("lookahead: 3.0", "lookahead: far", "lookahead"),
        ("switching: predicted_cross_track", "switching: nearest", "switching"),
        ("switching: predicted_cross_track", "switching: target_distance", "target_distance"),
        ("frame: map", "frame: odom", "frame"),
        ("acceptance_radius: 1.0", "acceptance_raduis: 1.0", "acceptance_raduis"),
    ],
)
def test_bad_field_is_named(tmp_path: Path, old: str, new: str, field: str) -> None:
    path = write(tmp_path, replace_line(GOOD, old, new))
    with pytest.raises(ConfigError) as info:
        load_mission(path)
    message = str(info.value)
    assert "mission_under_test.yaml" in message
    assert f"'{field}'" in message
    assert info.value.field == field


def test_missing_required_field_is_named(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace("lookahead: 3.0\n", ""))
    with pytest.raises(ConfigError, match=r"mission_under_test\.yaml: field 'lookahead': is missing"):
        load_mission(path)


def test_no_waypoints_rejected(tmp_path: Path) -> None:
    text = GOOD.split("waypoints:")[0] + "waypoints: []\n"
    with pytest.raises(ConfigError) as info:
        load_mission(write(tmp_path, text))
    assert info.value.field == "waypoints"
    assert "mission_under_test.yaml" in str(info.value)


def test_duplicate_consecutive_waypoint_names_the_second(tmp_path: Path) -> None:
    text = GOOD + "  - {x: 10.0, y: 10.0, depth: 2.5000000001, speed: 0.3}\n"
    with pytest.raises(ConfigError) as info:
        load_mission(write(tmp_path, text))
    assert info.value.field == "waypoints[3]"
    assert "waypoints[2]" in info.value.problem


def test_revisiting_a_non_consecutive_waypoint_is_allowed(tmp_path: Path) -> None:
    text = GOOD + "  - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}\n"
    assert len(load_mission(write(tmp_path, text)).waypoints) == 4


def test_same_place_different_depth_is_not_a_duplicate(tmp_path: Path) -> None:
    text = GOOD + "  - {x: 10.0, y: 10.0, depth: 3.0, speed: 0.5}\n"
    assert load_mission(write(tmp_path, text)).waypoints[-1].depth == 3.0


def test_unreadable_and_non_mapping_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="absent.yaml"):
        load_mission(tmp_path / "absent.yaml")
    with pytest.raises(ConfigError, match="list.yaml"):
        load_mission(write(tmp_path, "- 1\n- 2\n", "list.yaml"))


def test_mission_file_resolves_bare_names_and_passes_paths() -> None:
    path = mission_file("default_survey")
    assert path == MISSIONS_DIR / "default_survey.yaml"
    assert path.is_file()
    package_dir = Path(__file__).resolve().parents[1] / "ros_ws/src/auv_guidance"
    assert package_dir / "config" / "missions" == MISSIONS_DIR
    assert mission_file("/tmp/elsewhere.yaml") == Path("/tmp/elsewhere.yaml")
    assert mission_file("relative/m.yaml") == Path("relative/m.yaml")
    with pytest.raises(ConfigError, match="default_survey"):  # lists what exists
        mission_file("no_such_mission")


@pytest.mark.parametrize("name", ["default_survey", "square_small"])
def test_shipped_missions_load(name: str) -> None:
    mission = load_mission(mission_file(name))
    assert mission.name == name
    assert all(math.isfinite(w.depth) and w.depth >= 0.0 for w in mission.waypoints)


def test_station_waypoint_holds_a_heading_given_in_map_enu(tmp_path: Path) -> None:
    """yaw is map ENU (REP-103): π/2 − 1 rad from east is NED 1 rad from north, the core's convention."""
    text = replace_line(GOOD, "{x: 10.0, y: 10.0, depth: 2.5, speed: 0.5}",
                        "{x: 10.0, y: 10.0, depth: 2.5, speed: 0.5, station: true, yaw: 0.5707963267948966}")
    last = load_mission(write(tmp_path, text)).waypoints[-1]
    assert last.station and last.yaw == pytest.approx(1.0, abs=1e-12)
    assert not load_mission(write(tmp_path, GOOD)).waypoints[-1].station


def test_heading_without_station_is_refused_naming_the_field(tmp_path: Path) -> None:
    text = replace_line(GOOD, "{x: 10.0, y: 10.0, depth: 2.5, speed: 0.5}",
                        "{x: 10.0, y: 10.0, depth: 2.5, speed: 0.5, yaw: 1.0}")
    with pytest.raises(ConfigError, match=r"mission_under_test\.yaml: field 'waypoints\[2\]\.yaw'.*station: true"):
        load_mission(write(tmp_path, text))

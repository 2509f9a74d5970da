"""Mission-control inputs, pure: command schedules, scenario commands, replacement paths and the new schema fields."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from auv_bringup.graph import scenario_command_schedule
from auv_common.config import ConfigError
from auv_dynamics.scenario import load_scenario
from auv_guidance.mission import load_mission, mission_file, replacement_mission
from auv_guidance.parameters import command_schedule_parameter, parse_command_schedule

pytestmark = pytest.mark.unit

S = 1_000_000_000


def test_command_schedule_round_trip_and_order() -> None:
    parsed = parse_command_schedule(["resume@60", "pause@40.5", "abort@1e2"])
    assert parsed == [(40_500_000_000, "pause"), (60 * S, "resume"), (100 * S, "abort")]
    assert parse_command_schedule(command_schedule_parameter(parsed)) == parsed


@pytest.mark.parametrize("entry", ["stop@40", "pause", "pause@x", "pause@-1", "@40"])
def test_bad_schedule_entry_is_named(entry: str) -> None:
    with pytest.raises(ValueError, match="parameter 'command_schedule': entry") as info:
        parse_command_schedule([entry])
    assert repr(entry) in str(info.value)


def test_scenario_commands_become_the_planner_schedule() -> None:
    s = load_scenario("ibubble_pause_resume")
    assert s.commands == ((40 * S, "pause"), (60 * S, "resume"))
    assert scenario_command_schedule(s) == ["pause@40", "resume@60"]
    assert scenario_command_schedule(load_scenario("default")) == []


def test_scenario_command_is_checked(tmp_path: Path) -> None:
    text = (Path(load_scenario("default").source).read_text() + "commands:\n  - {command: stop, at: 4.0}\n")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.field == "commands[0].command"


def test_replacement_is_validated_like_a_file_and_keeps_the_rest() -> None:
    base = load_mission(mission_file("default_survey"))
    new = replacement_mission(base, [(0.0, 5.0, -2.0), (-5.0, 5.0, -2.5)], 0.4)
    assert [(w.north, w.east, w.depth, w.speed) for w in new.waypoints] == [(5.0, 0.0, 2.0, 0.4), (5.0, -5.0, 2.5, 0.4)]
    assert new.supervision == base.supervision and new.switching == base.switching
    cases = [
        ([(0.0, 5.0, -2.0), (5.0, 5.0, 1.5)], "waypoints[1].depth"),  # above the surface
        ([(0.0, 5.0, -2.0), (math.nan, 5.0, -2.0)], "waypoints[1].x"),
        ([(0.0, 5.0, -2.0), (0.0, 5.0, -2.0)], "waypoints[1]"),  # a repeated way-point
        ([], "waypoints"),
    ]
    for points, field in cases:
        with pytest.raises(ConfigError) as info:
            replacement_mission(base, points, 0.4)
        assert info.value.field == field and "mission/replace" in str(info.value)
    with pytest.raises(ConfigError) as info:
        replacement_mission(base, [(0.0, 5.0, -2.0)], 3.0)  # faster than any hovering AUV plans
    assert info.value.field == "waypoints[0].speed"


def _mission(tmp_path: Path, extra: str) -> Path:
    text = textwrap.dedent("""\
        acceptance_radius: 1.0
        lookahead: 3.0
        waypoints:
          - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.5}
          - {x: 0.0, y: 10.0, depth: 2.0, speed: 0.5}
        """) + textwrap.dedent(extra)
    path = tmp_path / "m.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(("extra", "field"), [
    ("guidance: {law: pid}\n", "guidance.law"),
    ("guidance: {max_compensation_deg: 95}\n", "guidance.max_compensation_deg"),
    ("switching: slip_radius\nslip_radius: 0.5\n", "slip_radius"),
    ("supervision: {depth: {action: warn}}\n", "supervision.depth.max_depth"),
    ("supervision: {depth: {min_depth: 3.0, max_depth: 2.0}}\n", "supervision.depth.max_depth"),
    ("supervision: {cross_track: {limit: 2.0, action: dive}}\n", "supervision.cross_track.action"),
    ("supervision: {estimator: {sensor_timeout: 5.0}}\n", "supervision.estimator.sensors"),
    ("supervision: {progress: {min_progress: 0.5}}\n", "supervision.progress.time"),
    ("supervision: {leak: {time: 1.0}}\n", "supervision.leak"),
])
def test_bad_guidance_and_supervision_fields_are_named(tmp_path: Path, extra: str, field: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_mission(_mission(tmp_path, extra))
    assert info.value.field == field, str(info.value)


def test_guidance_section_in_degrees_becomes_radians(tmp_path: Path) -> None:
    m = load_mission(_mission(tmp_path, "guidance: {law: alos, max_compensation_deg: 30, max_pitch_deg: 20}\n"))
    assert m.guidance.law == "alos"
    assert m.guidance.max_compensation == pytest.approx(math.radians(30))
    assert m.guidance.max_pitch == pytest.approx(math.radians(20))
    assert load_mission(_mission(tmp_path, "")).guidance.law == "los"


@pytest.mark.parametrize(("state", "name", "why"), [
    ("active", "resume", "not paused"),
    ("paused", "pause", "nothing to pause"),
    ("holding", "pause", "nothing to pause"),
    ("completed", "pause", "mission completed"),
    ("completed", "resume", "mission completed"),
    ("surfacing", "abort", "cannot be undone or repeated"),
    ("aborted", "resume", "cannot be undone"),
    ("aborted", "pause", "cannot be undone"),
    ("active", "land", "unknown command"),
])
def test_live_command_refused_with_the_reason(state: str, name: str, why: str) -> None:
    from auv_guidance.executive import command_refusal

    assert why in command_refusal(state, name)


@pytest.mark.parametrize(("state", "name"), [("active", "pause"), ("paused", "resume"), ("holding", "resume"),
                                             ("active", "abort"), ("paused", "abort"), ("completed", "abort")])
def test_live_command_accepted(state: str, name: str) -> None:
    from auv_guidance.executive import command_refusal, state_after

    assert command_refusal(state, name) == ""
    assert command_refusal(state_after(state, name), name) != ""  # the same command twice: the second refused

"""The wire conventions (auv_common/wire.py, docs/wire.md), message by message, without a graph.

* the active leg: a two-pose Path in map ENU whose course, decoded by the controller, is the planner's
  Leg.course bit for bit; no pose = no leg; any other count is refused;
* the executive hands the planner the leg whose course the reference carries, on every step of
  flights with pauses, skips and completions;
* the figures travel as numbers in FIGURES order (NaN = unknown), and a message of another layout is
  refused naming the wire version;
* estimator health counters; every topic name of auv_common.topics has its type in wire.TOPICS;
  the shipped Foxglove layout plots the figures by their index in FIGURES.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_mission_supervision import fly, supervised

from auv_common import topics, wire
from auv_common.nav_types import Reference
from auv_common.ros.conversions import (
    figures_from_msg,
    figures_to_msg,
    leg_from_path,
    leg_problem,
    leg_to_path,
    odometry_to_reference,
    reference_to_odometry,
)
from auv_common.rotations import rotation_matrix
from auv_guidance.mission import Waypoint
from auv_guidance.supervision import MonitorConfig
from auv_guidance.track import Leg

pytestmark = pytest.mark.unit

LAYOUT = Path(__file__).resolve().parents[1] / "ros_ws/src/auv_common/config/foxglove/auv_layout.json"


def _random_legs(n: int = 300) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(23)
    legs = [(rng.uniform(-500, 500, 3) * [1, 1, 0.1] + [0, 0, 50], rng.uniform(-500, 500, 3) * [1, 1, 0.1] + [0, 0, 50])
            for _ in range(n)]
    legs.append((np.array([3.0, 4.0, 1.0]), np.array([3.0, 4.0, 9.0])))  # vertical: no horizontal course
    legs.append((np.array([0.0, 0.0, 0.0]), np.array([-10.0, 0.0, 0.0])))  # due south: course pi
    return legs


def test_the_leg_round_trips_exactly_and_its_course_is_the_planners_bit_for_bit() -> None:
    for start, end in _random_legs():
        path = leg_to_path((start, end), 1_234_500_000_000, "map")
        assert path.header.frame_id == "map"
        assert (path.header.stamp.sec, path.header.stamp.nanosec) == (1234, 500_000_000)
        assert [p.pose.position.z for p in path.poses] == [-start[2], -end[2]]  # ENU: z up = -depth
        back_start, back_end = leg_from_path(path)
        assert np.array_equal(back_start, start) and np.array_equal(back_end, end)
        ref = odometry_to_reference(reference_to_odometry(Reference(position_ned=start, yaw=0.3), 7), path)
        assert ref.course == Leg(start, end).course  # exact: the controller steers on the planner's course


def test_the_legs_poses_point_along_the_leg_in_enu() -> None:
    for start, end in _random_legs()[:50]:
        path = leg_to_path((start, end), 0)
        q = path.poses[0].pose.orientation
        x_axis = rotation_matrix(np.array([q.w, q.x, q.y, q.z])) @ np.array([1.0, 0.0, 0.0])
        east, north = end[1] - start[1], end[0] - start[0]
        np.testing.assert_allclose(x_axis[:2], np.array([east, north]) / math.hypot(east, north), atol=1e-12)
        assert path.poses[1].pose.orientation == path.poses[0].pose.orientation


def test_no_pose_is_no_leg_and_any_other_count_is_refused() -> None:
    empty = leg_to_path(None, 0)
    assert empty.poses == [] and leg_from_path(empty) is None and leg_problem(empty) == ""
    three = leg_to_path((np.zeros(3), np.ones(3)), 0)
    three.poses.append(three.poses[0])
    one = leg_to_path((np.zeros(3), np.ones(3)), 0)
    one.poses.pop()
    for bad in (three, one):
        assert "2 poses (start, end) or none" in leg_problem(bad)
        with pytest.raises(ValueError, match="2 poses"):
            leg_from_path(bad)


def _check_legs(outputs: list) -> int:
    """Every output's leg goes with its reference's course, and the reference lies on that leg's line."""
    with_leg = 0
    for out in outputs:
        assert (out.leg is None) == (out.reference.course is None)
        if out.leg is not None:
            with_leg += 1
            leg = Leg(*out.leg)
            assert wire.leg_course(*out.leg) == out.reference.course == leg.course
            assert abs(leg.cross_track(out.reference.position_ned)) < 1e-9
    return with_leg


def test_the_executive_hands_over_the_leg_its_reference_follows() -> None:
    survey = fly(supervised(), t_max=400.0, commands={40.0: "pause", 60.0: "resume"})
    assert survey.states[-1] == "completed" and "paused" in survey.states
    with_leg = _check_legs(survey.outputs)
    legs = {tuple(np.round(np.concatenate(o.leg), 6)) for o in survey.outputs if o.leg is not None}
    assert with_leg > 500 and len(legs) >= 4  # the survey's horizontal legs, each in turn
    paused = [o for o, s in zip(survey.outputs, survey.states, strict=True) if s == "paused"]
    assert paused and all(o.leg is None for o in paused)
    # a monitor skips a way-point: the step of the skip still carries the leg that was followed
    points = (Waypoint(0, 0, 0, 0.5), Waypoint(30, 0, 0, 0.5), Waypoint(30, -30, 0, 0.5))
    m = dataclasses.replace(supervised(progress=MonitorConfig(min_progress=0.5, time=20.0, action="skip",
                                                               level="WARN")), waypoints=points)
    skipped = fly(m, current_ned=(-0.6, 0.0), t_max=120.0)
    assert skipped.executive.guidance.switch_log[1].reason == "skipped"
    assert _check_legs(skipped.outputs) > 0


def test_figures_travel_as_numbers_in_their_documented_order() -> None:
    msg = figures_to_msg({"cross_track": -1.25, "along_track_to_go": 12.5, "distance_to_waypoint": 13.0,
                          "position_std": None}, 2_000_000_000)
    assert list(msg.name) == list(wire.FIGURES) == ["cross_track", "along_track_to_go", "distance_to_waypoint",
                                                     "position_std"]
    assert list(msg.position)[:3] == [-1.25, 12.5, 13.0] and math.isnan(msg.position[3])
    assert msg.header.stamp.sec == 2 and len(msg.velocity) == 0 and len(msg.effort) == 0
    back = figures_from_msg(msg)
    assert back["cross_track"] == -1.25 and math.isnan(back["position_std"])
    assert set(wire.FIGURE_MEANINGS) == set(wire.FIGURES)
    msg.name = ["cross_track", "along_track_to_go"]
    with pytest.raises(ValueError, match=f"wire version {wire.WIRE_VERSION}"):
        figures_from_msg(msg)


def test_health_counters_are_the_accepted_keys_only() -> None:
    values = {"dvl_accepted": "42", "usbl_accepted": "7", "dvl_rejected": "3", "imu_accepted": "n/a",
              "rejected./auv/imu/data": "1"}
    assert wire.health_counts(values) == {"dvl": 42, "usbl": 7}


def test_every_topic_name_has_its_message_type_in_wire() -> None:
    names = {v for k, v in vars(topics).items() if k.isupper() and isinstance(v, str) and not k.startswith("DEFAULT")
             and not v.startswith("~")}
    assert names <= set(wire.TOPICS), sorted(names - set(wire.TOPICS))
    families = {"nav_msgs", "sensor_msgs", "geometry_msgs", "std_msgs", "diagnostic_msgs", "rosgraph_msgs"}
    assert all(entry.type.split("/")[0] in families and "/msg/" in entry.type for entry in wire.TOPICS.values())
    assert wire.TOPICS[topics.LEG].type == "nav_msgs/msg/Path" and wire.TOPICS[topics.LEG].readers == ("controller",)
    assert wire.TOPICS[topics.ESTIMATOR_HEALTH].readers == ("planner",)


def test_the_shipped_foxglove_layout_plots_the_figures_by_their_index() -> None:
    panels = json.loads(LAYOUT.read_text())["configById"]
    paths = [p for key, c in panels.items() if key.startswith("Plot!") for p in c["paths"]]
    assert not [p["value"] for p in paths if "values[:]" in p["value"]]  # no KeyValue string is plotted
    prefix = f"/auv/{topics.MISSION_FIGURES}.position["
    plotted = {int(p["value"][len(prefix):-1]): p for p in paths if p["value"].startswith(prefix)}
    assert sorted(plotted) == list(range(len(wire.FIGURES)))  # every figure is plotted
    keyword = {"cross_track": "cross-track", "along_track_to_go": "along-track", "distance_to_waypoint": "distance",
               "position_std": "sigma"}
    for index, path in plotted.items():
        assert keyword[wire.FIGURES[index]] in path["label"], (index, path["label"])
        assert path["timestampMethod"] == "headerStamp"

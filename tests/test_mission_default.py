"""The shipped default mission is the small survey docs/vehicles-scenarios.md describes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_guidance.mission import load_mission, mission_file
from auv_guidance.track import Leg
from auv_guidance.tracker import WaypointTracker

pytestmark = pytest.mark.unit


def survey_legs() -> list[Leg]:
    mission = load_mission(mission_file("default_survey"))
    return WaypointTracker(mission, np.zeros(3)).legs


def test_default_mission_starts_with_a_dive_from_the_origin() -> None:
    mission = load_mission(mission_file("default_survey"))
    first = mission.waypoints[0]
    assert (first.north, first.east) == (0.0, 0.0)
    assert 2.0 <= first.depth <= 3.0
    assert survey_legs()[0].length == 0.0  # a vertical dive from the surface start


def test_default_mission_is_a_small_survey_with_right_angle_turns() -> None:
    mission = load_mission(mission_file("default_survey"))
    legs = [leg for leg in survey_legs() if leg.length > 0.0]
    assert len(legs) >= 4
    assert all(10.0 <= leg.length <= 15.0 for leg in legs)
    pairs = zip(legs[:-1], legs[1:], strict=True)
    turns = [math.degrees(abs(math.remainder(b.course - a.course, 2 * math.pi))) for a, b in pairs]
    assert any(abs(turn - 90.0) < 1e-6 for turn in turns)
    assert all(2.0 <= w.depth <= 3.0 for w in mission.waypoints)
    assert all(w.speed == 0.5 for w in mission.waypoints)
    flight_time = sum(leg.length for leg in legs) / 0.5
    assert flight_time <= 220.0
    assert mission.switching == "predicted_cross_track"
    assert mission.end_action == "hold"


def test_square_small_is_a_closed_6_m_square() -> None:
    mission = load_mission(mission_file("square_small"))
    legs = [leg for leg in WaypointTracker(mission, np.zeros(3)).legs if leg.length > 0.0]
    assert len(legs) == 4
    np.testing.assert_allclose([leg.length for leg in legs], 6.0)
    np.testing.assert_allclose(legs[-1].end, legs[0].start)

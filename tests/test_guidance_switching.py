"""Switching rules of switching.py: capture line, slip radius, next to the circle; in the mission schema."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from test_guidance_simulation import corner_switches, default, fly

from auv_guidance.mission import SWITCHING_MODES
from auv_guidance.predicted_cross_track import PredictedCrossTrack
from auv_guidance.switching import SWITCHING_RULES, Acceptance, CaptureLine, Motion, SlipRadius
from auv_guidance.track import Leg
from auv_guidance.tracker import WaypointTracker

pytestmark = pytest.mark.unit

LEG = Leg(np.array([0.0, 0.0, 2.0]), np.array([10.0, 0.0, 2.0]))  # northbound, ends at (10, 0)


def at(rule, p: np.ndarray) -> str | None:
    """The rule's reason on LEG for a vehicle at p (the capture rules look at the position only)."""
    return rule.reason(LEG, None, Motion.at(p))


def test_registry_is_the_schema() -> None:
    assert set(SWITCHING_MODES) == set(SWITCHING_RULES)
    assert {"acceptance", "capture_line", "slip_radius", "predicted_cross_track", "target_distance",
            "leading_track"} == set(SWITCHING_MODES)


def test_capture_line_only_past_the_plane_through_the_waypoint() -> None:
    rule = CaptureLine()
    assert at(rule, np.array([9.99, 0.0, 2.0])) is None  # 1 cm short, on the track: no circle
    assert at(rule, np.array([10.0, 5.0, 2.0])) == "passed"  # on the plane, 5 m off the track
    assert at(rule, np.array([10.5, -30.0, 2.0])) == "passed"


def test_acceptance_is_circle_then_line() -> None:
    rule = Acceptance(0.75)
    assert at(rule, np.array([9.4, 0.3, 2.0])) == "acceptance"
    assert at(rule, np.array([9.0, 0.3, 2.0])) is None
    assert at(rule, np.array([10.1, -2.0, 2.0])) == "passed"


def test_slip_radius_switches_when_moving_away_after_a_close_approach() -> None:
    rule = SlipRadius(0.75, 2.0)
    rule.start_leg(LEG, np.array([0.0, 1.2, 2.0]))
    # parallel to the track 1.2 m to the east: the circle is never entered
    approach = [np.array([n, 1.2, 2.0]) for n in np.arange(7.0, 9.95, 0.1)]
    assert all(at(rule, p) is None for p in approach)  # closing in
    # now moving away sideways (drifting east), still short of the line
    assert at(rule, np.array([9.9, 1.21, 2.0])) is None  # 1 cm further: within the jitter margin
    assert at(rule, np.array([9.9, 1.6, 2.0])) == "slip_radius"
    # far from the way-point the slip rule never fires
    far = SlipRadius(0.75, 2.0)
    far.start_leg(LEG, np.array([0.0, 5.0, 2.0]))
    assert at(far, np.array([9.0, 5.0, 2.0])) is None
    assert at(far, np.array([9.0, 6.0, 2.0])) is None  # moving away, closest 5.1 m > 2 m


def test_slip_rule_restarts_on_every_leg() -> None:
    rule = SlipRadius(0.75, 2.0)
    rule.start_leg(LEG, np.array([9.0, 1.0, 2.0]))
    nxt = Leg(LEG.end, np.array([10.0, 10.0, 2.0]))
    rule.start_leg(nxt, np.array([10.0, 0.0, 2.0]))
    assert rule.closest == pytest.approx(10.0)


@pytest.mark.parametrize("mode", ["capture_line", "slip_radius"])
def test_modes_fly_the_default_survey(mode: str) -> None:
    m = default(switching=mode, slip_radius=2.0)
    run = fly(m)
    assert run.completed_at is not None
    assert [ev.from_leg for ev in run.guidance.switch_log] == list(range(len(run.guidance.legs)))
    for ev in corner_switches(run):
        if mode == "capture_line":
            assert ev.reason == "passed" and ev.along_track_to_go <= 0.0
        else:
            assert ev.reason in ("acceptance", "slip_radius", "passed")


def test_slip_radius_does_not_fire_on_a_parallel_track_in_a_cross_current() -> None:
    # LOS stands off 0.94 m in a 0.15 m/s beam current, outside the 0.75 m circle. Its ground track is
    # parallel to the leg, so the closest approach to the way-point is on the capture line itself:
    # the slip rule must not fire early (no jitter trip) and the legs end at the line, as with acceptance.
    current = (0.0, 0.15)
    plain = fly(default(switching="acceptance"), current_ned=current, t_max=600.0)
    slip = fly(default(switching="slip_radius", slip_radius=2.0), current_ned=current, t_max=600.0)
    assert slip.completed_at is not None
    assert [ev.reason for ev in corner_switches(slip)] == [ev.reason for ev in corner_switches(plain)]
    assert "passed" in [ev.reason for ev in corner_switches(slip)]


def test_slip_radius_fires_for_a_vehicle_drifting_off_before_the_line() -> None:
    # a ground track 20° right of a northbound leg, passing 1.2 m east of the way-point before the line
    rule, plain = SlipRadius(0.75, 2.0), Acceptance(0.75)
    heading = math.radians(20.0)
    path = [np.array([10.0 - 1.5 + s * math.cos(heading), 0.6 + s * math.sin(heading), 2.0])
            for s in np.arange(-6.0, 3.0, 0.05)]
    rule.start_leg(LEG, path[0])
    reasons = [(at(rule, p), at(plain, p), LEG.to_go(p)) for p in path]
    slip = next(k for k, r in enumerate(reasons) if r[0] is not None)
    assert reasons[slip][0] == "slip_radius" and reasons[slip][2] > 0.0  # before the capture line
    assert all(r[1] is None for r in reasons[: slip + 1])  # acceptance alone would still be waiting
    assert any(r[1] == "passed" for r in reasons)  # ... until the line


def test_los_guidance_uses_the_rule_and_keeps_the_predicted_cross_track_rule() -> None:
    m = default(switching="capture_line")
    g = WaypointTracker(dataclasses.replace(m), np.zeros(3))
    assert type(g._rule) is CaptureLine  # noqa: SLF001
    assert type(WaypointTracker(default(), np.zeros(3))._rule) is PredictedCrossTrack  # noqa: SLF001 - the default survey's mode
    assert math.isfinite(g.legs[1].course)

"""The way-point tracker: heading law signs, references, every leg-switching rule and the hold."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_guidance.mission import Mission, Waypoint
from auv_guidance.track import Leg
from auv_guidance.tracker import WaypointTracker, los_heading, predicted_cross_track

pytestmark = pytest.mark.unit


def wp(north: float, east: float, depth: float = 2.0, speed: float = 0.5) -> Waypoint:
    return Waypoint(north=north, east=east, depth=depth, speed=speed)


def mission(*waypoints: Waypoint, **overrides) -> Mission:
    fields = dict(
        name="unit",
        waypoints=tuple(waypoints),
        acceptance_radius=0.75,
        lookahead=3.0,
        switching="acceptance",
        depth_acceptance=0.3,
        slow_down_distance=2.0,
        monitor_rate_time=2.0,
    )
    fields.update(overrides)
    return Mission(**fields)


def state(north: float, east: float, depth: float = 2.0, yaw: float = 0.0, u: float = 0.0, r: float = 0.0) -> NavState:
    return NavState(
        position_ned=np.array([north, east, depth]),
        quaternion=quaternion_from_euler(0.0, 0.0, yaw),
        velocity_body=np.array([u, 0.0, 0.0, 0.0, 0.0, r]),
    )


# A north leg then a right turn to the east: (0,0) -> (10,0) -> (10,10).
CORNER = (wp(10.0, 0.0), wp(10.0, 10.0))
START = np.array([0.0, 0.0, 2.0])


# ---- the LOS law --------------------------------------------------------------------------------
@pytest.mark.parametrize("course_deg", [0.0, 90.0, 180.0, -90.0, 30.0])
def test_los_steers_back_towards_the_track(course_deg: float) -> None:
    course = math.radians(course_deg)
    leg = Leg(np.zeros(3), 20.0 * np.array([math.cos(course), math.sin(course), 0.0]))
    right = 5.0 * leg.direction + 2.0 * leg.normal  # 2 m right
    left = 5.0 * leg.direction - 2.0 * leg.normal
    p_right, p_left = np.append(right, 0.0), np.append(left, 0.0)
    # right of the track -> ψ_d turned left of the course (counter-clockwise, negative in NED)
    assert math.remainder(los_heading(leg, p_right, 3.0) - course, 2 * math.pi) < 0.0
    assert math.remainder(los_heading(leg, p_left, 3.0) - course, 2 * math.pi) > 0.0
    on = np.append(5.0 * leg.direction, 0.0)
    assert math.remainder(los_heading(leg, on, 3.0) - course, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    far = np.append(5.0 * leg.direction + 1e4 * leg.normal, 0.0)
    offset = math.remainder(los_heading(leg, far, 3.0) - course, 2 * math.pi)
    assert offset == pytest.approx(-math.pi / 2, abs=1e-3)
    assert offset > -math.pi / 2


def test_los_correction_is_atan_of_cross_track_over_lookahead() -> None:
    leg = Leg(np.zeros(3), np.array([0.0, 20.0, 0.0]))  # eastbound: right = south
    p = np.array([-3.0, 5.0, 0.0])  # 3 m south, e = +3 = Δ -> 45° to the left (north of east)
    assert los_heading(leg, p, 3.0) == pytest.approx(math.pi / 2 - math.pi / 4)


def test_reference_on_a_leg() -> None:
    guidance = WaypointTracker(mission(wp(10.0, 0.0, depth=3.0)), np.array([0.0, 0.0, 1.0]))
    out = guidance.update(0.0, state(4.0, 1.5, depth=1.2, yaw=0.0))
    ref, status = out.reference, out.status
    np.testing.assert_allclose(ref.position_ned, [4.0, 0.0, 1.8])  # closest point, glide 1 -> 3 m
    assert ref.yaw == pytest.approx(-math.atan(1.5 / 3.0))
    expected_u = 0.5 * math.cos(ref.yaw)  # heading error shrinks the surge feed-forward
    np.testing.assert_allclose(ref.velocity_body, [expected_u, 0.0, 0.0])
    assert ref.yaw_rate == 0.0
    assert status.state == "active"
    assert (status.leg_index, status.legs) == (0, 1)
    assert status.cross_track == pytest.approx(1.5)
    assert status.along_track_to_go == pytest.approx(6.0)
    assert status.distance_to_waypoint == pytest.approx(math.sqrt(36 + 1.5**2 + 1.8**2))
    assert status.switch_reason == ""


def test_facing_away_turns_in_place() -> None:
    guidance = WaypointTracker(mission(*CORNER), START)
    ref = guidance.update(0.0, state(2.0, 0.0, yaw=math.pi)).reference  # facing south on a north leg
    assert ref.yaw == pytest.approx(0.0)
    assert ref.velocity_body[0] == 0.0


def test_surge_ramps_down_before_the_final_waypoint_only() -> None:
    guidance = WaypointTracker(mission(*CORNER), START)
    assert guidance.update(0.0, state(8.0, 0.0)).reference.velocity_body[0] == pytest.approx(0.5)  # not last
    last = WaypointTracker(mission(wp(10.0, 0.0)), START)
    assert last.update(0.0, state(5.0, 0.0)).reference.velocity_body[0] == pytest.approx(0.5)
    assert last.update(0.1, state(9.0, 0.0)).reference.velocity_body[0] == pytest.approx(0.25)
    assert last.update(0.2, state(9.2, 0.0)).reference.velocity_body[0] == pytest.approx(0.2)
    # inside the capture circle it completes; just outside the floor keeps it moving (20 %)
    floor = WaypointTracker(mission(wp(10.0, 0.0), acceptance_radius=0.2), START)
    assert floor.update(0.0, state(9.7, 0.0)).reference.velocity_body[0] == pytest.approx(0.1)


# ---- switching ----------------------------------------------------------------------------------
def test_acceptance_circle_switches() -> None:
    guidance = WaypointTracker(mission(*CORNER), START)
    assert guidance.update(0.0, state(9.0, 0.3)).status.leg_index == 0  # 1.04 m away
    status = guidance.update(0.1, state(9.4, 0.3)).status  # 0.67 m away
    assert (status.leg_index, status.switch_reason) == (1, "acceptance")
    event = guidance.switch_log[-1]
    assert (event.t, event.from_leg, event.reason) == (0.1, 0, "acceptance")


def test_passing_outside_the_acceptance_radius_still_switches() -> None:
    guidance = WaypointTracker(mission(*CORNER), START)
    assert guidance.update(0.0, state(9.9, -2.0)).status.leg_index == 0  # 2 m off, not yet past
    status = guidance.update(0.1, state(10.1, -2.0)).status  # past the finish line, 2 m off
    assert (status.leg_index, status.switch_reason) == (1, "passed")
    assert guidance.switch_log[-1].along_track_to_go == pytest.approx(-0.1)


def test_acceptance_mode_ignores_the_monitor() -> None:
    guidance = WaypointTracker(mission(*CORNER, switching="acceptance", monitor_rate_time=5.0), START)
    for k, north in enumerate(np.arange(5.0, 9.2, 0.1)):
        assert guidance.update(0.1 * k, state(north, 0.0, u=0.5)).status.leg_index == 0


def first_switch_to_go(guidance: WaypointTracker, speed: float, start_north: float = 0.0, dt: float = 0.1) -> float:
    """Glide along the northbound track at `speed`; the to-go at the first switch."""
    north = start_north
    for k in range(10_000):
        status = guidance.update(k * dt, state(north, 0.0, u=speed)).status
        if status.leg_index > 0:
            return guidance.switch_log[0].along_track_to_go
        north += speed * dt
    raise AssertionError("never switched")


@pytest.mark.parametrize("speed", [0.5, 0.8])
def test_predicted_cross_track_switches_ahead_by_speed_times_rate_time(speed: float) -> None:
    guidance = WaypointTracker(mission(*CORNER, switching="predicted_cross_track", monitor_rate_time=2.0), START)
    to_go = first_switch_to_go(guidance, speed)
    assert guidance.switch_log[0].reason == "predicted_cross_track"
    assert to_go == pytest.approx(speed * 2.0, abs=speed * 0.1 + 1e-9)
    assert to_go > guidance.mission.acceptance_radius  # the turn starts before the circle


def test_predicted_cross_track_never_switches_in_the_first_half() -> None:
    # U·T_r = 0.8·6 = 4.8 m would fire at 4.8 m to go, but the 6 m leg's last half starts at 3 m.
    short = (wp(6.0, 0.0), wp(6.0, 6.0))
    guidance = WaypointTracker(mission(*short, switching="predicted_cross_track", monitor_rate_time=6.0), START)
    to_go = first_switch_to_go(guidance, 0.8)
    assert guidance.switch_log[0].reason == "predicted_cross_track"
    assert 3.0 - 0.08 - 1e-9 <= to_go <= 3.0


def test_predicted_cross_track_fires_when_nearer_the_next_track() -> None:
    guidance = WaypointTracker(mission(*CORNER, switching="predicted_cross_track"), START)
    # first half, 7 m right of the current track and 6 m from the next: no switch yet
    assert guidance.update(0.0, state(4.0, 7.0)).status.leg_index == 0
    # last half, 3 m right of the current track, 2 m from the next one, hovering
    status = guidance.update(0.1, state(8.0, 3.0)).status
    assert (status.leg_index, status.switch_reason) == (1, "predicted_cross_track_nearer")


def test_hovering_in_the_last_half_does_not_trigger_the_monitor() -> None:
    guidance = WaypointTracker(mission(*CORNER, switching="predicted_cross_track"), START)
    for k, north in enumerate(np.arange(5.0, 9.2, 0.1)):
        assert guidance.update(0.1 * k, state(north, 0.0, u=0.0)).status.leg_index == 0


def test_monitor_is_off_for_a_straight_continuation() -> None:
    straight = (wp(10.0, 0.0), wp(20.0, 0.0))
    guidance = WaypointTracker(mission(*straight, switching="predicted_cross_track"), START)
    first_switch_to_go(guidance, 0.8)
    assert guidance.switch_log[0].reason == "acceptance"


def test_predicted_cross_track_changes_sign_ahead_of_the_next_track() -> None:
    nxt = Leg(np.array([10.0, 0.0, 0.0]), np.array([10.0, 10.0, 0.0]))  # eastbound from the corner
    v = np.array([0.5, 0.0, 0.0])  # northbound at 0.5 m/s
    assert predicted_cross_track(nxt, np.array([8.0, 0.0, 0.0]), v, 0.0, 2.0) == pytest.approx(1.0)
    assert predicted_cross_track(nxt, np.array([9.0, 0.0, 0.0]), v, 0.0, 2.0) == pytest.approx(0.0)
    assert predicted_cross_track(nxt, np.array([9.5, 0.0, 0.0]), v, 0.0, 2.0) < 0.0
    # turning right (towards the new course) while approaching delays nothing at 90°: cos = 0
    assert predicted_cross_track(nxt, np.array([8.0, 0.0, 0.0]), v, 0.3, 2.0) == pytest.approx(1.0)


def test_left_turn_uses_the_other_side() -> None:
    left = (wp(10.0, 0.0), wp(10.0, -10.0))
    guidance = WaypointTracker(mission(*left, switching="predicted_cross_track"), START)
    assert first_switch_to_go(guidance, 0.8) == pytest.approx(1.6, abs=0.09)
    assert guidance.switch_log[0].reason == "predicted_cross_track"


# ---- dive, completion and hold ------------------------------------------------------------------
def test_dive_in_place_faces_the_first_leg() -> None:
    m = mission(wp(0.0, 0.0, depth=2.0), wp(0.0, 10.0, depth=2.0))
    guidance = WaypointTracker(m, np.zeros(3))
    assert guidance.is_station_leg(0)
    out = guidance.update(0.0, state(0.0, 0.0, depth=0.0, yaw=math.pi))
    np.testing.assert_allclose(out.reference.position_ned, [0.0, 0.0, 2.0])
    assert out.reference.yaw == pytest.approx(math.pi / 2)  # the eastbound leg's course
    np.testing.assert_allclose(out.reference.velocity_body, 0.0)
    assert guidance.update(1.0, state(0.0, 0.0, depth=1.6)).status.leg_index == 0  # 0.4 m short
    status = guidance.update(2.0, state(0.1, 0.0, depth=1.75)).status
    assert (status.leg_index, status.switch_reason) == (1, "station")


def test_completion_needs_depth_then_holds() -> None:
    guidance = WaypointTracker(mission(*CORNER), START)
    guidance.update(0.0, state(9.9, 0.0))  # switch onto the last leg
    assert guidance.leg_index == 1
    last_yaw = guidance.update(0.1, state(10.0, 5.0)).reference.yaw
    assert guidance.update(0.2, state(10.0, 9.5, depth=2.5)).status.state == "active"  # 0.5 m too shallow
    out = guidance.update(0.3, state(10.0, 9.5, depth=2.1))
    assert out.status.state == "completed"
    assert out.status.switch_reason == "completed"
    for k, p in enumerate([(10.0, 9.5), (12.0, 14.0), (-5.0, 0.0)]):
        out = guidance.update(1.0 + k, state(*p, yaw=1.0, u=0.3))
        assert out.status.state == "completed"  # latched
        np.testing.assert_allclose(out.reference.position_ned, [10.0, 10.0, 2.0])
        np.testing.assert_allclose(out.reference.velocity_body, 0.0)
        assert out.reference.yaw == pytest.approx(last_yaw)


def test_overshooting_the_final_waypoint_homes_back() -> None:
    guidance = WaypointTracker(mission(wp(10.0, 0.0)), START)
    ref = guidance.update(0.0, state(11.0, 1.0, yaw=0.0)).reference  # past it, 1.4 m away
    assert guidance.update(0.0, state(11.0, 1.0)).status.state == "active"
    assert math.remainder(ref.yaw - math.radians(-135.0), 2 * math.pi) == pytest.approx(0.0)
    assert ref.velocity_body[0] == 0.0  # facing away: turn first
    ref = guidance.update(0.1, state(11.0, 1.0, yaw=math.radians(-135.0))).reference
    assert ref.velocity_body[0] > 0.0
    np.testing.assert_allclose(ref.position_ned, [10.0, 0.0, 2.0])


def test_single_waypoint_below_the_start_completes_in_place() -> None:
    guidance = WaypointTracker(mission(wp(0.0, 0.0, depth=2.0)), np.zeros(3))
    assert guidance.update(0.0, state(0.0, 0.0, depth=0.0)).status.state == "active"
    assert guidance.update(1.0, state(0.0, 0.0, depth=1.9)).status.state == "completed"


def test_deterministic() -> None:
    m = mission(*CORNER, switching="predicted_cross_track")
    a, b = WaypointTracker(m, START), WaypointTracker(dataclasses.replace(m), START.copy())
    rng = np.random.default_rng(7)
    for k in range(200):
        s = state(*(rng.uniform(0.0, 10.0, 2)), yaw=rng.uniform(-3, 3), u=rng.uniform(0, 1))
        oa, ob = a.update(0.1 * k, s), b.update(0.1 * k, s)
        assert oa.status == ob.status
        assert oa.reference.yaw == ob.reference.yaw
        np.testing.assert_array_equal(oa.reference.position_ned, ob.reference.position_ned)


# ---- station way-points (a step set-point with a held heading) -------------------------------
def test_station_waypoint_is_a_step_to_the_set_point_at_its_heading() -> None:
    """Song & Arshad's station keeping: η_d from t = 0, not the closest point of a gliding leg or a homing course."""
    target = dataclasses.replace(wp(10.0, 10.0, depth=10.0, speed=0.2), station=True, yaw=1.0)
    g = WaypointTracker(mission(target, acceptance_radius=0.5), np.zeros(3))
    for s in (state(0.0, 0.0, 0.0), state(3.0, 1.0, 4.0, yaw=2.0), state(9.9, 9.9, 9.9, yaw=0.9)):
        out = g.update(0.0, s)
        np.testing.assert_array_equal(out.reference.position_ned, [10.0, 10.0, 10.0])
        assert out.reference.yaw == 1.0 and not np.any(out.reference.velocity_body)
    assert out.status.state == "completed"  # 3-D arrival, then the hold keeps the same set-point
    held = g.update(1.0, state(10.0, 10.0, 10.0, yaw=1.0)).reference
    np.testing.assert_array_equal(held.position_ned, [10.0, 10.0, 10.0])
    assert held.yaw == 1.0


def test_a_far_way_point_without_station_is_still_a_leg() -> None:
    out = WaypointTracker(mission(wp(10.0, 10.0, depth=10.0)), np.zeros(3)).update(0.0, state(0.0, 0.0, 0.0))
    assert out.reference.position_ned[2] < 1.0 and out.reference.velocity_body[0] >= 0.0  # the glide's start

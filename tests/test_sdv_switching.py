"""F5/F6: Chism's way-point switching on the 6-DOF SDV (Chism 1990 notes §4.2, §6.3, §8 V12–V14).

The planner's pure core (WaypointTracker with the mission's switching mode) drives the registered SDV
law; positions in ship lengths L (X north, Y east), u = 6 ft/s, depth 10 m, start at the origin
heading north. Figures are measured: overshoot = how far the vehicle crosses onto the far side of
each new leg after switching to it (L); rudder use = ∫|δ| dt (rad·s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import FT, SDV, L, U, mission_guidance, nonlinear_run

from auv_common.config import ConfigError
from auv_guidance.mission import Mission, Waypoint, load_mission
from auv_guidance.tracker import WaypointTracker

pytestmark = pytest.mark.validation

LANE = [(10, 0), (20, 5), (30, 5)]
START = np.array([0.0, 0.0, 10.0])


def mission(points, switching: str, distance: float | None = None, law: str = "sdv_dec") -> Mission:
    waypoints = tuple(Waypoint(north=x * L * FT, east=y * L * FT, depth=10.0, speed=U * FT) for x, y in points)
    return Mission(name="sdv_test", waypoints=waypoints, acceptance_radius=0.5, lookahead=5.0, switching=switching,
                   target_distance=None if distance is None else distance * L * FT, monitor_law=law)


def fly(points, switching: str, distance: float | None = None, law: str = "sdv_dec", current=(0.0, 0.0, 0.0),
        duration: float = 300.0):
    guidance = WaypointTracker(mission(points, switching, distance, law), START, SDV)
    run = nonlinear_run(law, {}, mission_guidance(guidance), duration, current_ned=current, guidance=guidance)
    assert run.completed, f"{switching} {distance}: mission not completed in {duration} s"
    return run, guidance


def overshoots(run, guidance) -> list[float]:
    """Per new leg: the furthest excursion (L) beyond it, on the side opposite the one it was approached from."""
    out = []
    for j in range(1, len(guidance.legs)):
        leg = guidance.legs[j]
        side = math.copysign(1.0, leg.cross_track(guidance.legs[j - 1].start))
        e = np.array([leg.cross_track(p) for p in run.position[run.leg == j]])
        out.append(max(0.0, float(np.max(-side * e))) / (L * FT) if e.size else math.nan)
    return out


def rudder_use(run) -> float:
    return float(np.sum(np.abs(run.rudder)) * 0.1)


def single_turn(angle_deg: float, second: float = 10.0) -> list[tuple[float, float]]:
    a = math.radians(angle_deg)
    return [(10, 0), (10 + second * math.cos(a), second * math.sin(a))]


def test_f5_lane_change_with_target_distances() -> None:
    """Figs. 6–8 (plain law): 0.5 L overshoots with heavy rudder, 2 L is best, 7 L turns the wrong way."""
    result = {}
    for d in (0.5, 2.0, 7.0):
        run, guidance = fly(LANE, "target_distance", d, law="sdv_plain")
        assert [e.reason for e in guidance.switch_log] == ["target_distance", "target_distance", "completed"]
        for event in guidance.switch_log[:2]:
            assert abs(event.along_track_to_go) / (L * FT) == pytest.approx(d, abs=0.05)
        east = run.position[:, 1] / (L * FT)
        short_of_lane = east < 5.0 - 0.1
        # Heading away from the second lane (west of north) while still short of it: a wrong-way turn.
        wrong_way = -float(np.min(np.where(short_of_lane, run.yaw, 0.0)))
        result[d] = (max(overshoots(run, guidance)), rudder_use(run), wrong_way)
        print(f"F5 d = {d:g} L: overshoot {result[d][0]:.3f} L, ∫|δ| {result[d][1]:.2f} rad·s, "
              f"wrong-way heading {math.degrees(result[d][2]):.1f}°")
    (o05, r05, _), (o2, r2, w2), (o7, r7, w7) = result[0.5], result[2.0], result[7.0]
    assert o05 > 0.2 and o05 > 10 * o2          # overshoot with significant rudder activity
    assert r05 > 1.5 * r2
    assert o2 <= min(o05, o7) and r2 < min(r05, r7)  # 2 L: minimal rudder and track overshoot
    assert w7 > math.radians(10.0) and w2 < math.radians(1.0)  # 7 L: turns the wrong way first


@pytest.mark.parametrize("angle", [5.0, 45.0, 90.0])
def test_f6_leading_track_turns_without_overshoot(angle: float) -> None:
    run, guidance = fly(single_turn(angle), "leading_track")
    event = guidance.switch_log[0]
    assert event.reason == "leading_track"
    assert overshoots(run, guidance)[0] < 0.01
    fixed = {d: fly(single_turn(angle), "target_distance", d) for d in (0.5, 2.0, 4.0)}
    fixed_overshoot = {d: overshoots(*fr)[0] for d, fr in fixed.items()}
    fixed_rudder = {d: rudder_use(fr[0]) for d, fr in fixed.items()}
    assert rudder_use(run) <= min(fixed_rudder.values())  # "minimal use of the rudder"
    print(f"F6 {angle:g}°: switch at {event.along_track_to_go / (L * FT):.2f} L, overshoot "
          f"{overshoots(run, guidance)[0]:.3f} L, ∫|δ| {rudder_use(run):.2f}; fixed d 0.5/2/4 L overshoot "
          + "/".join(f"{o:.2f}" for o in fixed_overshoot.values()) + " L, ∫|δ| "
          + "/".join(f"{r:.2f}" for r in fixed_rudder.values()))


def test_f6_switch_distance_grows_with_the_turn_angle() -> None:
    distances = []
    for angle in (5.0, 45.0, 90.0):
        _, guidance = fly(single_turn(angle), "leading_track")
        distances.append(guidance.switch_log[0].along_track_to_go / (L * FT))
    assert distances[0] < distances[1] < distances[2]
    shown = ", ".join(f"{d:.2f}" for d in distances)
    print(f"F6 switch distances 5/45/90°: {shown} L (thesis best fixed: 2, 2–3, 4 L)")


@pytest.mark.parametrize("current", [(0.0, 0.0, 0.0), (0.0, 2.0 * FT, 0.0)], ids=["still", "2ft/s"])
def test_f6_lane_change_with_leading_track_has_no_overshoot(current) -> None:
    run, guidance = fly(LANE, "leading_track", current=current)
    assert [e.reason for e in guidance.switch_log] == ["leading_track", "leading_track", "completed"]
    worst = max(overshoots(run, guidance))
    assert worst < 0.01
    print(f"F6 lane change, current {current[1] / FT:g} ft/s east: overshoot {worst:.4f} L, "
          f"switches at {[round(e.along_track_to_go / (L * FT), 2) for e in guidance.switch_log[:2]]} L")


def test_turn_over_90_degrees_falls_back_to_the_way_point() -> None:
    """Chism: 'cannot handle turning angles more than 90°'. Ours: DR99 keeps its sign, no early
    switch; the switch comes at the way-point (acceptance / passing) and the law turns from there."""
    run, guidance = fly(single_turn(135.0, second=20.0), "leading_track", duration=400.0)
    event = guidance.switch_log[0]
    assert event.reason in ("acceptance", "passed")
    assert abs(event.along_track_to_go) < 0.1 * L * FT
    leg = guidance.legs[1]
    assert abs(leg.cross_track(run.position[-1])) < 0.05 * L * FT  # back on the new track at the end
    print(f"135° turn: switch '{event.reason}' at {event.along_track_to_go / (L * FT):.2f} L, "
          f"overshoot {overshoots(run, guidance)[0]:.2f} L")


def test_switching_modes_are_named_errors(tmp_path) -> None:
    text = ("acceptance_radius: 1.0\nlookahead: 5.0\nswitching: target_distance\n"
            "waypoints:\n  - {x: 0.0, y: 50.0, depth: 5.0, speed: 1.8}\n")
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="'target_distance'"):
        load_mission(path)
    path.write_text(text.replace("target_distance", "capture_circle"))
    with pytest.raises(ConfigError, match="'switching'"):
        load_mission(path)
    with pytest.raises(ValueError, match="predicted_cross_track"):
        WaypointTracker(mission(LANE, "leading_track"), START, vehicle=None)
    from auv_common.vehicle import load_vehicle

    with pytest.raises(ValueError, match="thruster vehicle"):
        WaypointTracker(mission(LANE, "leading_track"), START, vehicle=load_vehicle("ibubble"))
    bad = Mission(**{**mission(LANE, "leading_track").__dict__, "monitor_params": {"steering.kn": 2.0}})
    with pytest.raises(ValueError, match="unknown parameter 'steering.kn'"):
        WaypointTracker(bad, START, SDV)


@pytest.mark.parametrize("current", [(0.0, 0.0, 0.0), (0.0, 2.0 * FT, 0.0)], ids=["still", "2ft/s"])
def test_packaged_3d_survey_flies(current) -> None:
    """The shipped sdv_survey_3d mission (90° turns, glides 10 -> 15 -> 20 m) on the 6-DOF SDV."""
    from auv_guidance.mission import mission_file

    guidance = WaypointTracker(load_mission(mission_file("sdv_survey_3d")), START, SDV)
    run = nonlinear_run("sdv_dec", {}, mission_guidance(guidance), 340.0, current_ned=current, guidance=guidance)
    assert run.completed
    reasons = [e.reason for e in guidance.switch_log]
    pairs = zip(run.position, run.leg, strict=True)
    depth_error = np.array([p[2] - guidance.legs[i].closest_point(p)[2] for p, i in pairs])
    rms = float(np.sqrt(np.mean(depth_error**2)))
    assert rms < 1.0 and abs(run.position[-1, 2] - 20.0) < 0.1
    assert reasons == ["leading_track"] * 4 + ["completed"]
    if current[1] == 0.0:
        assert max(overshoots(run, guidance)) < 0.05  # with the current: measured and printed only
    print(f"3-D survey, current {current[1] / FT:g} ft/s: {run.t[-1]:.0f} s, switches {reasons}, depth error "
          f"rms {rms:.2f} m (max {np.max(np.abs(depth_error)):.2f}), overshoot "
          + "/".join(f"{o:.2f}" for o in overshoots(run, guidance)) + " L")

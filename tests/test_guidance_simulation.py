"""Closed loop on a kinematic unicycle: the default mission is flown, tracked and held.

The model is deliberately plain: position integrates the surge feed-forward along the heading
(plus an optional water current), heading follows ψ_d with a first-order lag τ, depth follows the
depth reference with a 2 s lag capped at 0.3 m/s, 10 Hz. It checks guidance, not a controller.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pytest

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_guidance import leg_cross_track
from auv_guidance.mission import Mission, load_mission, mission_file
from auv_guidance.tracker import GuidanceOutput, WaypointTracker

pytestmark = pytest.mark.unit

DT = 0.1


@dataclass
class Run:
    guidance: WaypointTracker
    t: np.ndarray
    positions: np.ndarray
    leg_index: np.ndarray
    outputs: list[GuidanceOutput]
    completed_at: float | None


def fly(
    mission: Mission,
    tau: float = 1.5,
    t_max: float = 400.0,
    hold_after: float = 20.0,
    yaw0: float = 0.0,
    current_ned: tuple[float, float] = (0.0, 0.0),
) -> Run:
    p, psi, u, w, r = np.zeros(3), yaw0, 0.0, 0.0, 0.0
    guidance = WaypointTracker(mission, p.copy())
    ts, ps, legs, outs = [], [], [], []
    completed_at = None
    current = np.array([*current_ned, 0.0])
    for k in range(int(t_max / DT)):
        t = k * DT
        # velocity_body holds the water-relative surge; ground velocity (with current) for the monitor
        ground = np.array([u * math.cos(psi), u * math.sin(psi), w]) + current
        c, s = math.cos(psi), math.sin(psi)
        body = np.array([c * ground[0] + s * ground[1], -s * ground[0] + c * ground[1], w])
        nav = NavState(p.copy(), quaternion_from_euler(0.0, 0.0, psi), np.array([*body, 0.0, 0.0, r]))
        out = guidance.update(t, nav)
        ts.append(t), ps.append(p.copy()), legs.append(out.status.leg_index), outs.append(out)
        if out.status.state == "completed" and completed_at is None:
            completed_at = t
        if completed_at is not None and t >= completed_at + hold_after:
            break
        r = wrap_angle(out.reference.yaw - psi) / tau
        u = float(out.reference.velocity_body[0])
        w = float(np.clip((out.reference.position_ned[2] - p[2]) / 2.0, -0.3, 0.3))
        psi = wrap_angle(psi + r * DT)
        p = p + DT * (np.array([u * math.cos(psi), u * math.sin(psi), w]) + current)
    return Run(guidance, np.array(ts), np.array(ps), np.array(legs), outs, completed_at)


def default(**overrides) -> Mission:
    return dataclasses.replace(load_mission(mission_file("default_survey")), **overrides)


def at_speed(mission: Mission, speed: float) -> Mission:
    return dataclasses.replace(mission, waypoints=tuple(dataclasses.replace(w, speed=speed) for w in mission.waypoints))


def overshoots(run: Run) -> list[float]:
    """Per turn: how far the vehicle went past the new track after switching onto it (m)."""
    result = []
    for i in range(2, len(run.guidance.legs)):
        leg = run.guidance.legs[i]
        e = np.array([leg.cross_track(p) for p in run.positions[run.leg_index == i]])
        side = math.copysign(1.0, e[0])
        result.append(max(0.0, float(np.max(-side * e))))
    return result


def corner_switches(run: Run) -> list:
    return [ev for ev in run.guidance.switch_log if ev.reason not in ("station", "completed")]


@pytest.mark.parametrize("switching", ["acceptance", "predicted_cross_track"])
@pytest.mark.parametrize("tau", [1.0, 2.0])
def test_default_mission_is_flown_in_order_and_tracked(switching: str, tau: float) -> None:
    run = fly(default(switching=switching), tau=tau)
    legs = len(run.guidance.legs)
    assert run.completed_at is not None and run.completed_at <= 220.0
    log = run.guidance.switch_log
    assert [ev.from_leg for ev in log] == list(range(legs))  # every leg, in order, once
    assert log[0].reason == "station" and log[-1].reason == "completed"
    assert np.all(np.diff(run.leg_index) >= 0)
    rms = leg_cross_track.cross_track_rms(run.positions, run.leg_index, run.guidance.legs, settle_distance=3.0)
    assert rms <= 0.3
    # the dive ended at depth before the first horizontal leg began
    assert log[0].position_ned[2] >= 2.0 - run.guidance.mission.depth_acceptance


def test_hold_after_completion() -> None:
    run = fly(default(), hold_after=30.0)
    final = run.guidance.mission.waypoints[-1].position_ned
    done = run.t >= run.completed_at
    refs = [o.reference for o, d in zip(run.outputs, done, strict=True) if d]
    assert all(o.status.state == "completed" for o, d in zip(run.outputs, done, strict=True) if d)
    for ref in refs:
        np.testing.assert_allclose(ref.position_ned, final)
        np.testing.assert_allclose(ref.velocity_body, 0.0)
        assert ref.yaw == refs[0].yaw
    held = run.positions[done]
    horizontal = np.hypot(held[:, 0] - final[0], held[:, 1] - final[1])
    assert np.all(horizontal <= run.guidance.mission.acceptance_radius)
    # the slow-down zone: never full speed within 1 m of the end
    near = [
        o.reference.velocity_body[0]
        for o, p in zip(run.outputs, run.positions, strict=True)
        if o.status.state == "active" and o.status.leg_index == len(run.guidance.legs) - 1
        and math.hypot(*(p[:2] - final[:2])) < 1.0
    ]
    assert near and max(near) <= 0.5 * 0.5 + 1e-9


def test_fast_approach_turns_before_the_acceptance_circle() -> None:
    fast = at_speed(default(), 0.8)
    radius = fast.acceptance_radius
    leading = fly(dataclasses.replace(fast, switching="predicted_cross_track"))
    plain = fly(dataclasses.replace(fast, switching="acceptance"))
    assert leading.completed_at is not None and plain.completed_at is not None
    for ev in corner_switches(leading):
        leg = leading.guidance.legs[ev.from_leg]
        assert ev.reason == "predicted_cross_track"
        assert ev.along_track_to_go > radius + 0.5  # well outside the circle: ≈ U·T_r = 1.6 m
        assert ev.along_track_to_go <= 0.5 * leg.length  # last half only
    for ev in corner_switches(plain):
        assert ev.reason == "acceptance"
        assert ev.along_track_to_go <= radius
    # starting the turn early is what removes most of the overshoot onto the next leg
    assert max(overshoots(leading)) < 0.6 * max(overshoots(plain))
    rms_leading = leg_cross_track.cross_track_rms(leading.positions, leading.leg_index, leading.guidance.legs, 3.0)
    rms_plain = leg_cross_track.cross_track_rms(plain.positions, plain.leg_index, plain.guidance.legs, 3.0)
    assert rms_leading < rms_plain <= 0.3


def test_predicted_cross_track_switch_distance_grows_with_speed() -> None:
    def mean_to_go(speed: float) -> float:
        run = fly(at_speed(default(acceptance_radius=0.2), speed))
        events = corner_switches(run)
        assert all(ev.reason == "predicted_cross_track" for ev in events)
        return float(np.mean([ev.along_track_to_go for ev in events]))

    slow, fast = mean_to_go(0.3), mean_to_go(0.8)
    assert fast > slow + 0.8


def test_cross_current_misses_the_circle_but_passing_switches() -> None:
    # Pure LOS stands off Δ·tan(asin(c/U)) ≈ 0.94 m in a 0.15 m/s beam current: outside 0.75 m.
    run = fly(default(switching="acceptance"), current_ned=(0.0, 0.15), t_max=600.0)
    reasons = [ev.reason for ev in corner_switches(run)]
    assert "passed" in reasons
    assert [ev.from_leg for ev in run.guidance.switch_log] == list(range(len(run.guidance.legs)))
    assert run.completed_at is not None


def test_dive_turns_in_place_towards_the_first_leg() -> None:
    run = fly(default(), yaw0=math.pi)  # facing south at the surface, first leg heads north
    dive = run.leg_index == 0
    np.testing.assert_allclose(run.positions[dive][:, :2], 0.0, atol=1e-12)  # no horizontal motion
    assert all(o.reference.yaw == 0.0 for o, d in zip(run.outputs, dive, strict=True) if d)
    assert run.completed_at is not None

"""Mission executive on the kinematic model of the guidance tests: every monitor trips where it must and
its action happens; pause / resume / abort and a replaced mission; nothing trips on the default survey."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest
from test_guidance_simulation import DT, default

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState
from auv_common.rotations import quaternion_from_euler
from auv_guidance.executive import Health, MissionExecutive, position_std_from_covariance
from auv_guidance.mission import Waypoint
from auv_guidance.supervision import MonitorConfig, MonitorInputs, SupervisionConfig, Supervisor

pytestmark = pytest.mark.unit


@dataclasses.dataclass
class Flight:
    t: np.ndarray
    positions: np.ndarray
    states: list[str]
    outputs: list
    executive: MissionExecutive


def fly(mission, t_max: float = 300.0, current_ned=(0.0, 0.0), commands: dict[float, str] | None = None,
        health: Callable[[float], Health] = lambda t: Health(), position_std: Callable[[float], float | None] = None,
        replace_at: tuple[float, object] | None = None, tau: float = 1.5) -> Flight:
    """The unicycle of test_guidance_simulation (heading lag τ, depth lag 2 s capped at 0.3 m/s), driven
    by the executive; heave follows the depth reference plus its feed-forward."""
    p, psi, u, w, r = np.zeros(3), 0.0, 0.0, 0.0, 0.0
    ex = MissionExecutive(mission, p.copy())
    current = np.array([*current_ned, 0.0])
    ts, ps, states, outs = [], [], [], []
    commands = dict(commands or {})
    for k in range(int(round(t_max / DT))):
        t = round(k * DT, 6)
        for when in [c for c in commands if c <= t + 1e-9]:
            ex.command(commands.pop(when))
        if replace_at is not None and t >= replace_at[0]:
            ex.replace(replace_at[1])
            replace_at = None
        ground = np.array([u * math.cos(psi), u * math.sin(psi), w]) + current
        c, s = math.cos(psi), math.sin(psi)
        body = np.array([c * ground[0] + s * ground[1], -s * ground[0] + c * ground[1], w])
        nav = NavState(p.copy(), quaternion_from_euler(0.0, 0.0, psi), np.array([*body, 0.0, 0.0, r]))
        out = ex.update(t, nav, health(t), position_std(t) if position_std else None)
        ts.append(t), ps.append(p.copy()), states.append(out.state), outs.append(out)
        if out.state in ("completed", "aborted") and len(states) > 1 and states[-2] == out.state and t > t_max - 1:
            break
        ref = out.reference
        r = wrap_angle(ref.yaw - psi) / tau
        u = float(ref.velocity_body[0])
        w = float(np.clip((ref.position_ned[2] - p[2]) / 2.0 + ref.velocity_body[2], -0.3, 0.3))
        if np.all(ref.velocity_body == 0.0):  # station: a position loop pulls the unicycle onto the target
            d = ref.position_ned[:2] - p[:2]
            ground_cmd = 0.5 * d
            p[:2] = p[:2] + DT * ground_cmd
        psi = wrap_angle(psi + r * DT)
        p = p + DT * (np.array([u * math.cos(psi), u * math.sin(psi), w]) + current)
    return Flight(np.array(ts), np.array(ps), states, outs, ex)


def supervised(**monitors: MonitorConfig):
    return default(supervision=SupervisionConfig(monitors=monitors, surface_rate=0.2, surface_depth=0.3))


def first(flight: Flight, state: str) -> int:
    return flight.states.index(state)


def test_shipped_default_survey_trips_nothing_and_completes() -> None:
    flight = fly(default())
    assert "completed" in flight.states
    assert flight.executive.supervisor.trips == []
    assert set(flight.executive.mission.supervision.monitors) == {"cross_track", "progress", "depth", "estimator",
                                                                   "saturation"}


def test_depth_envelope_trips_and_the_vehicle_surfaces_keeping_its_heading() -> None:
    # the survey glides from 2.0 to 2.5 m on its southbound leg: a 2.3 m limit is crossed there
    m = supervised(depth=MonitorConfig(max_depth=2.3, action="surface", level="ERROR"))
    flight = fly(m, t_max=200.0)
    trips = flight.executive.supervisor.trips
    assert [(tr.monitor, tr.level, tr.action) for tr in trips] == [("depth", "ERROR", "surface")]
    k = first(flight, "surfacing")
    assert flight.outputs[k].status.leg_index == 3  # the gliding leg
    assert flight.positions[k][2] > 2.3
    yaw = flight.outputs[k].reference.yaw
    after = flight.outputs[k:]
    assert all(o.reference.yaw == yaw for o in after)
    braked = after[60:]  # the surge reference has braked to 0 (≤ 0.5 m/s at 0.1 m/s²): one horizontal station
    assert all(np.array_equal(o.reference.position_ned[:2], braked[0].reference.position_ned[:2]) for o in braked)
    # the depth reference rises at 0.2 m/s to 0.3 m, then the mission is "aborted" at the surface
    z_ref = np.array([o.reference.position_ned[2] for o in after])
    rate = -np.diff(z_ref[:30]) / DT
    np.testing.assert_allclose(rate[1:], 0.2, atol=1e-9)
    assert flight.states[-1] == "aborted" and z_ref[-1] == pytest.approx(0.3)
    assert flight.positions[-1][2] == pytest.approx(0.3, abs=0.02)
    assert "completed" not in flight.states


def test_cross_track_corridor_trips_after_its_time_and_holds_station() -> None:
    # a 0.3 m/s beam current: plain LOS stands off Δ·tan(asin(0.6)) = 2.25 m, beyond a 2 m corridor
    m = supervised(cross_track=MonitorConfig(limit=2.0, time=10.0, action="hold", level="ERROR"))
    m = dataclasses.replace(m, waypoints=(Waypoint(0, 0, 2, 0.5), Waypoint(60, 0, 2, 0.5)))
    flight = fly(m, current_ned=(0.0, 0.3), t_max=200.0)
    trips = flight.executive.supervisor.trips
    assert len(trips) == 1 and trips[0].monitor == "cross_track"
    outside = [t for t, o in zip(flight.t, flight.outputs, strict=True) if abs(o.status.cross_track) > 2.0]
    assert trips[0].t == pytest.approx(outside[0] + 10.0, abs=DT + 1e-9)
    k = first(flight, "holding")
    assert flight.t[k] == pytest.approx(trips[0].t)
    assert all(s == "holding" for s in flight.states[k:])
    # the surge reference brakes at 0.1 m/s² along the heading, then one station at zero velocity
    surge = np.array([o.reference.velocity_body[0] for o in flight.outputs[k:]])
    u0 = flight.outputs[k - 1].reference.velocity_body[0]
    stop = k + int(round(u0 / 0.1 / DT))
    np.testing.assert_allclose(-np.diff(surge[: stop - k]) / DT, 0.1, atol=1e-9)
    refs = [o.reference for o in flight.outputs[stop:]]
    assert all(np.array_equal(r.position_ned, refs[0].position_ned) and np.all(r.velocity_body == 0) for r in refs)
    run = np.linalg.norm(refs[0].position_ned[:2] - flight.outputs[k].reference.position_ned[:2])
    assert run == pytest.approx(u0 * u0 / 0.2, rel=1e-6)  # the braking distance u²/2a


def test_no_progress_trips_and_skips_to_the_next_waypoint() -> None:
    # a 0.6 m/s current against a 0.5 m/s northbound leg: the vehicle goes backwards
    legs = (Waypoint(0, 0, 0, 0.5), Waypoint(30, 0, 0, 0.5), Waypoint(30, -30, 0, 0.5))  # at the surface
    m = dataclasses.replace(supervised(progress=MonitorConfig(min_progress=0.5, time=20.0, action="skip",
                                                               level="WARN")), waypoints=legs)
    flight = fly(m, current_ned=(-0.6, 0.0), t_max=120.0)
    trips = flight.executive.supervisor.trips
    assert trips and trips[0].monitor == "progress" and trips[0].action == "skip"
    log = flight.executive.guidance.switch_log
    assert log[0].reason == "station" and log[1].reason == "skipped" and log[1].from_leg == 1
    assert log[1].t == pytest.approx(trips[0].t)
    assert 20.0 <= trips[0].t - log[0].t <= 21.0  # 20 s without progress from the start of the leg


def test_estimator_covariance_and_sensor_timeout() -> None:
    cfg = MonitorConfig(max_position_std=3.0, time=10.0, sensor_timeout=5.0, sensors=("dvl",), action="warn",
                        level="WARN")

    def counts(t: float) -> Health:  # the DVL counter freezes during 40-100 s (1 Hz reports)
        n = int(min(t, 40.0) * 5 + max(0.0, t - 100.0) * 5)
        return Health(sensor_counts={"dvl": n, "usbl": int(t)})

    def std(t: float) -> float:
        return 0.5 + 0.1 * max(0.0, t - 60.0)  # grows past 3 m at t = 85 s

    flight = fly(supervised(estimator=cfg), health=counts, position_std=std, t_max=140.0)
    trips = flight.executive.supervisor.trips
    assert [tr.monitor for tr in trips] == ["estimator", "estimator"]
    assert 45.0 < trips[0].t <= 45.2 and "no dvl measurement fused" in trips[0].message  # 5 s after 40 s
    assert trips[1].t == pytest.approx(95.1, abs=0.15) and "position std" in trips[1].message  # 85 s + 10 s
    assert "completed" in flight.states  # warn: the mission goes on
    assert all(s == "active" for s in flight.states[: first(flight, "completed")])


def test_saturation_for_too_long_warns_and_the_mission_goes_on() -> None:
    m = supervised(saturation=MonitorConfig(time=5.0, action="warn", level="WARN"))

    def health(t: float) -> Health:
        return Health(saturated=30.0 <= t < 34.0 or 50.0 <= t < 60.0)  # 4 s: tolerated; 10 s: trips

    flight = fly(m, health=health)
    trips = flight.executive.supervisor.trips
    assert [tr.monitor for tr in trips] == ["saturation"]
    assert trips[0].t == pytest.approx(55.0, abs=1e-6)
    assert "completed" in flight.states


def test_monitor_re_arms_only_after_the_condition_clears() -> None:
    sup = Supervisor(SupervisionConfig(monitors={"depth": MonitorConfig(max_depth=3.0, time=1.0)}))
    depth = [2.0] * 5 + [3.5] * 30 + [2.0] * 5 + [3.5] * 15
    trips = [tr for k, z in enumerate(depth) for tr in sup.update(0.1 * k, MonitorInputs(0.0, 5.0, 1, z))]
    assert [round(tr.t, 1) for tr in trips] == [1.5, 5.0]


def test_pause_holds_station_and_resume_completes_the_mission() -> None:
    plain = fly(default())
    paused = fly(default(), commands={40.0: "pause", 60.0: "resume"})
    k0, k1 = first(paused, "paused"), paused.states.index("active", first(paused, "paused"))
    assert paused.t[k0] == pytest.approx(40.0) and paused.t[k1] == pytest.approx(60.0)
    np.testing.assert_allclose(paused.outputs[k0].reference.position_ned, paused.positions[k0])
    station = paused.outputs[k1 - 1].reference.position_ned  # after braking 0.5 m/s at 0.1 m/s²: 1.25 m on
    assert np.linalg.norm(station[:2] - paused.positions[k0][:2]) == pytest.approx(1.25, abs=1e-3)
    drift = np.linalg.norm(paused.positions[k1 - 50:k1, :2] - station[:2], axis=1)
    assert drift.max() < 0.3  # stopped: the last 5 s of the pause at the station
    surge = np.array([o.reference.velocity_body[0] for o in paused.outputs[k1:k1 + 60]])
    assert surge[0] == pytest.approx(0.0) and np.all(np.diff(surge) <= 0.1 * DT + 1e-12)  # ramps up from rest
    assert surge.max() == pytest.approx(0.5)
    assert "completed" in paused.states
    done = paused.t[first(paused, "completed")] - plain.t[first(plain, "completed")]
    assert 15.0 <= done <= 25.0  # the 20 s pause, nothing else, delays the completion


def test_abort_surfaces_from_wherever_it_is() -> None:
    flight = fly(default(), commands={50.0: "abort", 52.0: "resume"}, t_max=100.0)
    k = first(flight, "surfacing")
    assert flight.t[k] == pytest.approx(50.0)
    assert "resume ignored: mission surfacing" in [e for _, e in flight.executive.events]
    assert flight.states[-1] == "aborted"
    assert flight.positions[-1][2] == pytest.approx(0.3, abs=0.02)


def test_replaced_mission_is_flown_from_where_the_vehicle_is() -> None:
    new = dataclasses.replace(default(), name="replacement",
                              waypoints=(Waypoint(-5.0, -5.0, 1.5, 0.5), Waypoint(-5.0, 5.0, 1.5, 0.5)))
    flight = fly(default(), replace_at=(30.0, new))
    assert flight.executive.mission.name == "replacement"
    assert "completed" in flight.states
    end = flight.positions[first(flight, "completed")]
    assert math.hypot(end[0] + 5.0, end[1] - 5.0) <= new.acceptance_radius


def test_same_inputs_same_outputs() -> None:
    a = fly(default(), commands={20.0: "pause", 30.0: "resume"}, t_max=80.0)
    b = fly(default(), commands={20.0: "pause", 30.0: "resume"}, t_max=80.0)
    assert a.states == b.states
    np.testing.assert_array_equal(a.positions, b.positions)


def test_position_std_from_a_pose_covariance() -> None:
    c = np.zeros((6, 6))
    c[0, 0], c[1, 1] = 4.0, 9.0
    assert position_std_from_covariance(c.flatten()) == 3.0
    c[1, 1] = float("nan")
    assert position_std_from_covariance(c) is None


def test_a_pause_does_not_wind_up_the_integral_law() -> None:
    # ALOS in a beam current, paused 20 s: on resume its crab estimate continues from where it was,
    # not from one 20 s Euler step of the adaptation law
    m = dataclasses.replace(default(), guidance=dataclasses.replace(default().guidance, law="alos"),
                            waypoints=(Waypoint(0.0, 0.0, 2.0, 0.5), Waypoint(100.0, 0.0, 2.0, 0.5)))
    flight = fly(m, current_ned=(0.0, 0.15), commands={40.0: "pause", 60.0: "resume"}, t_max=80.0)
    assert flight.outputs[first(flight, "paused")].status.compensation > 0.1  # learning the 17° crab
    k = flight.states.index("active", first(flight, "paused"))
    before, after = flight.outputs[k - 1].status.compensation, flight.outputs[k].status.compensation
    assert abs(after - before) < 0.01

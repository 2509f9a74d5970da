"""The SDV flown by heading alone (sdv_heading) under the planner's LOS / ILOS / ALOS in a 2 ft/s beam current.

Full nonlinear 6-DOF NPS AUV II (tests/sdv_closed_loop.py), u = 6 ft/s through the water, depth
10 m. Mission: 60 L north, 60 L east, 60 L south from the origin (L = 17.4 ft = 5.30 m), then 20 L
east (so the south leg ends at a way-point passed, not at the final capture circle, which LOS's
stand-off can miss); current 2 ft/s toward the east: across the north leg (pushed right) and the
south leg (pushed left, the reversal flips the side), along the east legs. Lookahead Δ = 2 L.

Plain LOS settles where its LOS angle equals the crab angle asin(V_c/U) = 19.47°:
e_ss = Δ·tan(asin(V_c/U)) = 0.354 Δ (3.75 m at Δ = 2 L, 5.62 m at 3 L), a kinematic figure the
vehicle's dynamics do not enter. ILOS (κ = 0.5) and ALOS (γ = 0.005 rad/s per m; both give the
integrator ≈ 0.005 rad/s per metre of error at Δ = 2 L) learn the crab angle and bring the
cross-track on the steady part of the beam legs (their last 20 L) below 0.05 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from sdv_closed_loop import FT, SDV, L, U, initial_state, nonlinear_run

from auv_common.nav_types import NavState, Reference
from auv_guidance.heading_laws import GuidanceConfig, steady_los_offset
from auv_guidance.mission import Mission, Waypoint
from auv_guidance.tracker import WaypointTracker

pytestmark = pytest.mark.validation

CURRENT_EAST = 2.0 * FT  # m/s
LEG = 60 * L * FT  # m
STEADY = 20 * L * FT  # the leg's last metres where the cross-track is measured
START = np.array([0.0, 0.0, 10.0])
GAINS = {"ilos": {"integral_gain": 0.5}, "alos": {"adaptation_gain": 0.005}, "los": {}}
BEAM_LEGS = {0: +1.0, 2: -1.0}  # leg index: side the current pushes the vehicle (+ = right of the track)


def long_legs(law: str, lookahead: float) -> Mission:
    wps = [(LEG, 0.0), (LEG, LEG), (0.0, LEG), (0.0, LEG + STEADY)]
    return Mission(name="sdv_beam_current", waypoints=tuple(Waypoint(n, e, 10.0, U * FT) for n, e in wps),
                   acceptance_radius=3.0, lookahead=lookahead, switching="acceptance",
                   guidance=GuidanceConfig(law=law, **GAINS[law]))


def fly(law: str, lookahead: float = 2 * L * FT, known_current: bool = False):
    """Fly the mission; returns the run, the guidance and the compensation angle the law had at each step.

    known_current: the state carries the true current (NavState.current_ned, as the estimator's with a
    water-track DVL), which ILOS and ALOS feed forward."""
    guidance = WaypointTracker(long_legs(law, lookahead), START, SDV)
    compensation: list[float] = []
    current = np.array([0.0, CURRENT_EAST, 0.0])

    def guide(t: float, state: NavState) -> tuple[Reference, int]:
        if known_current:
            state = dataclasses.replace(state, current_ned=current)
        out = guidance.update(t, state)
        compensation.append(out.status.compensation)
        return out.reference, guidance.leg_index

    duration = (3 * LEG + STEADY) / (U * FT) + 200.0
    run = nonlinear_run("sdv_heading", {}, guide, duration, current_ned=(0.0, CURRENT_EAST, 0.0), guidance=guidance)
    assert run.completed, f"{law}: mission not completed"
    return run, guidance, np.array(compensation[:len(run.t)])


def steady_cross_track(run, guidance, leg: int) -> np.ndarray:
    """Cross-track (m) over the leg's last STEADY metres, short of the capture circle, first pass only."""
    g = guidance.legs[leg]
    pts = run.position[run.leg == leg]
    along = np.array([g.along_track(p) for p in pts])
    mask = (along >= g.length - STEADY) & (np.maximum.accumulate(along) <= g.length - 10.0)
    assert mask.sum() > 100, f"leg {leg}: too few steady samples"
    return np.array([g.cross_track(p) for p in pts[mask]])


@pytest.fixture(scope="module")
def runs() -> dict:
    return {law: fly(law) for law in ("los", "ilos", "alos")}


@pytest.mark.parametrize("lookahead_l", [2, 3])
def test_plain_los_keeps_the_kinematic_offset(runs: dict, lookahead_l: int) -> None:
    delta = lookahead_l * L * FT
    run, guidance, _ = runs["los"] if lookahead_l == 2 else fly("los", delta)
    expected = steady_los_offset(delta, CURRENT_EAST, U * FT)  # Δ·tan(asin(1/3)) = 0.354 Δ
    for leg, side in BEAM_LEGS.items():
        e = steady_cross_track(run, guidance, leg)
        print(f"LOS Δ = {lookahead_l} L, leg {leg}: steady cross-track {np.mean(e):+.3f} m "
              f"({np.mean(e) / (L * FT):+.3f} L), kinematic {side * expected:+.3f} m")
        assert np.mean(e) == pytest.approx(side * expected, rel=0.02)
        assert abs(np.mean(e)) > 0.5 and np.ptp(e) < 0.05  # a steady stand-off, not an oscillation


@pytest.mark.parametrize("law", ["ilos", "alos"])
def test_integral_and_adaptive_los_remove_the_offset(runs: dict, law: str) -> None:
    run, guidance, compensation = runs[law]
    crab = math.asin(CURRENT_EAST / (U * FT))
    for leg, side in BEAM_LEGS.items():
        e = steady_cross_track(run, guidance, leg)
        learned = compensation[run.leg == leg][-1]
        print(f"{law} leg {leg}: steady max |e| {np.max(np.abs(e)):.4f} m ({np.max(np.abs(e)) / (L * FT):.5f} L), "
              f"mean {np.mean(e):+.4f} m, compensation {math.degrees(learned):+.2f}° "
              f"(crab {side * math.degrees(crab):+.2f}°)")
        assert np.max(np.abs(e)) < 0.05
        # what the law learned is the crab angle, turned into the current (left on the north leg)
        assert learned == pytest.approx(side * crab, rel=0.01)
    los_run, los_guidance, _ = runs["los"]
    assert np.max(np.abs(e)) < 0.05 * abs(np.mean(steady_cross_track(los_run, los_guidance, 2)))


def leg_track(run, guidance, leg: int) -> tuple[np.ndarray, np.ndarray]:
    """(along-track, cross-track) in m over a leg, first pass only (until 10 m short of its end)."""
    g = guidance.legs[leg]
    pts = run.position[run.leg == leg]
    along = np.array([g.along_track(p) for p in pts])
    mask = np.maximum.accumulate(along) <= g.length - 10.0
    return along[mask], np.array([g.cross_track(p) for p in pts[mask]])


def settled_along(along: np.ndarray, e: np.ndarray, limit: float) -> float:
    """Along-track distance after which |e| stays within limit (m)."""
    out = np.nonzero(np.abs(e) > limit)[0]
    return float(along[out[-1] + 1]) if len(out) else float(along[0])


@pytest.mark.parametrize("law", ["ilos", "alos"])
def test_a_known_current_fed_forward_holds_the_beam_legs_from_their_start(runs: dict, law: str) -> None:
    """The crab angle asin(V_c/U) fed forward (the state's current_ned, here the true one): the first leg
    is never pushed off, and after the 180° of turns onto the south leg the track is regained sooner,
    since the integrator (frozen outside its 5 m corridor) no longer has to learn the crab first."""
    run, guidance, compensation = fly(law, known_current=True)
    learned_run, learned_guidance, _ = runs[law]
    crab = math.asin(CURRENT_EAST / (U * FT))
    (_, fed0), (_, learned0) = leg_track(run, guidance, 0), leg_track(learned_run, learned_guidance, 0)
    fed2 = settled_along(*leg_track(run, guidance, 2), 1.0) / (L * FT)
    learned2 = settled_along(*leg_track(learned_run, learned_guidance, 2), 1.0) / (L * FT)
    print(f"{law}: first leg max |e| fed forward {np.max(np.abs(fed0)):.3f} m, learned "
          f"{np.max(np.abs(learned0)):.3f} m; south leg within 1 m from {fed2:.1f} L (learned {learned2:.1f} L)")
    # the heading loop still needs seconds to turn onto the crab heading while the current pushes
    assert np.max(np.abs(fed0)) < 0.5 * np.max(np.abs(learned0))
    assert fed2 < 0.8 * learned2
    for leg, side in BEAM_LEGS.items():
        assert np.max(np.abs(steady_cross_track(run, guidance, leg))) < 0.05
        assert compensation[run.leg == leg][-1] == pytest.approx(side * crab, rel=0.01)


def heading_step_run(yaw0: float, yaw_ref: float, current=(0.0, 0.0, 0.0), duration: float = 80.0):
    def guide(t: float, _state: NavState) -> tuple[Reference, int]:
        return Reference(position_ned=START.copy(), yaw=yaw0 if t < 5.0 else yaw_ref,
                         velocity_body=np.array([U * FT, 0.0, 0.0])), 0

    return nonlinear_run("sdv_heading", {}, guide, duration, current_ned=current, x0=initial_state(yaw0))


@pytest.mark.parametrize(("yaw0_deg", "yaw_ref_deg"), [(0.0, 45.0), (170.0, -170.0), (0.0, -120.0)])
def test_heading_law_tracks_a_step_without_steady_error(yaw0_deg: float, yaw_ref_deg: float) -> None:
    """Still water: a 45° step, a 20° step across ±180° (the short way) and a 120° step to port."""
    yaw_ref = math.radians(yaw_ref_deg)
    run = heading_step_run(math.radians(yaw0_deg), yaw_ref)
    error = np.degrees([math.remainder(y - yaw_ref, 2 * math.pi) for y in run.yaw])
    after = run.t >= 5.0
    step = math.remainder(yaw_ref - math.radians(yaw0_deg), 2 * math.pi)
    overshoot = max(0.0, float(np.max(np.sign(step) * error[after])))
    settled = float(run.t[after][np.nonzero(np.abs(error[after]) > 1.0)[0][-1]]) - 5.0
    print(f"heading step {yaw0_deg:g}° -> {yaw_ref_deg:g}°: overshoot {overshoot:.2f}°, "
          f"within 1° after {settled:.1f} s, final error {error[-1]:+.4f}°")
    assert np.max(np.abs(error[run.t >= run.t[-1] - 20.0])) < 0.05  # no steady error
    # the short way: the error never grows beyond the step (the long way round would pass ±180°)
    assert np.max(np.abs(error[after])) <= abs(math.degrees(step)) + 0.5 and overshoot < 10.0
    assert abs(run.rudder[-1]) < 1e-3


def test_heading_law_holds_heading_in_a_beam_current() -> None:
    """A uniform current makes no yaw moment: the heading still settles without error, the vehicle crabs."""
    run = heading_step_run(0.0, math.radians(30.0), current=(0.0, CURRENT_EAST, 0.0))
    error = np.degrees([math.remainder(y - math.radians(30.0), 2 * math.pi) for y in run.yaw])
    assert np.max(np.abs(error[run.t >= run.t[-1] - 20.0])) < 0.05
    north, east = run.position[-1, :2] - run.position[-100, :2]
    water = U * FT  # the rpm loop's speed through the water
    expected = math.atan2(water * math.sin(math.radians(30.0)) + CURRENT_EAST, water * math.cos(math.radians(30.0)))
    print(f"heading 30° in the current: course over ground {math.degrees(math.atan2(east, north)):.2f}°, "
          f"kinematic {math.degrees(expected):.2f}°")
    assert math.atan2(east, north) == pytest.approx(expected, abs=math.radians(0.5))  # set east by the current


def test_heading_design_places_the_poles_and_reaches_the_rudder_exactly() -> None:
    """Gains come from the vehicle file: eig(A − bK) = {0, poles} on [ψ, v, r], sᵀb = −‖b‖; the law's
    rudder survives the wrench round trip through the actuation's inversion."""
    from auv_control.laws.heading_sliding_mode import heading_gains
    from auv_control.laws.sliding_mode_design import design_model

    gains = heading_gains(design_model(SDV), U, (-0.35, -0.36))
    A, b = design_model(SDV).matrices(U)
    closed = A[:3, :3] + np.outer(b[:3], gains.k)  # δ = k·x: A + b k
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(closed).real), [-0.36, -0.35, 0.0], atol=1e-9)
    assert gains.s @ b[:3] == pytest.approx(-np.linalg.norm(b[:3]))
    np.testing.assert_allclose(gains.s @ closed, 0.0, atol=1e-9)  # σ is the zero mode: moved by k_n alone
    run = heading_step_run(0.0, math.radians(60.0), duration=30.0)
    assert np.max(np.abs(run.rudder - run.law_rudder)) < 1e-9
    assert np.max(np.abs(run.rudder)) == pytest.approx(SDV.fin_limits[0])  # the step saturates the rudder


def test_heading_law_refuses_what_it_cannot_fly() -> None:
    from auv_common.vehicle import load_vehicle
    from auv_control.laws import InvalidControlParamsError, make_control_law

    with pytest.raises(ValueError, match="thruster vehicle"):
        make_control_law("sdv_heading", {}, load_vehicle("ibubble"))
    with pytest.raises(ValueError, match="no vehicle description"):
        make_control_law("sdv_heading", {}, None)
    with pytest.raises(InvalidControlParamsError, match="design speed|out of range"):
        make_control_law("sdv_heading", {"design.speed": 0.0}, SDV)
    with pytest.raises(InvalidControlParamsError, match="heading.pole1"):
        make_control_law("sdv_heading", {"heading.pole1": 1.0}, SDV)

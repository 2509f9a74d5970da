"""Heading laws in a beam current on the kinematic model of the guidance tests: LOS offset, ILOS/ALOS none.

Plain LOS in a beam current c at water speed U settles at e_ss = Δ·tan(asin(c/U)) (0.943 m for
Δ = 3 m, c = 0.15 m/s, U = 0.5 m/s); ILOS and ALOS integrate it away. Long legs (120 m) so the
steady state is reached; a reversal flips the current's side, an along-track leg has none.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from test_guidance_simulation import fly

from auv_guidance.heading_laws import (
    GuidanceConfig,
    HeadingLaw,
    flight_path_angle,
    lookahead,
    pitch_reference,
    steady_los_offset,
)
from auv_guidance.mission import Mission, Waypoint
from auv_guidance.track import Leg

pytestmark = pytest.mark.unit

CURRENT_EAST = 0.15  # m/s, toward the east: across the north and south legs
SPEED = 0.5
DELTA = 3.0


def long_legs(law: str, **guidance) -> Mission:
    """Dive at the origin, 120 m north, 120 m east (current along), 120 m south (current from the other side)."""
    wps = [(0.0, 0.0), (120.0, 0.0), (120.0, 120.0), (0.0, 120.0)]
    return Mission(
        name="long_legs", waypoints=tuple(Waypoint(n, e, 2.0, SPEED) for n, e in wps), acceptance_radius=0.75,
        lookahead=DELTA, switching="acceptance", depth_acceptance=0.3, slow_down_distance=2.0,
        guidance=GuidanceConfig(law=law, **guidance),
    )


def tail_cross_track(run, leg: int, last: float = 40.0) -> np.ndarray:
    """Cross-track errors on the last `last` metres of a leg (the steady part)."""
    g = run.guidance.legs[leg]
    mask = run.leg_index == leg
    errors = [g.cross_track(p) for p in run.positions[mask] if g.length - last <= g.along_track(p) <= g.length - 2.0]
    return np.array(errors)


@pytest.fixture(scope="module")
def runs() -> dict:
    return {law: fly(long_legs(law), current_ned=(0.0, CURRENT_EAST), t_max=1500.0) for law in ("los", "ilos", "alos")}


def test_plain_los_keeps_the_predicted_steady_offset(runs: dict) -> None:
    expected = steady_los_offset(DELTA, CURRENT_EAST, SPEED)  # 0.943 m
    north, south = tail_cross_track(runs["los"], 1), tail_cross_track(runs["los"], 3)
    print(f"LOS steady offset: north {np.mean(north):.3f} m, south {np.mean(south):.3f} m, predicted {expected:.3f}")
    # pushed east: right of the northbound track (+), left of the southbound one (−)
    assert np.mean(north) == pytest.approx(expected, rel=0.03)
    assert np.mean(south) == pytest.approx(-expected, rel=0.03)
    assert np.ptp(north) < 0.02  # steady, not oscillating
    assert abs(np.mean(tail_cross_track(runs["los"], 2))) < 0.02  # current along the track: no offset


@pytest.mark.parametrize("law", ["ilos", "alos"])
def test_integral_and_adaptive_los_remove_the_offset(runs: dict, law: str) -> None:
    run = runs[law]
    assert run.completed_at is not None
    for leg in (1, 2, 3):
        e = tail_cross_track(run, leg)
        print(f"{law} leg {leg}: max |e| {np.max(np.abs(e)):.4f} m on the last 40 m")
        assert np.max(np.abs(e)) < 0.05
    # the compensation the law learned is the crab angle asin(c/U) = 17.46°, of the right sign:
    crab = math.asin(CURRENT_EAST / SPEED)
    north_end = [o.status.compensation for o, i in zip(run.outputs, run.leg_index, strict=True) if i == 1][-1]
    south_end = [o.status.compensation for o, i in zip(run.outputs, run.leg_index, strict=True) if i == 3][-1]
    assert north_end == pytest.approx(crab, rel=0.05)  # heading turned left (west) into the current
    assert south_end == pytest.approx(-crab, rel=0.05)


def test_still_water_is_unchanged_by_the_integrating_laws() -> None:
    for law in ("ilos", "alos"):
        run = fly(long_legs(law), t_max=1500.0)
        for leg in (1, 2, 3):
            assert np.max(np.abs(tail_cross_track(run, leg))) < 0.01


def test_anti_windup_projection_and_corridor() -> None:
    for law in ("ilos", "alos"):
        config = GuidanceConfig(law=law, max_compensation=math.radians(20.0), corridor=2.0, integral_gain=0.5,
                                adaptation_gain=0.05)
        h = HeadingLaw(config)
        for _ in range(5000):  # a current the vehicle can never beat: the estimate stays on the bound
            h.heading(0.0, 1.0, DELTA, 0.1)
        assert h.compensation_angle(DELTA) == pytest.approx(math.radians(20.0), rel=1e-6)
        frozen = h.compensation_angle(DELTA)
        for _ in range(100):  # outside the corridor (a turn overshoot): no integration
            h.heading(0.0, -3.0, DELTA, 0.1)
        assert h.compensation_angle(DELTA) == frozen
        h.reset()
        assert h.compensation_angle(DELTA) == 0.0
    plain = HeadingLaw(GuidanceConfig(law="los"))
    assert plain.heading(0.0, DELTA, DELTA, 0.1) == pytest.approx(-math.pi / 4)


def test_lookahead_scales_with_speed_within_bounds() -> None:
    fixed = GuidanceConfig()
    assert lookahead(fixed, 3.0, 1.5) == 3.0
    scaled = GuidanceConfig(lookahead_time=8.0, lookahead_max=10.0)
    assert lookahead(scaled, 3.0, 0.2) == 3.0  # 1.6 m < Δ_min
    assert lookahead(scaled, 3.0, 0.5) == pytest.approx(4.0)
    assert lookahead(scaled, 3.0, 2.0) == 10.0  # capped
    # faster legs with a longer lookahead: a larger steady LOS offset (Δ·tan(asin(c/U)) with Δ = 4 m)
    m = long_legs("los", lookahead_time=8.0, lookahead_max=10.0)
    run = fly(m, current_ned=(0.0, CURRENT_EAST), t_max=1500.0)
    assert np.mean(tail_cross_track(run, 1)) == pytest.approx(steady_los_offset(4.0, CURRENT_EAST, SPEED), rel=0.03)


def test_pitch_reference_for_vehicles_that_dive_by_pitch() -> None:
    descent = Leg(np.array([0.0, 0.0, 2.0]), np.array([20.0, 0.0, 4.0]))  # 2 m down over 20 m
    gamma = flight_path_angle(descent)
    assert gamma == pytest.approx(-math.atan(0.1))  # descending: nose down
    on_glide = np.array([10.0, 0.0, 3.0])
    assert pitch_reference(descent, on_glide, 5.0, math.radians(30)) == pytest.approx(gamma)
    too_deep = np.array([10.0, 0.0, 4.0])  # 1 m below the glide: nose up relative to it
    assert pitch_reference(descent, too_deep, 5.0, math.radians(30)) == pytest.approx(gamma + math.atan(0.2))
    far_above = np.array([10.0, 0.0, -50.0])
    assert pitch_reference(descent, far_above, 5.0, math.radians(30)) == pytest.approx(-math.radians(30))
    # a mission flown with vertical: pitch publishes the reference; glide (the default) does not
    m = long_legs("los", vertical="pitch")
    out = fly(dataclasses.replace(m), t_max=30.0).outputs
    assert all(o.pitch is not None and abs(o.pitch) <= math.radians(30.0) + 1e-12 for o in out)
    assert fly(long_legs("los"), t_max=5.0).outputs[0].pitch is None

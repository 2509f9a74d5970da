"""The SDV laws take the estimator's water current through their input (NavState.current_ned).

Chism's laws (Chism 1990 §1.5) use u, v, r through the water and, for the current laws, v_c across the
leg. With the estimate in the state, every SDV law subtracts it from the over-ground velocity, and
the compensation / DEC / modified DEC laws take v_c from it, so the DEC law with an estimate C is
the compensation law with perfect knowledge C flown on the velocity through the water (the thesis's
eq. 5.1 set-up). Without an estimate (current_ned None) each law keeps its own current: the
compensation law's parameter, the DEC laws' observer (stepped either way, so it is the fallback).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import FT, SDV

from auv_common.nav_types import NavState, Reference
from auv_common.rotations import quaternion_from_euler, rotation_matrix
from auv_control.laws import make_control_law
from auv_control.laws.cross_track_sliding_mode import leg_measurement, velocity_through_water
from auv_control.laws.steering_predictor import CrossTrackPredictor

pytestmark = pytest.mark.unit

CURRENT = np.array([0.0, 2.0 * FT, 0.0])  # NED m/s: Chism's 2 ft/s toward east
COURSE = math.pi / 4


def _states(n: int = 40, seed: int = 3) -> list[NavState]:
    """Random SDV states near a 45° leg, each carrying the current estimate."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        yaw = COURSE + rng.normal(0.0, 0.3)
        out.append(NavState(position_ned=np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), 10.0]),
                            quaternion=quaternion_from_euler(0.0, rng.normal(0.0, 0.05), yaw),
                            velocity_body=np.array([rng.uniform(1.5, 2.2), rng.normal(0, 0.3), 0.0, 0.0,
                                                    rng.normal(0, 0.02), rng.normal(0, 0.05)]),
                            current_ned=CURRENT.copy()))
    return out


def _through_water(state: NavState) -> NavState:
    """The same state with its velocity through the water and no estimate (what perfect knowledge flies on)."""
    nu = np.array(state.velocity_body, dtype=float)
    nu[:3] -= rotation_matrix(state.quaternion).T @ CURRENT
    return NavState(state.position_ned.copy(), state.quaternion.copy(), nu, None)


REF = Reference(position_ned=np.array([0.0, 0.0, 10.0]), yaw=COURSE, velocity_body=np.array([1.83, 0.0, 0.0]),
                course=COURSE)


def test_velocity_through_water_subtracts_the_estimate_in_body_axes() -> None:
    state = _states(1)[0]
    nu = velocity_through_water(state)
    # the hull's velocity relative to the water, rotated back to NED, plus the current is the ground velocity
    ground = rotation_matrix(state.quaternion) @ state.velocity_body[:3]
    assert rotation_matrix(state.quaternion) @ nu[:3] + CURRENT == pytest.approx(ground, abs=1e-12)
    assert nu[3:] == pytest.approx(state.velocity_body[3:], abs=0.0)
    meas, _ = leg_measurement(state, REF)
    # v_c across the 45° leg: 2 cos 45° = 1.4142 ft/s (notes §4.1)
    assert meas.cross_current() == pytest.approx(2.0 * math.cos(COURSE), rel=1e-12)
    none = NavState(state.position_ned, state.quaternion, state.velocity_body, None)
    assert velocity_through_water(none) == pytest.approx(state.velocity_body, abs=0.0)
    assert leg_measurement(none, REF)[0].cross_current() is None


@pytest.mark.parametrize("law_name", ["sdv_dec", "sdv_compensation"])
def test_current_law_with_the_estimate_is_the_perfect_knowledge_law(law_name: str) -> None:
    with_estimate = make_control_law(law_name, {}, SDV)
    known = make_control_law("sdv_compensation", {"current.north": 0.0, "current.east": float(CURRENT[1])}, SDV)
    worst = 0.0
    for state in _states():
        with_estimate.compute(state, REF, 0.1)
        known.compute(_through_water(state), REF, 0.1)
        worst = max(worst, abs(with_estimate.last["rudder"] - known.last["rudder"]))
        assert with_estimate.last["current_estimate"] == pytest.approx(2.0 * FT * math.cos(COURSE), rel=1e-9)
    assert worst <= 1e-12
    assert known.last["rudder"] != 0.0


def test_dec_falls_back_on_its_observer_without_an_estimate() -> None:
    """A fresh DEC law's observer starts at v_c = 0: without the estimate it flies that (the thesis's DEC start);
    with it, the current term of σ is there from the first step, and the rudders differ."""
    state = _states(1, seed=5)[0]
    bare = NavState(state.position_ned, state.quaternion, state.velocity_body, None)
    fallback = make_control_law("sdv_dec", {}, SDV)
    fallback.compute(bare, REF, 0.1)
    assert fallback.last["current_estimate"] == pytest.approx(0.0, abs=1e-9)
    fed = make_control_law("sdv_dec", {}, SDV)
    fed.compute(state, REF, 0.1)
    assert fed.last["current_estimate"] == pytest.approx(2.0 * FT * math.cos(COURSE), rel=1e-9)
    assert abs(fed.last["sigma"] - fallback.last["sigma"]) > 0.01
    # after steps with the estimate, a step without it is the observer's again (it kept running)
    for s in _states(20, seed=6):
        fed.compute(s, REF, 0.1)
    observer = fed.steering.observer.estimates(leg_measurement(bare, REF)[0])[1] * FT
    fed.compute(bare, REF, 0.1)
    assert abs(observer) > 0.05  # it learnt a current meanwhile (m/s), which is what it now flies
    assert fed.last["current_estimate"] == pytest.approx(observer, rel=1e-12)


def test_leading_track_predictor_takes_the_estimate_as_the_law_does() -> None:
    """DR99 of the next leg with the estimate = the compensation law's rudder on that leg (through the water)."""
    upcoming = Reference(position_ned=np.array([0.0, 0.0, 10.0]), yaw=math.pi / 2, velocity_body=REF.velocity_body,
                         course=math.pi / 2)
    predictor = CrossTrackPredictor("sdv_dec", {}, SDV)
    known = make_control_law("sdv_compensation", {"current.east": float(CURRENT[1])}, SDV)
    for state in _states(10, seed=8):
        known.steering.reset()
        expected = known.steering.command(leg_measurement(_through_water(state), upcoming)[0])[0]
        assert predictor.rudder(state, REF, upcoming) == pytest.approx(expected, abs=1e-12)

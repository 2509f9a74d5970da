"""The SDV law's actuator values survive the wrench interface, and its depth and speed loops fly.

Path of a rudder angle in the graph: law -> FRD wrench -> WrenchStamped (FLU) -> actuation node
-> FinAllocator at the surge speed of the same odometry -> rudder command (before the servo lag).
The law writes N = c_N u|u| δ with the actuation's own fin coefficients, so the inversion must
return δ to rounding (the issue asks ≤ 1e-9 rad), whatever the speed, sign or saturation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import FT, SDV, fixed_leg, initial_state, nonlinear_run

from auv_common.nav_types import NavState, Reference
from auv_common.ros.conversions import (
    leg_to_path,
    nav_state_to_odometry,
    odometry_to_reference,
    reference_to_odometry,
    wrench_from_msg,
    wrench_to_msg,
)
from auv_common.rotations import quaternion_from_euler
from auv_control.fins_propeller_actuation import FinsPropellerActuation
from auv_control.laws import make_control_law

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("law_name", ["sdv_plain", "sdv_integral", "sdv_dec", "sdv_modified_dec"])
def test_law_rudder_reaches_the_rudder_exactly(law_name: str) -> None:
    rng = np.random.default_rng(7)
    law = make_control_law(law_name, {"steering.rudder_lag": 0.0}, SDV)
    actuation = FinsPropellerActuation.from_params(SDV, 0.1)
    worst = {"rudder": 0.0, "stern_planes": 0.0, "rpm": 0.0}
    saturated = 0
    for _ in range(300):
        u = rng.uniform(0.6, 2.6)
        state = NavState(position_ned=np.array([rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 20)]),
                         quaternion=quaternion_from_euler(0.0, rng.uniform(-0.3, 0.3), rng.uniform(-math.pi, math.pi)),
                         velocity_body=np.array([u, rng.normal(0, 0.2), rng.normal(0, 0.1), 0.0,
                                                 rng.normal(0, 0.05), rng.normal(0, 0.1)]))
        ref = Reference(position_ned=np.array([0.0, 0.0, 10.0]), yaw=0.0, velocity_body=np.array([1.8, 0, 0]),
                        course=rng.uniform(-math.pi, math.pi))
        leg = (ref.position_ned, ref.position_ned + 50.0 * np.array([math.cos(ref.course), math.sin(ref.course), 0]))
        ref = odometry_to_reference(reference_to_odometry(ref, 0), leg_to_path(leg, 0))  # as the controller gets it
        tau = wrench_from_msg(wrench_to_msg(law.compute(state, ref, 0.1), 0))
        surge = nav_state_to_odometry(state, 0).twist.twist.linear.x  # what the actuation node reads
        fins = actuation.fin_allocator.allocate(tau, surge)
        rpm = actuation.propeller_allocator.allocate(float(tau[0]), surge).rpm
        worst["rudder"] = max(worst["rudder"], abs(fins.angles[0] - law.last["rudder"]))
        worst["stern_planes"] = max(worst["stern_planes"], abs(fins.angles[1] - law.last["stern_planes"]))
        worst["rpm"] = max(worst["rpm"], abs(rpm - law.last["rpm"]))
        assert fins.angles[2] == pytest.approx(-fins.angles[1], abs=1e-12)  # bow planes follow
        saturated += abs(law.last["rudder"]) >= 0.4
    assert worst["rudder"] <= 1e-9 and worst["stern_planes"] <= 1e-9
    assert worst["rpm"] <= 1e-6
    assert saturated > 10  # the clamp was exercised too
    print(f"{law_name}: worst rudder error {worst['rudder']:.1e} rad, planes {worst['stern_planes']:.1e} rad, "
          f"rpm {worst['rpm']:.1e}")


def test_the_course_travels_on_the_leg_and_the_reference_carries_none() -> None:
    for course in (-math.pi + 1e-3, -1.0, 0.0, 0.7, math.pi):
        ref = Reference(position_ned=np.array([1.0, 2.0, 3.0]), yaw=0.2, course=course)
        leg = (np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 3.0]) + 40.0 * np.array([math.cos(course),
                                                                                        math.sin(course), 0.5]))
        odom = reference_to_odometry(ref, 5)
        assert (odom.twist.twist.angular.x, odom.twist.twist.angular.y) == (0.0, 0.0)  # nothing smuggled
        assert odometry_to_reference(odom).course is None  # without its leg, no course
        back = odometry_to_reference(odom, leg_to_path(leg, 5))
        assert math.isclose(math.remainder(back.course - course, 2 * math.pi), 0.0, abs_tol=1e-12)
        assert back.yaw == pytest.approx(0.2)
    assert odometry_to_reference(reference_to_odometry(Reference(), 0), leg_to_path(None, 0)).course is None


@pytest.mark.parametrize(("start", "target"), [(2.0, 10.0), (20.0, 10.0)])
def test_depth_loop_reaches_the_leg_depth(start: float, target: float) -> None:
    run = nonlinear_run("sdv_dec", {}, fixed_leg(0.0, (0.0, 0.0, target)), 150.0, x0=initial_state(depth=start))
    depth = run.position[:, 2]
    assert np.max(np.abs(depth[-500:] - target)) < 0.05  # last 50 s within 5 cm
    overshoot = (np.max(depth) - target) if target > start else (target - np.min(depth))
    assert overshoot < 0.1 * abs(target - start)
    print(f"depth {start:g} -> {target:g} m: overshoot {overshoot:.2f} m, final {depth[-1]:.3f} m")


def test_depth_loop_sign_is_the_derived_one() -> None:
    """With the plane sign flipped (as an OCR sign slip would) the same loop diverges."""
    law_params = {}
    run = nonlinear_run("sdv_dec", law_params, fixed_leg(0.0, (0.0, 0.0, 10.0)), 60.0, x0=initial_state(depth=9.0))
    assert abs(run.position[-1, 2] - 10.0) < 0.2
    import sdv_closed_loop as loop

    original = loop.make_control_law

    def flipped(name, params, vehicle):
        law = original(name, params, vehicle)
        law.plane_sign = -law.plane_sign
        return law

    loop.make_control_law = flipped
    try:
        bad = nonlinear_run("sdv_dec", law_params, fixed_leg(0.0, (0.0, 0.0, 10.0)), 60.0, x0=initial_state(depth=9.0))
    finally:
        loop.make_control_law = original
    assert abs(bad.position[-1, 2] - 10.0) > 2.0


def test_speed_loop_holds_the_leg_speed_from_rest_and_stops_on_hold() -> None:
    law = make_control_law("sdv_dec", {}, SDV)
    go = Reference(position_ned=np.zeros(3), velocity_body=np.array([6.0 * FT, 0, 0]), course=0.0)
    slow_leg = Reference(position_ned=np.zeros(3), velocity_body=np.array([1.0, 0, 0]), course=0.0)
    stop = Reference(position_ned=np.zeros(3), velocity_body=np.zeros(3))
    at = NavState(velocity_body=np.array([6.0 * FT, 0, 0, 0, 0, 0]))
    law.compute(at, go, 0.1)
    assert law.last["rpm"] == pytest.approx(500.0, rel=1e-9)  # η = 1 at 6 ft/s: thrust = drag
    law.compute(at, slow_leg, 0.1)
    # a 1 m/s leg at 6 ft/s: 500 − K_u sat((1.83 − 1)/w) = 500 − 1153.9 rpm, clamped: the shaft brakes
    assert law.last["rpm"] == -500.0
    law.compute(NavState(velocity_body=np.array([0.2, 0, 0, 0, 0, 0])), go, 0.1)
    assert law.last["rpm"] == 500.0  # far below: full ahead (clamped)
    law.compute(at, stop, 0.1)
    assert law.last["rpm"] < 0.0  # asked to stop: the shaft brakes
    run = nonlinear_run("sdv_dec", {}, fixed_leg(0.0), 120.0, x0=initial_state(speed=0.0))
    speed = np.hypot(*np.diff(run.position[:, :2], axis=0).T) / 0.1
    assert speed[-1] == pytest.approx(6.0 * FT, rel=0.01)

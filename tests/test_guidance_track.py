"""Leg geometry: along/cross-track in every quadrant, right of the course positive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_guidance.track import Leg

pytestmark = pytest.mark.unit


def test_north_leg() -> None:
    leg = Leg(np.array([0.0, 0.0, 1.0]), np.array([10.0, 0.0, 3.0]))
    assert leg.course == pytest.approx(0.0)
    assert leg.length == pytest.approx(10.0)
    p = np.array([4.0, 2.0, 0.0])  # 2 m east = right of a northbound track
    assert leg.along_track(p) == pytest.approx(4.0)
    assert leg.cross_track(p) == pytest.approx(2.0)
    assert leg.cross_track(np.array([4.0, -2.0, 0.0])) == pytest.approx(-2.0)
    assert leg.to_go(p) == pytest.approx(6.0)


def test_west_leg() -> None:
    leg = Leg(np.array([5.0, 5.0, 2.0]), np.array([5.0, -5.0, 2.0]))
    assert leg.course == pytest.approx(-math.pi / 2)
    p = np.array([7.0, 2.0, 2.0])  # 3 m along (westward), 2 m north = right of a westbound track
    assert leg.along_track(p) == pytest.approx(3.0)
    assert leg.cross_track(p) == pytest.approx(2.0)
    assert leg.cross_track(np.array([3.0, 2.0, 2.0])) == pytest.approx(-2.0)


def test_south_leg() -> None:
    leg = Leg(np.zeros(3), np.array([-10.0, 0.0, 0.0]))
    assert abs(leg.course) == pytest.approx(math.pi)
    p = np.array([-4.0, -1.0, 0.0])  # west = right of a southbound track
    assert leg.along_track(p) == pytest.approx(4.0)
    assert leg.cross_track(p) == pytest.approx(1.0)
    assert leg.cross_track(np.array([-4.0, 1.0, 0.0])) == pytest.approx(-1.0)


def test_diagonal_leg_and_behind_the_start() -> None:
    leg = Leg(np.array([1.0, 1.0, 0.0]), np.array([-2.0, 4.0, 0.0]))  # south-east, course 135°
    assert leg.course == pytest.approx(math.radians(135.0))
    assert leg.length == pytest.approx(3.0 * math.sqrt(2.0))
    behind = np.array([2.0, 0.0, 0.0])  # one step back along the leg's line
    assert leg.along_track(behind) == pytest.approx(-math.sqrt(2.0))
    assert leg.cross_track(behind) == pytest.approx(0.0, abs=1e-12)
    right = np.array([-1.0, 1.0, 0.0])  # south-west of the start = right of a south-east course
    assert leg.cross_track(right) > 0.0


def test_geometry_is_consistent_with_the_frame_vectors() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        a, b, p = rng.normal(size=3) * 10, rng.normal(size=3) * 10, rng.normal(size=3) * 10
        leg = Leg(a, b)
        x, e = leg.along_track(p), leg.cross_track(p)
        rebuilt = a[:2] + x * leg.direction + e * leg.normal
        np.testing.assert_allclose(rebuilt, p[:2], atol=1e-9)
        # right of the course: the normal is the direction turned +90° (clockwise in NED)
        turned = leg.course + math.pi / 2
        np.testing.assert_allclose(leg.normal, [math.cos(turned), math.sin(turned)], atol=1e-12)


def test_closest_point_clamps_and_interpolates_depth() -> None:
    leg = Leg(np.array([0.0, 0.0, 0.0]), np.array([10.0, 0.0, 2.0]))
    np.testing.assert_allclose(leg.closest_point(np.array([5.0, 3.0, 9.0])), [5.0, 0.0, 1.0])
    np.testing.assert_allclose(leg.closest_point(np.array([-3.0, 1.0, 0.0])), [0.0, 0.0, 0.0])
    np.testing.assert_allclose(leg.closest_point(np.array([14.0, -1.0, 0.0])), [10.0, 0.0, 2.0])
    assert leg.depth_at(2.5) == pytest.approx(0.5)


def test_vertical_leg_is_finite() -> None:
    leg = Leg(np.array([1.0, 2.0, 0.0]), np.array([1.0, 2.0, 2.0]))
    assert leg.length == 0.0
    p = np.array([1.5, 2.0, 0.5])
    assert math.isfinite(leg.along_track(p)) and math.isfinite(leg.cross_track(p))
    np.testing.assert_allclose(leg.closest_point(p), [1.0, 2.0, 2.0])


def test_track_rates() -> None:
    leg = Leg(np.zeros(3), np.array([0.0, 10.0, 0.0]))  # eastbound
    assert leg.along_rate(np.array([0.0, 0.5, 0.0])) == pytest.approx(0.5)
    assert leg.cross_rate(np.array([-0.2, 0.0, 0.0])) == pytest.approx(0.2)  # drifting south = right

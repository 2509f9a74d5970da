"""Disturbance wrench: Song & Arshad eq. (39) in the earth frame, seen from a yawed (and tilted) body."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.rotations import quaternion_from_euler, rotation_matrix
from auv_dynamics.environment import DisturbanceWrench, Signal, Sinusoid

pytestmark = pytest.mark.unit

EQ39 = DisturbanceWrench("ned", (Signal(10.0, (Sinusoid(5.0, 0.1),)), Signal(), Signal()))


@pytest.mark.parametrize(("t", "north"), [(0.0, 10.0), (2.5, 15.0), (5.0, 10.0), (7.5, 5.0), (10.0, 10.0)])
def test_eq39_values_in_the_earth_frame(t: float, north: float) -> None:
    """W = 10 + 5 sin(0.2π t): quarter period 2.5 s, peak 15 N, trough 5 N."""
    np.testing.assert_allclose(EQ39.in_frame(t), [north, 0, 0, 0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, 90.0, -135.0])
def test_north_force_rotates_into_the_body_of_a_yawed_vehicle(yaw_deg: float) -> None:
    """Heading ψ: a north force F is [F cos ψ, -F sin ψ, 0] in FRD (J^T W of the paper)."""
    psi = math.radians(yaw_deg)
    w = EQ39.wrench(2.5, quaternion_from_euler(0.0, 0.0, psi))
    np.testing.assert_allclose(w, [15.0 * math.cos(psi), -15.0 * math.sin(psi), 0, 0, 0, 0], atol=1e-12)


def test_tilted_body_gets_the_full_rotation_of_force_and_moment() -> None:
    dist = DisturbanceWrench("ned", (Signal(1.0), Signal(2.0), Signal(3.0)), (Signal(0.5), Signal(-0.5), Signal(2.0)))
    q = quaternion_from_euler(0.3, -0.2, 1.1)
    R = rotation_matrix(q)
    w = dist.wrench(0.0, q)
    np.testing.assert_allclose(w[:3], R.T @ [1.0, 2.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(w[3:], R.T @ [0.5, -0.5, 2.0], atol=1e-12)
    np.testing.assert_allclose(R @ w[:3], [1.0, 2.0, 3.0], atol=1e-12)  # back in NED it is the given force


def test_body_frame_wrench_ignores_attitude_and_sums_sinusoids() -> None:
    surge = Signal(1.0, (Sinusoid(2.0, 0.5), Sinusoid(1.0, 0.25, math.pi / 2.0)))
    dist = DisturbanceWrench("body", (surge, Signal(), Signal()), (Signal(), Signal(), Signal(-0.3)))
    for t in (0.0, 0.5, 1.0, 3.3):
        expected = 1.0 + 2.0 * math.sin(math.pi * t) + math.cos(0.5 * math.pi * t)
        w = dist.wrench(t, quaternion_from_euler(0.2, 0.1, 2.0))
        np.testing.assert_allclose(w, [expected, 0, 0, 0, 0, -0.3], atol=1e-12)


def test_invalid_wrenches_are_refused() -> None:
    with pytest.raises(ValueError, match="frame"):
        DisturbanceWrench("enu")
    with pytest.raises(ValueError, match="force"):
        DisturbanceWrench("ned", (Signal(), Signal()))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        Signal(math.nan)
    assert DisturbanceWrench().wrench(1.0, [1, 0, 0, 0]).tolist() == [0.0] * 6

"""Attitude helpers: R(q) agrees with the Euler form R_nb(Θ) of the thesis, round trips, composition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_common.frames import quat_multiply
from auv_common.rotations import (
    euler_from_quaternion,
    quaternion_from_euler,
    quaternion_rate,
    rotation_matrix,
    rotation_matrix_from_euler,
    skew,
)

pytestmark = pytest.mark.unit

angles = st.tuples(st.floats(-3.14, 3.14), st.floats(-1.55, 1.55), st.floats(-3.14, 3.14))


@settings(max_examples=200, deadline=None)
@given(angles=angles)
def test_quaternion_rotation_matches_euler_rotation_and_round_trips(angles) -> None:
    q = quaternion_from_euler(*angles)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-14
    R = rotation_matrix(q)
    np.testing.assert_allclose(R, rotation_matrix_from_euler(*angles), atol=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1.0) < 1e-12
    np.testing.assert_allclose(euler_from_quaternion(q), angles, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(a=angles, b=angles)
def test_rotation_of_a_product_is_the_product_of_rotations(a, b) -> None:
    qa, qb = quaternion_from_euler(*a), quaternion_from_euler(*b)
    np.testing.assert_allclose(rotation_matrix(quat_multiply(qa, qb)), rotation_matrix(qa) @ rotation_matrix(qb),
                               atol=1e-12)


def test_known_attitudes() -> None:
    # yaw 90° (heading east): body x points east in NED
    np.testing.assert_allclose(rotation_matrix(quaternion_from_euler(0, 0, math.pi / 2)) @ [1, 0, 0], [0, 1, 0],
                               atol=1e-15)
    # pitch up 30°: body x points north and up (negative D)
    nose = rotation_matrix(quaternion_from_euler(0, math.radians(30), 0)) @ [1, 0, 0]
    np.testing.assert_allclose(nose, [math.cos(math.radians(30)), 0, -0.5], atol=1e-15)
    # rotation_matrix normalises: a scaled quaternion is the same attitude
    q = quaternion_from_euler(0.3, 0.2, 0.1)
    np.testing.assert_allclose(rotation_matrix(3.0 * q), rotation_matrix(q), atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(a=angles, omega=st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_quaternion_rate_is_fossen_t_q_and_matches_rotation_kinematics(a, omega) -> None:
    q = quaternion_from_euler(*a)
    eta, e1, e2, e3 = q
    T_q = 0.5 * np.array([[-e1, -e2, -e3], [eta, -e3, e2], [e3, eta, -e1], [-e2, e1, eta]])
    q_dot = quaternion_rate(q, omega)
    np.testing.assert_allclose(q_dot, T_q @ omega, atol=1e-14)
    # Ṙ = R S(ω): differentiate R(q) numerically along q̇
    h = 1e-6
    R_dot = (rotation_matrix(q + h * q_dot) - rotation_matrix(q - h * q_dot)) / (2 * h)
    np.testing.assert_allclose(R_dot, rotation_matrix(q) @ skew(omega), atol=1e-7)

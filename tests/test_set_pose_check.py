"""The estimator's set_pose checked whole before the filter sees it (auv_estimation/set_pose_check.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_estimation.set_pose_check import set_pose_problem

pytestmark = pytest.mark.unit

GOOD = {"frame_id": "map", "position": (3.0, 4.0, -2.0), "quaternion_xyzw": (0.0, 0.0, 0.0, 1.0),
        "covariance": list(np.diag([0.04, 0.09, 0.01, 1e-4, 1e-4, 4e-4]).ravel())}


def _problem(**changes) -> str:
    return set_pose_problem(**{**GOOD, **changes}, map_frame="map")


def test_a_good_pose_passes() -> None:
    assert _problem() == ""
    q = np.array([0.1, -0.2, 0.3, 0.9])
    assert _problem(quaternion_xyzw=tuple(q / np.linalg.norm(q) * (1 + 5e-4))) == ""  # within the tolerance
    assert _problem(position=(1e6, -1e6, -11_000.0)) == ""  # the bounds themselves
    assert _problem(position=(0.0, 0.0, 0.0)) == ""  # at the surface


def _cov(matrix) -> list[float]:
    return list(np.asarray(matrix, dtype=float).ravel())


@pytest.mark.parametrize(("changes", "field", "why"), [
    ({"quaternion_xyzw": (0.0, 0.0, 0.0, 0.0)}, "pose.pose.orientation", "not a unit quaternion (|q| = 0"),
    ({"quaternion_xyzw": (0.0, 0.0, 0.0, 1.01)}, "pose.pose.orientation", "not a unit quaternion"),
    ({"quaternion_xyzw": (0.0, 0.0, math.nan, 1.0)}, "pose.pose.orientation", "not finite"),
    ({"position": (math.inf, 0.0, -1.0)}, "pose.pose.position", "not finite"),
    ({"covariance": [0.0] * 36}, "pose.covariance", "not positive definite"),
    ({"covariance": _cov(np.diag([0.04, 0.09, -0.01, 1e-4, 1e-4, 4e-4]))}, "pose.covariance", "not positive definite"),
    ({"covariance": _cov(np.diag([0.04] * 6) + np.triu(np.full((6, 6), 0.01), 1))}, "pose.covariance",
     "not symmetric"),
    ({"covariance": [math.nan] + [0.0] * 35}, "pose.covariance", "not finite"),
    ({"covariance": [1.0] * 9}, "pose.covariance", "9 entries"),
    ({"frame_id": "odom"}, "header.frame_id", "must be 'map'"),
    ({"frame_id": ""}, "header.frame_id", "must be 'map'"),
    ({"position": (2e6, 0.0, -1.0)}, "pose.pose.position.x", "outside"),
    ({"position": (0.0, -1.5e6, -1.0)}, "pose.pose.position.y", "outside"),
    ({"position": (0.0, 0.0, 1.0)}, "pose.pose.position.z", "depth -1 m"),
    ({"position": (0.0, 0.0, -12_000.0)}, "pose.pose.position.z", "depth 12000 m"),
])
def test_a_bad_pose_is_refused_with_the_field_named(changes: dict, field: str, why: str) -> None:
    problem = _problem(**changes)
    assert problem.startswith(f"{field}: "), problem
    assert why in problem, problem

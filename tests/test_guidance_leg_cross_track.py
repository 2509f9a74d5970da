"""Post-run figures: which samples count as straight-leg tracking, and the RMS arithmetic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.accuracy import depth_rms, estimate_errors, position_rms
from auv_guidance.leg_cross_track import cross_track_rms, straight_leg_cross_track
from auv_guidance.track import Leg

pytestmark = pytest.mark.unit

LEGS = [
    Leg(np.zeros(3), np.array([0.0, 0.0, 2.0])),  # leg 0: the dive (vertical)
    Leg(np.array([0.0, 0.0, 2.0]), np.array([10.0, 0.0, 2.0])),  # leg 1: north
    Leg(np.array([10.0, 0.0, 2.0]), np.array([10.0, 10.0, 2.0])),  # leg 2: east
]


def test_only_settled_straight_samples_count() -> None:
    positions = np.array(
        [
            [0.0, 0.3, 1.0],  # leg 0, excluded (approach)
            [1.0, 5.0, 2.0],  # leg 1, along 1 < settle 2: excluded (turn transient)
            [4.0, 0.3, 2.0],  # leg 1, along 4: e = +0.3
            [9.0, -0.4, 2.0],  # leg 1, along 9: e = -0.4
            [10.5, 0.0, 2.0],  # leg 1, along 10.5 > length: excluded (past the end)
            [11.0, 5.0, 2.0],  # leg 2, along 5, 1 m north = left of an eastbound track: e = -1.0
        ]
    )
    legs = np.array([0, 1, 1, 1, 1, 2])
    errors = straight_leg_cross_track(positions, legs, LEGS, settle_distance=2.0)
    np.testing.assert_allclose(errors, [0.3, -0.4, -1.0])
    assert cross_track_rms(positions, legs, LEGS, 2.0) == pytest.approx(math.sqrt((0.09 + 0.16 + 1.0) / 3))
    with_first = straight_leg_cross_track(positions, legs, LEGS, 0.0, include_first_leg=True)
    assert len(with_first) == 4  # leg 0 is vertical: still no cross-track, but sample [1] now counts


def test_empty_selection_is_nan_and_lengths_must_match() -> None:
    assert math.isnan(cross_track_rms(np.zeros((2, 3)), np.array([0, 0]), LEGS, 1.0))
    with pytest.raises(ValueError):
        cross_track_rms(np.zeros((3, 3)), np.array([1, 1]), LEGS, 1.0)


def test_position_and_depth_rms() -> None:
    truth = np.zeros((4, 3))
    est = np.array([[3.0, 4.0, 1.0], [0.0, 0.0, -1.0], [3.0, 4.0, 1.0], [0.0, 0.0, -1.0]])
    assert position_rms(est, truth) == pytest.approx(math.sqrt(25.0 / 2))
    assert position_rms(est, truth, horizontal=False) == pytest.approx(math.sqrt((26.0 + 1.0) / 2))
    assert depth_rms(est, truth) == pytest.approx(1.0)
    assert depth_rms(np.array([1.0, 2.0]), np.array([1.0, 4.0])) == pytest.approx(math.sqrt(2.0))
    with pytest.raises(ValueError):
        position_rms(est, truth[:3])


def test_estimate_errors_of_a_run_without_estimate_are_nan_not_a_crash() -> None:
    """A graph that crashed before the estimator published still gets its summary: no common stamp
    gives zero samples and NaN figures (the (0, 3) arrays once broke reshape(0, -1))."""
    truth = {100: np.array([1.0, 2.0, 3.0]), 200: np.array([1.5, 2.0, 3.0])}
    for estimate in ({}, {300: np.array([0.0, 0.0, 0.0])}):
        errors = estimate_errors(estimate, truth)
        assert errors["samples"] == 0
        assert math.isnan(errors["horizontal_rms"]) and math.isnan(errors["depth_rms"])
    assert estimate_errors({200: np.array([1.5, 2.0, 5.0])}, truth) == {
        "horizontal_rms": 0.0, "depth_rms": pytest.approx(2.0), "samples": 1}

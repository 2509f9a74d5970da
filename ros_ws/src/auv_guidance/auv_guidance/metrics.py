"""Post-run figures of merit from logged arrays (NED, metres): what a run report quotes.

Cross-track RMS is taken on straight-line tracking only, so that a figure measures how well a
leg is held, not how a turn was cut: a sample counts when its along-track position on its own
leg lies in [settle_distance, length], i.e. after the vehicle has had `settle_distance` metres to
settle onto the leg following a way-point switch and before it passes the leg's end. Leg 0 runs
from wherever the vehicle was at mission start (dive, approach) and is left out unless asked for.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_guidance.track import Leg


def straight_leg_cross_track(
    positions_ned: np.ndarray,
    leg_index: np.ndarray,
    legs: Sequence[Leg],
    settle_distance: float,
    include_first_leg: bool = False,
) -> np.ndarray:
    """Cross-track errors (m, + right) of the samples on straight legs, in sample order."""
    positions = np.asarray(positions_ned, dtype=float).reshape(-1, 3)
    indices = np.asarray(leg_index, dtype=int).reshape(-1)
    if len(positions) != len(indices):
        raise ValueError(f"positions ({len(positions)}) and leg_index ({len(indices)}) differ in length")
    errors = []
    for p, i in zip(positions, indices, strict=True):
        if i < 0 or i >= len(legs) or (i == 0 and not include_first_leg):
            continue
        leg = legs[i]
        if leg.length <= 0.0:
            continue
        along = leg.along_track(p)
        if settle_distance <= along <= leg.length:
            errors.append(leg.cross_track(p))
    return np.array(errors, dtype=float)


def cross_track_rms(
    positions_ned: np.ndarray,
    leg_index: np.ndarray,
    legs: Sequence[Leg],
    settle_distance: float,
    include_first_leg: bool = False,
) -> float:
    """RMS cross-track error on straight legs (see module doc); NaN when no sample qualifies."""
    errors = straight_leg_cross_track(positions_ned, leg_index, legs, settle_distance, include_first_leg)
    return _rms(errors)


def position_rms(est: np.ndarray, truth: np.ndarray, horizontal: bool = True) -> float:
    """RMS of the position error norm, horizontal (N, E) or 3-D."""
    error = _paired(est, truth)
    error = error[:, :2] if horizontal else error[:, :3]
    return _rms(np.linalg.norm(error, axis=1))


def depth_rms(est: np.ndarray, truth: np.ndarray) -> float:
    """RMS depth error; accepts (n, 3) positions or (n,) depths."""
    e, t = np.asarray(est, dtype=float), np.asarray(truth, dtype=float)
    if e.ndim == 2:
        e, t = e[:, 2], t[:, 2]
    if e.shape != t.shape:
        raise ValueError(f"shapes differ: {e.shape} vs {t.shape}")
    return _rms(e - t)


def _paired(est: np.ndarray, truth: np.ndarray) -> np.ndarray:
    e = np.asarray(est, dtype=float).reshape(len(est), -1)
    t = np.asarray(truth, dtype=float).reshape(len(truth), -1)
    if e.shape != t.shape:
        raise ValueError(f"shapes differ: {e.shape} vs {t.shape}")
    return e - t


def _rms(values: np.ndarray) -> float:
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan
    return float(math.sqrt(np.mean(values**2)))

"""Post-run figures of merit from logged arrays (NED, metres): what a run report quotes.

Cross-track RMS is taken on straight-line tracking only, so that a figure measures how well a
leg is held, not how a turn was cut: a sample counts when its along-track position on its own
leg lies in [settle_distance, length], i.e. after the vehicle has had `settle_distance` metres to
settle onto the leg following a way-point switch and before it passes the leg's end. Leg 0 runs
from wherever the vehicle was at mission start (dive, approach) and is left out unless asked for.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from auv_common.accuracy import rms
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
    return rms(errors)

"""The report's figures of merit beyond analyse_bag's: tracking and estimator consistency (actuation: actuation.py).

Tracking errors are measured on the ground truth against the leg the planner had active at that
stamp (as analyse_bag does), so guidance and estimation errors are not confused: cross-track is the
signed horizontal distance right of the leg, along-track error is how far the reference point runs
ahead of the vehicle along the leg. Samples are paired by stamp, never interpolated.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auv_bringup.report.series import RunSeries, Track
from auv_common.accuracy import rms
from auv_guidance.track import Leg

ACTIVE = "active"


@dataclass
class Tracking:
    """Per active step: time, active leg, cross-track and along-track error (m), depth error (m)."""

    t: np.ndarray
    leg: np.ndarray
    cross: np.ndarray
    along: np.ndarray
    depth: np.ndarray


def _by_stamp(track: Track) -> dict[float, int]:
    return {round(float(t) * 1e9): i for i, t in enumerate(track.t)}


def tracking(series: RunSeries, legs: Sequence[Leg]) -> Tracking:
    """Cross/along-track and depth errors of the truth at every active step that has truth and reference."""
    truth, reference = _by_stamp(series.truth), _by_stamp(series.reference)
    rows = []
    for t, state, leg in zip(series.status.t, series.status.state, series.status.leg, strict=True):
        key = round(float(t) * 1e9)
        if state != ACTIVE or not 0 <= leg < len(legs) or key not in truth or key not in reference:
            continue
        p = series.truth.position[truth[key]]
        r = series.reference.position[reference[key]]
        segment = legs[leg]
        rows.append((t, leg, segment.cross_track(p), segment.along_track(r) - segment.along_track(p), p[2] - r[2]))
    out = np.array(rows, dtype=float).reshape(len(rows), 5)
    return Tracking(out[:, 0], out[:, 1].astype(int), out[:, 2], out[:, 3], out[:, 4])


def estimator_errors(series: RunSeries) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, estimate - truth NED, estimate 1-sigma NED) at the stamps both topics have."""
    truth = _by_stamp(series.truth)
    rows = [(i, truth[round(float(t) * 1e9)]) for i, t in enumerate(series.estimate.t)
            if round(float(t) * 1e9) in truth]
    est = np.array([i for i, _ in rows], dtype=int)
    tru = np.array([j for _, j in rows], dtype=int)
    return (series.estimate.t[est], series.estimate.position[est] - series.truth.position[tru],
            series.estimate.sigma[est])


def figure(value: float, digits: int = 4) -> float | None:
    """A figure of merit as written: rounded to `digits` decimals, None where it is not finite."""
    return round(float(value), digits) if math.isfinite(value) else None


def extra_metrics(series: RunSeries, legs: Sequence[Leg]) -> dict:
    """The report's own figures (None where the run has no sample for one)."""
    track = tracking(series, legs)
    straight = track.leg >= 1  # leg 0 runs from wherever the vehicle was at mission start (dive, approach)
    out: dict = {
        "cross_track_max_abs": figure(np.max(np.abs(track.cross[straight]))) if straight.any() else None,
        "along_track_rms": figure(rms(track.along[straight])) if straight.any() else None,
        "depth_tracking_rms": figure(rms(track.depth)) if track.t.size else None,
    }
    _t, error, sigma = estimator_errors(series)
    bounded = np.all(sigma > 0.0, axis=1)
    inside = np.all(np.abs(error[bounded]) <= 3.0 * sigma[bounded], axis=1)
    out["estimator_within_3sigma"] = figure(np.mean(inside)) if inside.size else None
    return out

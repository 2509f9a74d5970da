"""Position error figures (pure numpy): the one estimator RMS of the run report and the offline re-run."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np


def rms(values: np.ndarray) -> float:
    """Root mean square; NaN for no values."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan
    return float(math.sqrt(np.mean(values**2)))


def position_rms(est: np.ndarray, truth: np.ndarray, horizontal: bool = True) -> float:
    """RMS of the position error norm, horizontal (N, E) or 3-D."""
    error = _paired(est, truth)
    error = error[:, :2] if horizontal else error[:, :3]
    return rms(np.linalg.norm(error, axis=1))


def depth_rms(est: np.ndarray, truth: np.ndarray) -> float:
    """RMS depth error; accepts (n, 3) positions or (n,) depths."""
    e, t = np.asarray(est, dtype=float), np.asarray(truth, dtype=float)
    if e.ndim == 2:
        e, t = e[:, 2], t[:, 2]
    if e.shape != t.shape:
        raise ValueError(f"shapes differ: {e.shape} vs {t.shape}")
    return rms(e - t)


def estimate_errors(estimate: Mapping[int, np.ndarray], truth: Mapping[int, np.ndarray]) -> dict[str, float]:
    """Horizontal and depth RMS of estimated NED positions against the truth, paired by stamp (ns).

    {'horizontal_rms', 'depth_rms', 'samples'}; with no common stamp, samples is 0 and the RMS NaN.
    """
    stamps = sorted(t for t in truth if t in estimate)
    est = np.array([estimate[t] for t in stamps], dtype=float).reshape(len(stamps), 3)
    tru = np.array([truth[t] for t in stamps], dtype=float).reshape(len(stamps), 3)
    return {"horizontal_rms": position_rms(est, tru, horizontal=True), "depth_rms": depth_rms(est, tru),
            "samples": len(stamps)}


def _rows(values: np.ndarray) -> np.ndarray:
    """(n, k) rows of samples; (n,) becomes (n, 1). An empty (0, k) stays as it is: reshape(0, -1) is undefined."""
    values = np.asarray(values, dtype=float)
    return values.reshape(len(values), -1) if values.ndim != 2 else values


def _paired(est: np.ndarray, truth: np.ndarray) -> np.ndarray:
    e, t = _rows(est), _rows(truth)
    if e.shape != t.shape:
        raise ValueError(f"shapes differ: {e.shape} vs {t.shape}")
    return e - t

"""The published figures' definitions, on plain arrays (no bag, no ROS): what `auv reproduce` measures.

Each function takes the series a bag gives (times in s, positions in m, angles in rad) and returns
one number, defined as the seed documents and the pure-core tests define it, so a figure computed
from a flight can be set beside the published value.
"""

from __future__ import annotations

import math

import numpy as np


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float) -> float:
    """First time after which |y − target| stays within `band` (0: always; inf: not by the end)."""
    outside = np.flatnonzero(np.abs(np.asarray(y, float) - target) > band)
    if outside.size == 0:
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else math.inf


def steady_value(t: np.ndarray, y: np.ndarray, window: float) -> float:
    """Mean of y over the last `window` seconds of the series (a settled offset)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    if t.size == 0:
        return math.nan
    return float(np.mean(y[t >= t[-1] - window]))


def drift_rate(t: np.ndarray, y: np.ndarray, window: float) -> tuple[float, float]:
    """Slope of y (units/s) over the last window and over the one before it: equal for a linear drift."""
    t, y = np.asarray(t, float), np.asarray(y, float)

    def slope(lo: float, hi: float) -> float:
        inside = (t >= lo) & (t <= hi)
        if np.count_nonzero(inside) < 2:
            return math.nan
        return float(np.polyfit(t[inside], y[inside], 1)[0])

    end = float(t[-1])
    return slope(end - window, end), slope(end - 2.0 * window, end - window)


def overshoot_beyond(e: np.ndarray, approach_side: float) -> float:
    """How far a cross-track series goes past the track onto the side opposite `approach_side` (>= 0)."""
    e = np.asarray(e, float)
    if e.size == 0:
        return math.nan
    return max(0.0, float(np.max(-math.copysign(1.0, approach_side) * e)))


def settle_overshoot(y: np.ndarray) -> float:
    """Overshoot of a series returning to 0: the largest excursion past 0 opposite the side it came back from.

    That side is the one of the first sample beyond half the largest |y| (the disturbance's push), and only
    what follows it counts: a start a few cm on the other side (the planner's leg begins at the first fix,
    not at the truth) is where the vehicle was before the push, and a swing across larger than the push
    (the integral law's, Fig. 10) is the overshoot itself, not the side it came from."""
    y = np.asarray(y, float)
    if y.size == 0:
        return math.nan
    push = int(np.flatnonzero(np.abs(y) >= 0.5 * np.max(np.abs(y)))[0])
    return max(0.0, float(np.max(-np.sign(y[push]) * y[push:])))


def reversals(signal: np.ndarray, band: float) -> int:
    """Sign reversals of a signal through a ±band dead zone (a real swing, not noise around zero)."""
    count, side = 0, 0
    for value in np.asarray(signal, float):
        s = 1 if value > band else (-1 if value < -band else 0)
        if s and side and s != side:
            count += 1
        if s:
            side = s
    return count


def rms(x: np.ndarray) -> float:
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x**2))) if x.size else math.nan


def critically_damped_deviation(t: np.ndarray, e: np.ndarray, e0: float, rate: float = 2.0) -> float:
    """max |e − e0 (1 + a t) e^(−a t)| / |e0|: how far an error leaves ë + 2a ė + a² e = 0 (ROC, a = 2)."""
    t, e = np.asarray(t, float), np.asarray(e, float)
    ideal = e0 * (1.0 + rate * t) * np.exp(-rate * t)
    return float(np.max(np.abs(e - ideal)) / abs(e0))


def step_response(t: np.ndarray, y: np.ndarray, target: float, band: float) -> dict[str, float]:
    """Overshoot (% of the step), settling time in a ±band·|target| band and peak rate of a step from 0."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    rate = np.diff(y) / np.diff(t) if t.size > 1 else np.zeros(0)
    return {
        "overshoot_percent": float((np.max(y) - target) / target * 100.0) if target else math.nan,
        "settling_time": settling_time(t, y, target, band * abs(target)),
        "peak_rate": float(np.max(np.abs(rate))) if rate.size else math.nan,
    }


def kinematic_los_offset(lookahead: float, current: float, speed: float) -> float:
    """Plain LOS's steady stand-off in a beam current: Δ tan(asin(V_c / U)) (the crab angle's LOS point)."""
    return lookahead * math.tan(math.asin(current / speed))

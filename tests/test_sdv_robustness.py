"""F7: Chapter VII on the 6-DOF SDV: sensor noise and slow navigation updates (Chism 1990 notes §4.9).

DEC law, u = 6 ft/s, a 2 ft/s current straight across a 45° track (v_c = 2 ft/s), start at the
origin heading north (45° heading error), 10 Hz. Noise: σ = 0.1° on ψ, 0.01 °/s on r, 0.1 ft on
y (Gaussian, on the law's inputs), controller poles −0.25 (×3) and observer poles −0.5 (×3) as
the noise study says. Chatter is counted as rudder sign reversals through a ±1° band over the last
100 s (after the transient), so a reversal is a real swing, not noise around zero.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import FT, L, cross_track_ft, fixed_leg, nonlinear_run

pytestmark = pytest.mark.validation

COURSE = math.pi / 4
CURRENT = (-math.sqrt(2.0) * FT, math.sqrt(2.0) * FT, 0.0)  # 2 ft/s to the right of the track
NOISE = (math.radians(0.1), math.radians(0.01), 0.1 * FT)
NOISE_STUDY = {f"design.pole{i}": -0.25 for i in (1, 2, 3)} | {f"observer.pole{i}": -0.5 for i in (1, 2, 3)}
BAND = math.radians(1.0)


def reversals(rudder: np.ndarray, band: float = BAND) -> int:
    count, side = 0, 0
    for value in rudder:
        s = 1 if value > band else (-1 if value < -band else 0)
        if s and side and s != side:
            count += 1
        if s:
            side = s
    return count


def noisy_run(**params):
    run = nonlinear_run("sdv_dec", {**NOISE_STUDY, "steering.k_n": 2.0, **params}, fixed_leg(COURSE), 300.0,
                        current_ned=CURRENT, noise=NOISE, rng_seed=3)
    return reversals(run.rudder[-1000:]), cross_track_ft(run.position, COURSE)


def test_f7_noise_makes_phi_half_chatter_and_phi_5_or_rudder_lag_suppress_it() -> None:
    clean = nonlinear_run("sdv_dec", {**NOISE_STUDY, "steering.k_n": 2.0}, fixed_leg(COURSE), 300.0,
                          current_ned=CURRENT)
    assert reversals(clean.rudder[-1000:]) == 0
    counts = {}
    for label, params in (("φ = 0.5", {}), ("φ = 5", {"steering.phi": 5.0}),
                          ("T_r = 0.5 s", {"steering.rudder_lag": 0.5})):
        counts[label], y = noisy_run(**params)
        assert np.max(np.abs(y[-1000:])) < 0.01 * L  # the track is kept: y "does not differ significantly"
    print("F7 rudder reversals through ±1° in 100 s: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    assert counts["φ = 0.5"] > 200  # > 2 swings a second: "chattering so that this design cannot be accepted"
    assert counts["φ = 5"] < 0.25 * counts["φ = 0.5"]
    assert counts["T_r = 0.5 s"] < 0.25 * counts["φ = 0.5"]


@pytest.mark.parametrize(("phi", "stable"), [(0.5, False), (5.0, True)])
def test_f7_y_updated_30_times_slower_than_the_step(phi: float, stable: bool) -> None:
    """Figs. 58/60: k_n = 5, nominal design, y (the position fix) held for 30 steps: φ = 0.5 does not
    settle (sustained swings of more than half a ship length), φ = 5 does."""
    run = nonlinear_run("sdv_dec", {"steering.k_n": 5.0, "steering.phi": phi}, fixed_leg(COURSE), 400.0,
                        current_ned=CURRENT, nav_every=30)
    y = cross_track_ft(run.position, COURSE)
    late = float(np.max(np.abs(y[-1000:])))
    every_step = nonlinear_run("sdv_dec", {"steering.k_n": 5.0, "steering.phi": phi}, fixed_leg(COURSE), 400.0,
                               current_ned=CURRENT)
    assert np.max(np.abs(cross_track_ft(every_step.position, COURSE)[-1000:])) < 0.01 * L  # Fig. 55: fine
    print(f"F7 y every 30 steps, φ = {phi:g}: max |y| over the last 100 s {late / L:.3f} L")
    if stable:
        assert late < 0.01 * L
    else:
        assert late > 0.5 * L

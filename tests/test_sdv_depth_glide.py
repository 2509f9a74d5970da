"""The SDV's depth loop holds a glide without lag (issue 24): with the glide feed-forward against the P loop.

On a leg whose depth changes linearly (the reference's depth is the leg's, at the closest point), a
P-only cascade θ_d = k_z (z − z_d) is a type-1 loop (ż ≈ −u θ): it trails the ramp by tan γ / k_z
(γ the leg's glide angle; ż = −u sin θ at zero angle of attack), 0.63 m on sdv_survey_3d's 5 m over
15 L legs at k_z = 0.1 (measured 0.84 m: the pitch loop and the angle of attack add to it). The law's
glide feed-forward θ_ff = −asin(ż_d/u) (depth.glide_time > 0) flies the glide's pitch without an
error. Measured on the 6-DOF model closed loop (tests/sdv_closed_loop.py) flying the shipped mission.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import SDV, mission_guidance, nonlinear_run

from auv_guidance.mission import load_mission, mission_file
from auv_guidance.tracker import WaypointTracker

pytestmark = pytest.mark.validation


def _glide_lag(params: dict) -> tuple[float, float]:
    """(mean depth error, m, +deep) over the last half of each glide leg, and the P loop's predicted lag."""
    guidance = WaypointTracker(load_mission(mission_file("sdv_survey_3d")), np.array([0.0, 0.0, 10.0]), SDV)
    run = nonlinear_run("sdv_dec", params, mission_guidance(guidance), 340.0, guidance=guidance)
    assert run.completed
    errors, slopes = [], []
    for i, leg in enumerate(guidance.legs):
        dz = leg.end[2] - leg.start[2]
        if abs(dz) < 1e-6:
            continue
        slopes.append(abs(dz) / float(np.hypot(*(leg.end[:2] - leg.start[:2]))))
        for p in run.position[run.leg == i]:
            if leg.along_track(p) >= 0.5 * leg.length:
                errors.append(math.copysign(1.0, dz) * (leg.closest_point(p)[2] - p[2]))  # > 0: trailing
    return float(np.mean(errors)), float(np.mean(slopes)) / 0.1


def test_the_glide_feed_forward_holds_the_glide_the_p_loop_trails() -> None:
    p_lag, predicted = _glide_lag({"depth.glide_time": 0.0})
    pi_lag, _ = _glide_lag({})
    print(f"glide depth lag, last half of the legs: P loop {p_lag:.3f} m (tan γ / k_z = {predicted:.3f} m), "
          f"with the feed-forward {pi_lag:.3f} m")
    # tan γ / k_z is the kinematic floor of the P loop's lag (the pitch loop and the hull's angle of
    # attack only add to it): the P loop trails at least that much, with the feed-forward a third of it at most.
    assert p_lag >= predicted
    assert abs(pi_lag) < min(0.3 * p_lag, predicted / 3.0)

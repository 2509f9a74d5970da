"""The inertial filter beyond the tuned case, offline (nav_harness), IMU biases on.

- 150° turns with surge reversal (+0.60 -> -0.69 m/s within about a second, 35 °/s yaw rate):
  the manoeuvre that locked the constant-velocity filter's DVL gate out for 6 s (issue 11).
- A 1 m/s surge step.
- A USBL delay of 1.0 s, fused at its own stamp, against zero delay and against fusing it as fresh.
- A 60 s DVL outage on the survey: the error grows, the covariance covers it, both recover.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, Agility, fly, survey_commands

from auv_common.samples import DvlSample

pytestmark = pytest.mark.validation

AGILE = Agility(tau_yaw=0.6, tau_rate=0.2, max_rate=math.radians(35.0), tau_surge=0.3, max_accel=2.0)


def zigzag(t: float, _truth) -> tuple[float, float, float]:
    """150° heading changes every 20 s, the surge reversing sign at each one; 2 m deep."""
    k = int(t // 20.0)
    surge = 0.0 if t < 5.0 else (0.60 if k % 2 == 0 else -0.69)
    return math.radians(150.0) * (k % 2), surge, 2.0


def surge_step(t: float, _truth) -> tuple[float, float, float]:
    return 0.3, 0.0 if t < 30.0 else 1.0, 2.0


def _check_tracking(run, label: str) -> None:
    m = run.t >= 5.0  # after the first USBL fixes
    error, sigma = run.horizontal_error[m], run.sigma_h[m]
    print(f"\n{label}: max horizontal error {error.max():.3f} m, max error / 3σ {np.max(error / (3 * sigma)):.2f}, "
          f"rejections {run.filter.rejections}")
    assert error.max() <= 0.3
    assert np.all(error <= 3.0 * sigma)


def test_150_degree_turns_with_surge_reversal_are_tracked_within_3_sigma():
    run = fly(zigzag, 120.0, seed=3, agility=AGILE)
    assert run.surge.max() > 0.59 and run.surge.min() < -0.68  # it did reverse, five times
    _check_tracking(run, "150° turns with reversal")
    assert run.filter.counters["dvl"].accepted >= 0.98 * 5 * 120  # the DVL is not gated out


def test_a_1_m_per_s_surge_step_is_tracked_within_3_sigma():
    run = fly(surge_step, 90.0, seed=4, agility=AGILE)
    assert run.surge.max() > 0.99
    _check_tracking(run, "1 m/s surge step")


@pytest.fixture(scope="module")
def delay_runs():
    delayed = {**BIASED_SENSORS, "usbl": {**BIASED_SENSORS["usbl"], "delay": 1.0}}
    return {
        "zero": fly(survey_commands(), 200.0, seed=2),
        "delayed": fly(survey_commands(), 200.0, seed=2, sensors=delayed),
        "as_fresh": fly(survey_commands(), 200.0, seed=2, sensors=delayed, params={"history_window": 0.0}),
    }


def test_a_1_s_usbl_delay_fused_at_its_stamp_is_as_good_as_no_delay_and_fresh_fusion_is_worse(delay_runs):
    rms = {k: r.rms(10.0)[0] for k, r in delay_runs.items()}
    print(f"\nUSBL delay 1 s: horizontal RMS zero delay {rms['zero']:.4f} m, at its stamp {rms['delayed']:.4f} m, "
          f"as fresh {rms['as_fresh']:.4f} m")
    assert abs(rms["delayed"] - rms["zero"]) <= 0.10 * rms["zero"]
    assert rms["as_fresh"] >= 1.5 * rms["zero"]
    assert delay_runs["delayed"].filter.counters["position"].late >= 190
    assert delay_runs["as_fresh"].filter.counters["position"].late_as_fresh >= 190


def test_a_60_s_dvl_outage_grows_the_error_within_3_sigma_and_both_recover_within_30_s():
    start, end = 40.0, 100.0
    run = fly(survey_commands(), 200.0, seed=2, drop=lambda s: isinstance(s, DvlSample) and start <= s.t < end)
    error, sigma = run.horizontal_error, run.sigma_h
    before = run.window(start - 15.0, start)
    during = run.window(start, end)
    after = run.window(end + 25.0, end + 30.0)
    rms = {k: math.sqrt(np.mean(error[m] ** 2)) for k, m in (("before", before), ("during", during),
                                                              ("after", after))}
    print(f"\nDVL outage: error RMS before {rms['before']:.3f} m, during {rms['during']:.3f} m "
          f"(peak {error[during].max():.3f} m), {end + 25:g}-{end + 30:g} s {rms['after']:.3f} m; "
          f"σ before {sigma[before].mean():.3f}, peak {sigma[during].max():.3f}, after {sigma[after].mean():.3f} m")
    assert rms["during"] > 2.0 * rms["before"]
    assert sigma[during].max() > 3.0 * sigma[before].mean()  # the covariance grows honestly
    assert np.all(error[during] <= 3.0 * sigma[during])
    assert rms["after"] <= 2.0 * rms["before"] and rms["after"] <= 0.5 * error[during].max()
    assert sigma[after].mean() <= 2.0 * sigma[before].mean()


def test_the_constant_velocity_filter_loses_the_reversals_and_its_lock_out_breaker_limits_the_damage():
    """Issue 11's symptom, reproduced: with body velocity held constant the DVL is gated out in each
    reversal; breaking the lock-out (default 10 rejections) re-initialises instead of drifting on."""
    runs = {label: fly(zigzag, 120.0, seed=3, agility=AGILE, params={"process_model": "constant_velocity", **extra})
            for label, extra in (("breaker", {}), ("locked", {"lockout_rejections": 1e6}))}
    peak = {k: float(r.horizontal_error[r.t >= 5.0].max()) for k, r in runs.items()}
    print(f"\nconstant-velocity filter on the reversals: peak error {peak['locked']:.2f} m locked out, "
          f"{peak['breaker']:.2f} m with the breaker ({runs['breaker'].filter.counters['dvl'].reinitialised} DVL "
          "re-initialisations)")
    assert peak["locked"] > 3.0  # metres off: what the issue saw
    assert runs["breaker"].filter.counters["dvl"].reinitialised >= 1
    assert peak["breaker"] < 0.5 * peak["locked"]

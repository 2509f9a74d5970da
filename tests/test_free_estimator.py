"""Free-running estimator driver: agrees with the lockstep estimate, never fuses into the past."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from free_streams import STEP_NS, lockstep_estimates, lockstep_order, straight_run, truth

from auv_common.rotations import euler_from_quaternion
from auv_common.samples import DvlSample, UsblSample
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf
from auv_estimation.free_running import FreeRunningEstimator
from auv_estimation.sensor_messages import DVL, IMU, USBL

pytestmark = pytest.mark.unit

MS = 1_000_000


def run_free(stream, duration_s: float, **kwargs) -> tuple[FreeRunningEstimator, dict]:
    """Samples offered as delivered (clock = delivery time), a publish tick at each control instant."""
    fr = FreeRunningEstimator(ConstantVelocityEkf(), **kwargs)
    estimates, i = {}, 0
    for k in range(round(duration_s * 1e9 / STEP_NS) + 1):
        t = k * STEP_NS
        while i < len(stream) and stream[i].delivered_ns <= t:
            d = stream[i]
            assert fr.offer(d.topic, d.stamp_ns, d.sample, now_ns=d.delivered_ns) == ""
            i += 1
        estimates[t], reason = fr.tick(t)
        assert reason == ""
    return fr, estimates


def test_straight_run_agrees_with_the_lockstep_estimate() -> None:
    """60 s at 0.5 m/s, USBL 50 ms late: the only difference is the 50 ms of samples not fused yet."""
    stream = straight_run(60.0)
    lockstep = lockstep_estimates(stream, ConstantVelocityEkf())
    _fr, free = run_free(stream, 60.0)
    settled = [t for t in lockstep if t >= 2_000_000_000]
    dpos = max(np.abs(free[t].state.position_ned - lockstep[t][0:3]).max() for t in settled)
    dyaw = max(abs(euler_from_quaternion(free[t].state.quaternion)[2] - lockstep[t][5]) for t in settled)
    dvel = max(np.abs(free[t].state.velocity_body - lockstep[t][6:12]).max() for t in settled)
    assert dpos < 0.015 and dyaw < 0.01 and dvel < 0.025  # measured 0.009 m, 0.0072 rad, 0.018 m/s
    rms = {name: math.sqrt(np.mean([np.sum((est(t) - truth(t / 1e9).position_ned) ** 2) for t in settled]))
           for name, est in (("lockstep", lambda t: lockstep[t][0:3]),
                             ("free", lambda t: free[t].state.position_ned))}
    assert abs(rms["free"] - rms["lockstep"]) < 0.001 and rms["free"] < 0.06  # both 0.044 m
    assert all(0.0 <= free[t].forecast_s <= 0.06 + 1e-12 for t in settled)
    assert all(free[t].initialised and free[t].stamp_ns == t for t in settled)


def test_fused_filter_is_bit_for_bit_the_lockstep_filter() -> None:
    """Ticks forecast on a copy, so after the last sample the real filter is exactly the lockstep's."""
    stream = straight_run(30.0)
    lockstep = lockstep_estimates(stream, ConstantVelocityEkf())
    fr, _ = run_free(stream, 30.0)
    final = fr.flush(30_000_000_000)
    assert final is not None and fr.fused == len(stream) and fr.refused_at_fusion == 0
    assert np.array_equal(fr.ekf.state(), lockstep[30_000_000_000])
    reference = ConstantVelocityEkf()  # the same order through the bare core
    reference.process([d.sample for d in lockstep_order(stream)])
    assert np.array_equal(fr.ekf.covariance(), reference.covariance())


def test_late_sample_is_refused_not_fused_into_the_past() -> None:
    stream = straight_run(5.0)
    (fr, _), (clean, _) = run_free(stream, 5.0), run_free(stream, 5.0)
    fix = UsblSample(4.5, np.array([50.0, 50.0, 2.0]), np.full(3, 0.01))  # a stale, wildly wrong fix
    reason = fr.offer(USBL, 4_500_000_000, fix, now_ns=5_000_000_000)
    assert reason == "late: stamp 4.500 s is 0.450 s before samples already released (window 0.050 s)"
    fr.flush()
    clean.flush()
    assert fr.ekf.counters == clean.ekf.counters and np.array_equal(fr.ekf.state(), clean.ekf.state())


def test_ticks_never_predict_the_filter_past_an_unfused_sample() -> None:
    fr = FreeRunningEstimator(ConstantVelocityEkf())
    for d in straight_run(2.0):
        fr.offer(d.topic, d.stamp_ns, d.sample, now_ns=d.delivered_ns)
    held_before = fr.buffer.oldest_held_ns
    first, _ = fr.tick(2_000_000_000)
    again, _ = fr.tick(2_000_000_000)
    assert fr.filter_ns is not None and fr.filter_ns < held_before < 2_000_000_000  # held samples: not fused
    assert np.array_equal(first.state.position_ned, again.state.position_ned)  # a tick changes nothing
    assert fr.ekf.time == fr.filter_ns / 1e9


def test_quiet_stream_advances_the_filter_only_to_the_watermark() -> None:
    """A 2 s silence: the real filter moves to now - window, where later samples are refused anyway."""
    fr = FreeRunningEstimator(ConstantVelocityEkf())
    for d in straight_run(2.0):
        fr.offer(d.topic, d.stamp_ns, d.sample, now_ns=d.delivered_ns)
    estimate, _ = fr.tick(4_000_000_000)
    assert fr.filter_ns == 4_000_000_000 - 50 * MS and len(fr.buffer) == 0
    assert estimate.forecast_s == pytest.approx(0.05)
    sample = DvlSample(3.9, np.array([0.5, 0.0, 0.0]), np.full(3, 1e-5))
    assert fr.offer(DVL, 3_900_000_000, sample, now_ns=4_000_000_000).startswith("late")
    assert fr.offer(DVL, 3_960_000_000, dataclasses.replace(sample, t=3.96), now_ns=4_000_000_000) == ""


def test_clock_behind_the_stamps_publishes_nothing() -> None:
    fr = FreeRunningEstimator(ConstantVelocityEkf())
    for d in straight_run(2.0):
        fr.offer(d.topic, d.stamp_ns, d.sample)
    fr.flush()
    estimate, reason = fr.tick(1_000_000_000)
    assert estimate is None and reason == ("clock 1.000 s is behind the fused samples (2.000 s): "
                                           "clock and stamps disagree")


def test_non_finite_sample_refused_and_the_genuine_one_fused() -> None:
    fr = FreeRunningEstimator(ConstantVelocityEkf())
    bad = DvlSample(0.1, np.array([math.nan, 0.0, 0.0]), np.full(3, 1e-5))
    assert fr.offer(DVL, 100 * MS, bad) == "non-finite velocity"
    assert fr.offer(DVL, 100 * MS, dataclasses.replace(bad, velocity=np.array([0.5, 0.0, 0.0]))) == ""
    fr.flush()
    assert fr.fused == 1 and fr.ekf.counters["dvl"].invalid == 0 and fr.ekf.state()[6] == pytest.approx(0.5)


def test_future_tolerance_passes_through() -> None:
    fr = FreeRunningEstimator(ConstantVelocityEkf(), future_tolerance_ns=10 * MS)
    d = straight_run(0.0)[0]
    assert d.topic == IMU
    assert fr.offer(IMU, d.stamp_ns, d.sample, now_ns=-20 * MS).endswith("clock mismatch")


def test_bad_forecast_limit_refused() -> None:
    with pytest.raises(ValueError):
        FreeRunningEstimator(ConstantVelocityEkf(), max_forecast_ns=-1)

"""Sensor scheduling on the physics step grid, and reproducibility of the noise streams."""

from __future__ import annotations

import numpy as np
import pytest

from auv_common.nav_types import NavState
from auv_common.samples import DvlSample, GpsSample, ImuSample, PressureSample, UsblSample
from auv_dynamics.sensors import SensorSuite, fires

pytestmark = pytest.mark.unit

CONFIG = {
    "imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
    "dvl": {"rate": 5.0, "noise": 0.003},
    "pressure": {"rate": 10.0, "noise": 50.0, "atmospheric": 101325.0},
    "usbl": {"rate": 1.0, "noise": 0.15},
    "gps": {"rate": 1.0, "noise": 1.5, "max_depth": 0.15},
}
DT = 0.01
RHO, G = 1025.0, 9.81


def run(config: dict, seed: int, steps: range, state: NavState | None = None) -> list:
    suite = SensorSuite(config, seed, RHO, G)
    state = state or NavState(position_ned=np.array([1.0, 2.0, 3.0]), velocity_body=np.array([0.5, 0, 0, 0, 0, 0.01]))
    out = []
    for n in steps:
        out.extend(suite.sample(n, DT, state, np.zeros(3)))
    return out


def by_type(samples: list, kind: type) -> list:
    return [s for s in samples if isinstance(s, kind)]


def test_counts_over_100_s_are_exact():
    samples = run(CONFIG, 1, range(1, 10001))  # t in (0, 100]
    assert len(by_type(samples, ImuSample)) == 5000
    assert len(by_type(samples, DvlSample)) == 500
    assert len(by_type(samples, PressureSample)) == 1000
    assert len(by_type(samples, UsblSample)) == 100
    assert len(by_type(samples, GpsSample)) == 0  # submerged at 3 m


def test_stamps_lie_on_the_tick_grid():
    samples = run(CONFIG, 1, range(0, 10001))
    for kind, rate in ((ImuSample, 50.0), (DvlSample, 5.0), (PressureSample, 10.0), (UsblSample, 1.0)):
        t = np.array([s.t for s in by_type(samples, kind)])
        k = t * rate
        assert np.allclose(k, np.round(k), atol=1e-9), kind  # every stamp is k / rate
        assert np.allclose(np.diff(t), 1.0 / rate, atol=1e-9), kind
        assert t[0] == 0.0  # step 0 is t = 0 and fires everyone


def test_rate_not_dividing_the_step_keeps_the_long_run_count():
    """3 Hz on a 100 Hz grid: ticks at k/3 land on the next step, 300 per 100 s, gaps 0.33 or 0.34 s."""
    fired = [n for n in range(1, 10001) if fires(n, DT, 3.0)]
    assert len(fired) == 300
    gaps = set(np.diff(fired).tolist())
    assert gaps <= {33, 34}
    # each tick k/3 falls in (t_{n-1}, t_n] of the step it fired on
    for k, n in enumerate(fired, start=1):
        assert (n - 1) * DT < k / 3.0 + 1e-9 <= n * DT + 2e-9


def test_float_products_do_not_skip_a_tick():
    """3 * 0.1 * 10 = 2.9999999999999996 in floats; the tolerance must still fire step 3 at 10 Hz, dt 0.1."""
    assert all(fires(n, 0.1, 10.0) for n in range(0, 1000))


def test_rate_above_the_physics_rate_is_refused():
    suite = SensorSuite({"imu": {**CONFIG["imu"], "rate": 200.0}}, 0, RHO, G)
    with pytest.raises(ValueError, match="imu"):
        suite.sample(1, DT, NavState(), np.zeros(3))


def _flatten(samples: list) -> np.ndarray:
    parts = []
    for s in samples:
        for name in s.__slots__:
            parts.append(np.atleast_1d(np.asarray(getattr(s, name), dtype=float)))
    return np.concatenate(parts)


def test_same_seed_gives_identical_samples_and_different_seed_different():
    a = _flatten(run(CONFIG, 7, range(0, 500)))
    b = _flatten(run(CONFIG, 7, range(0, 500)))
    c = _flatten(run(CONFIG, 8, range(0, 500)))
    assert np.array_equal(a, b)
    assert a.shape == c.shape and not np.allclose(a, c)


def test_each_sensor_has_its_own_stream():
    """Removing the DVL must not change a single IMU number: the streams are seeded by name."""
    with_dvl = by_type(run(CONFIG, 3, range(0, 300)), ImuSample)
    without = by_type(run({k: v for k, v in CONFIG.items() if k != "dvl"}, 3, range(0, 300)), ImuSample)
    assert np.array_equal(_flatten(with_dvl), _flatten(without))

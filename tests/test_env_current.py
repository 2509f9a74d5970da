"""Gauss–Markov current: bounded, the configured correlation time and spread, seeded and rate-independent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_dynamics.environment import (
    ConstantCurrent,
    CurrentModel,
    GaussMarkovCurrent,
    GaussMarkovCurrentConfig,
    GaussMarkovProcess,
)

pytestmark = pytest.mark.unit

DT = 0.1
WIDE = GaussMarkovCurrentConfig(  # speed bounds 6.7 sigma away: the unbounded theory applies
    speed=GaussMarkovProcess(mean=1.0, time_constant=2.0, noise=0.15, minimum=0.0, maximum=2.0),  # std 0.15
    direction=GaussMarkovProcess(mean=1.0, time_constant=3.0, noise=0.08),  # std 0.098 rad
    vertical=GaussMarkovProcess(mean=0.01, time_constant=1.5, noise=0.015),  # std 0.013 m/s
    dt=DT,
)
N = 100_000  # 10 000 s: > 3000 time constants of every component (spread of the T estimate ~3 %)


def series(config: GaussMarkovCurrentConfig, seed: int, n: int = N) -> np.ndarray:
    current = GaussMarkovCurrent(config, seed)
    return np.array([current.state(k) for k in range(n)])


@pytest.fixture(scope="module")
def wide() -> np.ndarray:
    return series(WIDE, 5)


def autocorrelation_time(x: np.ndarray, dt: float) -> float:
    """Lag where the empirical autocorrelation first falls below 1/e (linear between lags)."""
    xc = x - x.mean()
    var = float(np.dot(xc, xc))
    previous = 1.0
    for lag in range(1, len(x) // 10):
        rho = float(np.dot(xc[:-lag], xc[lag:])) / var
        if rho < math.exp(-1.0):
            return (lag - 1 + (previous - math.exp(-1.0)) / (previous - rho)) * dt
        previous = rho
    raise AssertionError("autocorrelation never fell below 1/e")


@pytest.mark.parametrize(("column", "process"), [(0, WIDE.speed), (1, WIDE.direction), (2, WIDE.vertical)])
def test_correlation_time_mean_and_variance_match_theory(wide, column, process) -> None:
    x = wide[2000:, column]  # drop the first 200 s (40 T): the start at the mean is forgotten
    t_hat = autocorrelation_time(x, DT)
    assert t_hat == pytest.approx(process.time_constant, rel=0.15)
    sigma = process.stationary_std
    assert sigma == pytest.approx(process.noise * math.sqrt(process.time_constant / 2.0))
    n_eff = len(x) * DT / (2.0 * process.time_constant)  # independent samples of an AR(1) process
    assert abs(x.mean() - process.mean) < 4.0 * sigma / math.sqrt(n_eff)
    assert x.std() == pytest.approx(sigma, rel=4.0 / math.sqrt(n_eff) + 0.02)


def test_velocity_is_speed_along_the_compass_direction(wide) -> None:
    current = GaussMarkovCurrent(WIDE, 5)
    for k in (0, 17, 4000):
        speed, direction, vertical = wide[k]
        np.testing.assert_allclose(current.velocity(k * DT),
                                   [speed * math.cos(direction), speed * math.sin(direction), vertical], rtol=1e-15)
    assert isinstance(current, CurrentModel)


def test_tight_bounds_hold_over_a_long_run_by_reflection() -> None:
    """Bounds at ±1.3 sigma: visited often, never crossed; reflection leaves no mass stuck on a bound."""
    speed = GaussMarkovProcess(mean=0.2, time_constant=4.0, noise=0.05, minimum=0.15, maximum=0.25)  # std 0.0707
    direction = GaussMarkovProcess(mean=0.0, time_constant=4.0, noise=0.2, minimum=-0.3, maximum=0.2)
    vertical = GaussMarkovProcess(mean=0.0, time_constant=2.0, noise=0.05, minimum=-0.02, maximum=0.02)
    x = series(GaussMarkovCurrentConfig(speed, direction, vertical, dt=0.5), 9, 50_000)
    for j, p in enumerate((speed, direction, vertical)):
        assert p.minimum <= x[:, j].min() and x[:, j].max() <= p.maximum
        span = p.maximum - p.minimum
        assert x[:, j].min() < p.minimum + 0.02 * span and x[:, j].max() > p.maximum - 0.02 * span  # bounds reached
        assert np.mean(x[:, j] == p.minimum) + np.mean(x[:, j] == p.maximum) < 1e-3  # no clamp atoms


@pytest.mark.parametrize(
    ("x", "expected"), [(0.3, 0.3), (1.2, 0.8), (-0.25, 0.25), (2.3, 0.3), (-1.7, 0.3), (3.0, 1.0), (1.0, 1.0)]
)
def test_reflect_folds_into_the_interval(x: float, expected: float) -> None:
    p = GaussMarkovProcess(mean=0.5, time_constant=1.0, noise=0.1, minimum=0.0, maximum=1.0)
    assert p.reflect(x) == pytest.approx(expected)
    one_sided = GaussMarkovProcess(mean=0.5, time_constant=1.0, noise=0.1, minimum=0.0)
    assert one_sided.reflect(-0.4) == pytest.approx(0.4)


def test_same_seed_same_series_different_seed_different() -> None:
    a, b, c = (series(WIDE, s, 3000) for s in (1, 1, 2))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a[1:], c[1:])


def test_series_does_not_depend_on_the_physics_rate_or_query_order() -> None:
    """t = n·dt from the integer step: 100 Hz and 250 Hz physics see the same current at common instants."""
    fast, slow, backwards = (GaussMarkovCurrent(WIDE, 3) for _ in range(3))
    for n in range(0, 3001, 50):  # t = 0 .. 30 s
        v_fast = fast.velocity_at_step(5 * n, 0.004)
        v_slow = slow.velocity_at_step(2 * n, 0.01)
        np.testing.assert_allclose(v_fast, v_slow, rtol=0.0, atol=1e-15)
    late = backwards.velocity(29.95)
    np.testing.assert_array_equal(backwards.velocity(0.55), slow.velocity(0.55))
    np.testing.assert_array_equal(late, slow.velocity(29.95))


def test_linear_between_grid_points() -> None:
    current = GaussMarkovCurrent(WIDE, 4)
    v0, v1 = current.velocity(1.2), current.velocity(1.3)
    np.testing.assert_allclose(current.velocity(1.225), 0.75 * v0 + 0.25 * v1, rtol=1e-12)
    np.testing.assert_array_equal(current.velocity(0.0), [math.cos(1.0), math.sin(1.0), 0.01])


def test_vertical_is_optional_and_does_not_disturb_the_horizontal() -> None:
    horizontal = GaussMarkovCurrentConfig(WIDE.speed, WIDE.direction, None, DT)
    a = series(horizontal, 6, 2000)
    b = series(WIDE, 6, 2000)
    assert np.all(a[:, 2] == 0.0)
    np.testing.assert_array_equal(a[:, :2], b[:, :2])


def test_grid_start_value_and_invalid_configs() -> None:
    start = GaussMarkovProcess(mean=0.3, time_constant=10.0, noise=0.01, minimum=0.0, maximum=1.0, initial=0.9)
    assert GaussMarkovCurrent(GaussMarkovCurrentConfig(start, WIDE.direction), 0).state(0)[0] == 0.9
    with pytest.raises(ValueError, match="time_constant"):
        GaussMarkovProcess(mean=0.0, time_constant=0.0, noise=0.1)
    with pytest.raises(ValueError, match="outside"):
        GaussMarkovProcess(mean=2.0, time_constant=1.0, noise=0.1, minimum=0.0, maximum=1.0)
    with pytest.raises(ValueError, match="speed.minimum"):
        GaussMarkovCurrentConfig(GaussMarkovProcess(0.2, 1.0, 0.1), WIDE.direction)
    with pytest.raises(ValueError, match="seed"):
        GaussMarkovCurrent(WIDE, -1)


def test_constant_current_is_unchanged() -> None:
    current = ConstantCurrent([0.2, -0.1, 0.0])
    np.testing.assert_array_equal(current.velocity(123.4), [0.2, -0.1, 0.0])
    assert isinstance(current, CurrentModel)

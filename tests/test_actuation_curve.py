"""T200 thrust <-> command curve: dead band, end points 36.3 / -28.4 N, PWM mapping, exact inverse."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_control.thrust_curve import T200_DEADBAND, ThrustCurve

pytestmark = pytest.mark.unit

CURVE = ThrustCurve()


def test_dead_band_gives_zero_thrust() -> None:
    x = np.linspace(-T200_DEADBAND, T200_DEADBAND, 101)
    np.testing.assert_array_equal(CURVE.thrust(x), 0.0)
    # ±25 µs around 1500 µs is the same band in pulse widths.
    np.testing.assert_array_equal(CURVE.thrust_from_pwm(np.linspace(1475.0, 1525.0, 51)), 0.0)
    assert CURVE.thrust(T200_DEADBAND + 1e-3) > 0.0 > CURVE.thrust(-T200_DEADBAND - 1e-3)


def test_end_points_and_coefficients() -> None:
    assert float(CURVE.thrust(1.0)) == pytest.approx(36.3, abs=1e-12)
    assert float(CURVE.thrust(-1.0)) == pytest.approx(-28.4, abs=1e-12)
    assert float(CURVE.k_forward) == pytest.approx(36.3 / (1 - 25 / 400) ** 2, rel=1e-15)
    assert float(CURVE.k_reverse) == pytest.approx(28.4 / (1 - 25 / 400) ** 2, rel=1e-15)
    assert float(CURVE.thrust_from_pwm(1900.0)) == pytest.approx(36.3, abs=1e-12)
    assert float(CURVE.thrust_from_pwm(1100.0)) == pytest.approx(-28.4, abs=1e-12)
    # Commands beyond the ends saturate instead of extrapolating the parabola.
    assert float(CURVE.thrust(1.5)) == pytest.approx(36.3, abs=1e-12)
    assert float(CURVE.pwm(100.0)) == pytest.approx(1900.0)


def test_quadratic_shape_and_weaker_reverse() -> None:
    """Doubling the offset beyond the dead band quadruples the thrust; reverse is 28.4/36.3 of forward."""
    d = T200_DEADBAND
    assert float(CURVE.thrust(d + 0.4)) == pytest.approx(4.0 * float(CURVE.thrust(d + 0.2)), rel=1e-12)
    for x in (0.2, 0.5, 0.9):
        assert float(-CURVE.thrust(-x) / CURVE.thrust(x)) == pytest.approx(28.4 / 36.3, rel=1e-12)


def test_zero_thrust_is_the_stop_pulse() -> None:
    assert float(CURVE.pwm(0.0)) == 1500.0
    assert float(CURVE.command(0.0)) == 0.0


@settings(max_examples=300, deadline=None)
@given(thrust=st.floats(-28.4, 36.3, allow_nan=False))
def test_inverse_round_trips(thrust: float) -> None:
    x = CURVE.command(thrust)
    assert -1.0 <= float(x) <= 1.0
    assert float(CURVE.thrust(x)) == pytest.approx(thrust, abs=1e-12)
    assert float(CURVE.thrust_from_pwm(CURVE.pwm(thrust))) == pytest.approx(thrust, abs=1e-10)
    if thrust != 0.0:
        assert abs(float(x)) >= T200_DEADBAND  # at or beyond the dead band edge: the ESC actually spins


@settings(max_examples=200, deadline=None)
@given(x=st.floats(-1.0, 1.0, allow_nan=False))
def test_command_round_trips_outside_the_dead_band(x: float) -> None:
    if abs(x) <= T200_DEADBAND:
        assert float(CURVE.command(CURVE.thrust(x))) == 0.0  # the whole band maps back to the stop
    else:
        assert float(CURVE.command(CURVE.thrust(x))) == pytest.approx(x, abs=1e-12)


def test_per_thruster_limits_broadcast() -> None:
    curve = ThrustCurve(max_thrust=np.array([36.3, 50.0]), min_thrust=np.array([-28.4, -40.0]))
    np.testing.assert_allclose(curve.thrust([1.0, 1.0]), [36.3, 50.0])
    np.testing.assert_allclose(curve.thrust([-1.0, -1.0]), [-28.4, -40.0])
    np.testing.assert_allclose(curve.pwm([36.3, 50.0]), [1900.0, 1900.0])


def test_bad_curves_are_refused() -> None:
    with pytest.raises(ValueError, match="max_thrust > 0 > min_thrust"):
        ThrustCurve(max_thrust=10.0, min_thrust=5.0)
    with pytest.raises(ValueError, match="dead band"):
        ThrustCurve(deadband=1.0)

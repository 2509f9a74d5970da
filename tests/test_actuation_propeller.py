"""SDV propeller (Chism 1990 notes §1.7): design point, inversion round trip, ±500 rpm clamp, rpm lag."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_control.propeller import PropellerAllocator, PropellerSpec, sdv_propeller_spec

pytestmark = pytest.mark.unit

SPEC = sdv_propeller_spec()
ALLOCATOR = PropellerAllocator(SPEC)
FT = 0.3048


def test_design_point_6_ft_s_at_500_rpm() -> None:
    """η = 0.012 rpm / u(ft/s) = 1 at 500 rpm and 6 ft/s: net force zero (thrust = resistance)."""
    u = 6.0 * FT
    assert SPEC.advance * 500.0 / u == pytest.approx(1.0, rel=1e-12)
    assert SPEC.thrust(500.0, u) == pytest.approx(0.0, abs=1e-9)
    assert SPEC.rpm_for(0.0, u) == pytest.approx(500.0, rel=1e-12)
    assert SPEC.thrust(400.0, u) < 0.0 < SPEC.thrust(500.0, 5.0 * FT)


def test_drag_coefficient_as_in_the_listing() -> None:
    """C_D0 = 0.00385 + 1.296e-17 (Re - 1.2e7)², Re = u L / ν in the listing's ft units."""
    u_ft = 6.0
    re = u_ft * 17.4 / 8.47e-4
    assert SPEC.drag_coefficient(u_ft * FT) == pytest.approx(0.00385 + 1.296e-17 * (re - 1.2e7) ** 2, rel=1e-10)


def test_force_formula() -> None:
    u, rpm = 1.5, 350.0
    eta = 0.012 * rpm / (u / FT)
    expected = 0.5 * SPEC.rho * SPEC.length**2 * u**2 * SPEC.drag_coefficient(u) * (eta * abs(eta) - 1.0)
    assert SPEC.thrust(rpm, u) == pytest.approx(expected, rel=1e-12)


def test_low_speed_guard() -> None:
    """|u| < 0.1 ft/s is taken as 0.1 ft/s (listing X1TEST): finite at rest, bollard thrust ∝ rpm|rpm|."""
    assert SPEC.thrust(300.0, 0.0) == SPEC.thrust(300.0, 0.1 * FT)
    assert math.isfinite(SPEC.rpm_for(100.0, 0.0))
    assert SPEC.thrust(500.0, 0.0) > 0.0 > SPEC.thrust(-500.0, 0.0)


@settings(max_examples=300, deadline=None)
@given(rpm=st.floats(-500.0, 500.0, allow_nan=False), u=st.floats(-3.0, 3.0, allow_nan=False))
def test_rpm_thrust_rpm_round_trip(rpm: float, u: float) -> None:
    thrust = SPEC.thrust(rpm, u)
    result = ALLOCATOR.allocate(thrust, u)
    # Thrust is quadratic in rpm, so near rpm = 0 the inverse loses half the digits:
    # |Δrpm| ~ sqrt(eps)·u/a ≈ 1e-5 rpm at 3 m/s. Away from 0 it is exact to rounding.
    assert result.rpm == pytest.approx(rpm, abs=1e-4, rel=1e-9)
    assert not result.clamped or abs(abs(rpm) - 500.0) < 1e-6
    assert result.thrust == pytest.approx(thrust, abs=1e-9 * (1.0 + abs(thrust)))


@settings(max_examples=200, deadline=None)
@given(surge=st.floats(-5e4, 5e4, allow_nan=False), u=st.floats(0.0, 3.0, allow_nan=False))
def test_clamp_at_500_rpm(surge: float, u: float) -> None:
    result = ALLOCATOR.allocate(surge, u)
    assert abs(result.rpm) <= 500.0
    wanted = SPEC.rpm_for(surge, u)
    assert result.clamped == (abs(wanted) > 500.0)
    if result.clamped:
        assert result.rpm == math.copysign(500.0, wanted)
        assert abs(result.unmet) > 0.0 and result.unmet * (surge - SPEC.thrust(0.0, u)) > 0.0
    else:
        assert result.unmet == pytest.approx(0.0, abs=1e-9 * (1.0 + abs(surge)))


def test_above_design_speed_no_surplus() -> None:
    """Notes §1.10: with the clamp the SDV cannot hold more than ≈ 6 ft/s: demand beyond is unmet."""
    result = ALLOCATOR.allocate(1000.0, 6.0 * FT)
    assert result.clamped and result.rpm == 500.0
    assert result.unmet == pytest.approx(1000.0, abs=1e-6)


def test_rpm_lag_first_order_and_clamped() -> None:
    lag = SPEC.rpm_lag(0.1)
    samples = np.array([lag.step(400.0)[0] for _ in range(30)])
    np.testing.assert_allclose(samples, 400.0 * (1.0 - np.exp(-np.arange(30) * 0.1 / SPEC.time_constant)), atol=1e-10)
    for _ in range(200):
        lag.step(900.0)
    assert lag.y[0] == pytest.approx(500.0)


def test_spec_from_mapping() -> None:
    spec = PropellerSpec.from_mapping({"name": "main", "max_rpm": 600, "time_constant": 0.3})
    assert spec.max_rpm == 600.0 and spec.time_constant == 0.3 and spec.length == SPEC.length
    assert PropellerSpec.from_mapping(SPEC.as_mapping()) == SPEC
    with pytest.raises(ValueError, match="unknown keys"):
        PropellerSpec.from_mapping({"rpm_max": 600})
    with pytest.raises(ValueError, match="max_rpm"):
        PropellerSpec(max_rpm=-1.0)
    with pytest.raises(ValueError, match="finite"):
        ALLOCATOR.allocate(math.nan, 1.0)

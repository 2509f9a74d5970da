"""Fins of the SDV (NPS AUV II): SI coefficients, sign convention, low-speed cut-off, limits, servo.

Numbers from Chism 1990 notes: primes §1.3 (Y'δr = 2.7e-2, N'δr = -1.3e-2, Z'δs = -7.3e-2,
M'δs = -4.1e-2, Z'δb = -2.6e-2, M'δb = 6.9e-3), the dimensional planar derivatives in slug-ft
(Yδr = 7.9293, Nδr = -66.430 with ρ/2 = 0.97), "positive rudder gives +Y and -N", ±0.4 rad,
bow = -stern (§1.10), servo lag T_r = 0.5 s (Ch. VII).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_control.actuator_lag import FIN_RATE_LIMIT, FIN_TIME_CONSTANT, RateLimitedLag
from auv_control.fins import SDV_FIN_LINKS, SDV_LENGTH, SDV_RHO, FinAllocator, FinSpec, sdv_fin_specs

pytestmark = pytest.mark.unit

U_DESIGN = 6.0 * 0.3048  # m/s, the listing's 6 ft/s
LBF_PER_FT2S2 = 4.4482216152605 / 0.3048**2  # 1 lbf/(ft/s)² in N/(m/s)²
FINS = {f.name: f for f in sdv_fin_specs()}
ALLOCATOR = FinAllocator(sdv_fin_specs(), SDV_FIN_LINKS)
YAW, PITCH = 5, 4


def test_sdv_constants_in_si() -> None:
    assert abs(SDV_LENGTH - 5.3035) < 1e-4
    assert abs(SDV_RHO - 999.8) < 0.1
    rudder = FINS["rudder"].dof_coefficients
    # Notes' dimensional values (slug-ft, ρ/2 = 0.97 ≈ 1.94/2): Yδr = 7.9293 lbf per (ft/s)², Nδr = -66.430 lbf·ft.
    assert rudder["Y"] == pytest.approx(7.9293 * LBF_PER_FT2S2, rel=1e-4)
    assert rudder["N"] == pytest.approx(-66.430 * LBF_PER_FT2S2 * 0.3048, rel=1e-4)
    q_force, q_moment = 0.5 * SDV_RHO * SDV_LENGTH**2, 0.5 * SDV_RHO * SDV_LENGTH**3
    assert FINS["stern_planes"].dof_coefficients == pytest.approx({"Z": -7.3e-2 * q_force, "M": -4.1e-2 * q_moment})
    assert FINS["bow_planes"].dof_coefficients == pytest.approx({"Z": -2.6e-2 * q_force, "M": 6.9e-3 * q_moment})
    assert all(f.limit_rad == 0.4 for f in FINS.values())


def test_positive_rudder_gives_plus_y_minus_n() -> None:
    """Notes §1.3: positive δr -> +Y and -N (bow to port); so a starboard yaw demand needs δr < 0."""
    wrench = FINS["rudder"].wrench(0.1, U_DESIGN)
    assert wrench[1] > 0.0 and wrench[5] < 0.0
    result = ALLOCATOR.allocate(np.array([0, 0, 0, 0, 0, 500.0]), U_DESIGN)
    assert result.angles[0] < 0.0
    assert result.achieved[YAW] == pytest.approx(500.0, abs=1e-9)
    # Going astern the same deflection pushes the other way (u|u|).
    assert FINS["rudder"].wrench(0.1, -U_DESIGN)[5] == pytest.approx(-wrench[5])


def test_force_is_quadratic_in_speed() -> None:
    one = FINS["stern_planes"].wrench(0.2, 1.0)
    np.testing.assert_allclose(FINS["stern_planes"].wrench(0.2, 2.0), 4.0 * one, rtol=1e-14)
    np.testing.assert_allclose(FINS["stern_planes"].wrench(0.2, 1.0), FINS["stern_planes"].vector * 0.2, rtol=1e-14)


def test_bow_planes_follow_stern_with_opposite_sign() -> None:
    result = ALLOCATOR.allocate(np.array([0, 0, 0, 0, 800.0, 0.0]), U_DESIGN)
    rudder, stern, bow = result.angles
    assert rudder == 0.0
    assert bow == pytest.approx(-stern, abs=0.0)
    assert result.achieved[PITCH] == pytest.approx(800.0, abs=1e-9)
    # Combined pitch authority: (M_δs - M_δb) per rad of δs.
    m_per_rad = (FINS["stern_planes"].vector[PITCH] - FINS["bow_planes"].vector[PITCH]) * U_DESIGN**2
    assert stern == pytest.approx(800.0 / m_per_rad, rel=1e-12)


def test_no_authority_below_min_speed() -> None:
    demand = np.array([0, 0, 0, 0, 300.0, 300.0])
    slow = ALLOCATOR.allocate(demand, 0.49)
    assert slow.no_authority and slow.below_min_speed.all()
    np.testing.assert_array_equal(slow.angles, 0.0)
    np.testing.assert_array_equal(slow.achieved, 0.0)
    np.testing.assert_array_equal(slow.unmet, demand)
    assert FINS["rudder"].wrench(0.3, 0.49).tolist() == [0.0] * 6
    fast = ALLOCATOR.allocate(demand, 0.51)
    assert not fast.no_authority and np.all(fast.angles != 0.0)


def test_per_fin_min_speed() -> None:
    rudder, stern, bow = sdv_fin_specs()
    early_bow = FinSpec("bow_planes", dict(bow.dof_coefficients), bow.limit_rad, min_speed=1.0)
    allocator = FinAllocator([rudder, stern, early_bow], SDV_FIN_LINKS)
    result = allocator.allocate(np.array([0, 0, 0, 0, 300.0, 0.0]), 0.8)
    assert result.below_min_speed.tolist() == [False, False, True]
    assert result.angles[2] == 0.0 and result.angles[1] != 0.0
    assert result.achieved[PITCH] == pytest.approx(300.0, abs=1e-9)  # the stern planes alone


@settings(max_examples=300, deadline=None)
@given(
    moments=st.tuples(st.floats(-1e5, 1e5), st.floats(-1e5, 1e5)),
    u=st.floats(-3.0, 3.0, allow_nan=False),
)
def test_limits_respected_and_best_within_them(moments: tuple[float, float], u: float) -> None:
    demand = np.array([0.0, 0.0, 0.0, 0.0, moments[0], moments[1]])
    result = ALLOCATOR.allocate(demand, u)
    assert np.all(np.abs(result.angles) <= 0.4)
    if result.no_authority:
        return
    # Each channel is a scalar: either exact, or on its limit with the moment of the right sign.
    for dof, fin in ((YAW, 0), (PITCH, 1)):
        if result.saturated[fin]:
            assert abs(result.achieved[dof]) <= abs(demand[dof]) + 1e-9
            assert result.achieved[dof] * demand[dof] >= 0.0
        else:
            assert result.achieved[dof] == pytest.approx(demand[dof], abs=1e-9 * (1 + abs(demand[dof])))


def test_weights_bring_in_sway_and_heave() -> None:
    """With force weights the rudder is the least-squares compromise between Y and N demands."""
    allocator = FinAllocator(sdv_fin_specs(), SDV_FIN_LINKS, dof_weights=[0, 1, 0, 0, 0, 1])
    demand = np.array([0.0, 200.0, 0.0, 0.0, 0.0, 100.0])
    c = FINS["rudder"].vector[[1, 5]] * U_DESIGN**2
    expected = float(c @ demand[[1, 5]] / (c @ c))
    assert allocator.allocate(demand, U_DESIGN).angles[0] == pytest.approx(expected, rel=1e-12)


def test_coupled_channels_use_bounded_least_squares() -> None:
    """A fin moving yaw and pitch couples two channels: solved together (bvls) within limits."""
    fins = [FinSpec("a", {"N": 100.0, "M": 50.0}, 0.3), FinSpec("b", {"M": 100.0}, 0.3)]
    allocator = FinAllocator(fins)
    result = allocator.allocate(np.array([0, 0, 0, 0, 10.0, 20.0]), 1.0)
    np.testing.assert_allclose(result.achieved[[4, 5]], [10.0, 20.0], atol=1e-9)
    big = allocator.allocate(np.array([0, 0, 0, 0, 1e4, 1e4]), 1.0)
    np.testing.assert_allclose(big.angles, [0.3, 0.3])
    assert big.saturated.all()


def test_spec_from_mapping_and_refusals() -> None:
    spec = FinSpec.from_mapping({"name": "rudder", "dof_coefficients": {"Y": 1.0, "N": -2.0}, "limit_rad": 0.4,
                                 "min_speed": 0.5})
    assert spec.vector.tolist() == [0.0, 1.0, 0.0, 0.0, 0.0, -2.0]
    with pytest.raises(ValueError, match="unknown keys"):
        FinSpec.from_mapping({"name": "r", "dof_coefficients": {"Y": 1.0}, "limit_rad": 0.4, "limits": 1})
    with pytest.raises(ValueError, match="unknown DOF"):
        FinSpec("r", {"Q": 1.0}, 0.4)
    with pytest.raises(ValueError, match="limit_rad"):
        FinSpec("r", {"Y": 1.0}, 0.0)
    with pytest.raises(ValueError, match="unknown fin"):
        FinAllocator(sdv_fin_specs(), {"canard": ("stern_planes", -1.0)})
    with pytest.raises(ValueError, match="finite"):
        ALLOCATOR.allocate(np.array([0, 0, 0, 0, math.nan, 0]), 1.0)


# ---------------------------------------------------------------------------- servo lag + rate limit


def lag_only(t: np.ndarray, step: float) -> np.ndarray:
    return step * (1.0 - np.exp(-t / FIN_TIME_CONSTANT))


@pytest.mark.parametrize("rate", [10, 100])
def test_small_step_follows_the_continuous_lag_at_any_rate(rate: int) -> None:
    """0.02 rad: the lag's fastest slope is 0.04 rad/s, below the 0.5 rad/s limit, so ZOH is exact."""
    servo = RateLimitedLag(1.0 / rate, FIN_TIME_CONSTANT, FIN_RATE_LIMIT, limit=0.4)
    samples = np.array([servo.step(0.02)[0] for _ in range(3 * rate)])
    np.testing.assert_allclose(samples, lag_only(np.arange(3 * rate) / rate, 0.02), atol=1e-15)


def test_large_step_is_rate_limited_the_same_at_two_rates() -> None:
    """0.4 rad: ramps at 0.5 rad/s while the lag would be faster, then the lag; 10 vs 100 Hz."""
    out = {}
    for rate in (10, 100):
        servo = RateLimitedLag(1.0 / rate, FIN_TIME_CONSTANT, FIN_RATE_LIMIT, limit=0.4)
        out[rate] = np.array([servo.step(0.4)[0] for _ in range(4 * rate + 1)])
        slopes = np.diff(out[rate]) * rate
        assert np.all(slopes <= FIN_RATE_LIMIT + 1e-12)
        assert out[rate][1] == pytest.approx(FIN_RATE_LIMIT / rate, abs=1e-15)  # first step: the ramp
    shared = out[100][::10]
    ramp = np.arange(shared.size) * 0.1 * FIN_RATE_LIMIT
    # Early on both are on the exact ramp (lag slope (0.4 - δ)/T > 0.5 rad/s while δ < 0.15 rad).
    np.testing.assert_allclose(out[10][:3], ramp[:3], atol=1e-15)
    np.testing.assert_allclose(shared[:3], ramp[:3], atol=1e-15)
    # Later the hand-over corner differs by at most one 10 Hz step of the ramp.
    assert np.max(np.abs(out[10] - shared)) <= FIN_RATE_LIMIT * 0.1 + 1e-12
    assert out[10][-1] == pytest.approx(shared[-1], abs=5e-3)
    assert np.all(out[10] <= 0.4) and np.all(shared <= 0.4)


def test_servo_limits_and_interval_mean() -> None:
    servo = RateLimitedLag(0.1, FIN_TIME_CONSTANT, FIN_RATE_LIMIT, limit=0.4)
    for _ in range(100):
        servo.step(2.0)  # commanded beyond the stop
    assert servo.y[0] == pytest.approx(0.4)
    lag = RateLimitedLag(0.1, 0.5)  # no rate limit: the interval mean of the exact lag response
    mean = lag.interval_mean_step(1.0)[0]
    exact = 1.0 - 0.5 * (1.0 - math.exp(-0.2)) / 0.1
    assert mean == pytest.approx(exact, abs=1e-15)
    ramp = RateLimitedLag(0.1, 0.5, rate_limit=0.5)
    assert ramp.interval_mean_step(1.0)[0] == pytest.approx(0.025, abs=1e-15)  # half of the 0.05 rad step
    with pytest.raises(ValueError, match="finite"):
        servo.step(math.nan)
    with pytest.raises(ValueError, match="time constants"):
        RateLimitedLag(0.1, 0.0)

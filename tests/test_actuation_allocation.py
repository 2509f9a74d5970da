"""Thrust allocation on the iBubble layout of Mehdi 2017 (eq. 2.16), 7 × T200.

The numbers that matter: the pseudo-inverse entries the notes computed (§1.4), exactness when
nothing saturates, and, when something does, that the constrained allocator keeps the priority
DOFs (depth and yaw) whenever they are feasible on their own, never does worse than clipping,
and never leaves the thrust box.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, lsq_linear, minimize

from auv_control.allocation import (
    AllocationResult,
    ConstrainedAllocator,
    PseudoInverseAllocator,
    unactuated_dofs,
)

pytestmark = pytest.mark.unit

ALPHA = math.radians(30.0)
LA, LB, LC, LX, LY = 0.150, 0.259, 0.300, 0.450, 0.350
F_MAX, F_MIN = 36.3, -28.4
DEPTH_YAW_FIRST = [[2, 5], [0, 1, 3, 4]]
# Per-DOF capacity of the layout (N, N·m): the scale of the random demands.
CAPACITY = np.array([122.0, 55.0, 105.0, 13.0, 13.0, 50.0])


def ibubble_b() -> np.ndarray:
    """Mehdi 2017 eq. 2.16: rows X Y Z K M N, columns T1..T7."""
    c, s = math.cos(ALPHA), math.sin(ALPHA)
    arm = LX * s + LY * c
    return np.array(
        [
            [c, c, c, c, 0.0, 0.0, 0.0],
            [-s, s, -s, s, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            [0.0, 0.0, 0.0, 0.0, LB, -LB, 0.0],
            [0.0, 0.0, 0.0, 0.0, -LA, -LA, LC],
            [-arm, arm, arm, -arm, 0.0, 0.0, 0.0],
        ]
    )


B = ibubble_b()
LO = np.full(7, F_MIN)
HI = np.full(7, F_MAX)
PINV = PseudoInverseAllocator(B, LO, HI)
FLAT = ConstrainedAllocator(B, LO, HI)
PRIORITY = ConstrainedAllocator(B, LO, HI, priorities=DEPTH_YAW_FIRST)

demand = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=6, max_size=6).map(lambda xs: np.array(xs) * CAPACITY)
small_demand = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=6, max_size=6).map(
    lambda xs: np.array(xs) * np.array([20.0, 10.0, 20.0, 2.0, 2.0, 8.0])
)
# Depth and yaw inside what their thrusters can do alone, everything else up to 3x capacity.
priority_feasible_demand = st.tuples(
    st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=6, max_size=6),
    st.floats(-0.75, 0.95),
    st.floats(-0.95, 0.95),
).map(lambda t: np.array([t[0][0], t[0][1], t[1], t[0][3], t[0][4], t[2]]) * CAPACITY)
weights = st.lists(st.floats(0.1, 10.0), min_size=6, max_size=6).map(np.array)


def weighted_error(f: np.ndarray, tau: np.ndarray, w: np.ndarray, rows=slice(None)) -> float:
    return float(np.linalg.norm((w * (B @ f - tau))[rows]))


def feasible_alone(rows: list[int], tau: np.ndarray) -> bool:
    """Can thrusts within the box give exactly these DOFs (the others free)? An LP answers."""
    res = linprog(np.zeros(7), A_eq=B[rows], b_eq=tau[rows], bounds=list(zip(LO, HI, strict=True)), method="highs")
    if res.status != 0:
        return False
    # Keep a margin: a demand feasible only to the LP's tolerance is on the boundary.
    shrunk = linprog(
        np.zeros(7), A_eq=B[rows], b_eq=tau[rows], bounds=list(zip(LO + 1e-6, HI - 1e-6, strict=True)), method="highs"
    )
    return shrunk.status == 0


# ---------------------------------------------------------------------------- the layout itself


def test_b_matrix_pseudo_inverse_matches_seed_numbers() -> None:
    """§1.4: entries 1/(4 cos α), 1/(4 sin α), 1/(4C), 1/(2 lb), 1/(9 la)... and C = 0.52811 m."""
    arm = LX * math.sin(ALPHA) + LY * math.cos(ALPHA)
    assert arm == pytest.approx(0.52811, abs=1e-5)
    assert np.linalg.matrix_rank(B) == 6
    p = PINV.B_pinv
    assert p[0, 0] == pytest.approx(0.2887, abs=1e-4)
    assert p[0, 1] == pytest.approx(-0.5, abs=1e-12)
    assert p[0, 5] == pytest.approx(-0.4734, abs=1e-4)
    assert p[4, 3] == pytest.approx(1.9305, abs=1e-4)
    assert p[4, 4] == pytest.approx(-1.1111, abs=1e-4)
    assert p[6, 4] == pytest.approx(2.2222, abs=1e-4)
    assert p[6, 2] == pytest.approx(1.0 / 3.0, abs=1e-12)


def test_unactuated_dofs() -> None:
    assert unactuated_dofs(B) == []
    # Without T7 the two remaining vertical thrusters couple heave and pitch (M = -0.15 Z).
    assert unactuated_dofs(B[:, :6]) == [2, 4]
    # Horizontal thrusters only: heave, roll and pitch cannot be pushed at all.
    assert unactuated_dofs(B[:, :4]) == [2, 3, 4]
    # A pure surge thruster pair alone.
    surge_only = np.zeros((6, 2))
    surge_only[0] = 1.0
    assert unactuated_dofs(surge_only) == [1, 2, 3, 4, 5]


# ---------------------------------------------------------------------------- unsaturated: exact


@settings(max_examples=200, deadline=None)
@given(tau=small_demand)
def test_unsaturated_demand_reproduced_exactly_by_both(tau: np.ndarray) -> None:
    f_ref = np.linalg.pinv(B) @ tau
    assert np.all(f_ref < F_MAX) and np.all(f_ref > F_MIN)
    f_pinv = PINV.allocate(tau)
    np.testing.assert_allclose(B @ f_pinv, tau, atol=1e-9, rtol=0)
    for allocator in (FLAT, PRIORITY):
        result = allocator.allocate(tau)
        np.testing.assert_allclose(result.achieved, tau, atol=1e-9, rtol=0)
        np.testing.assert_allclose(result.thrust, f_pinv, atol=1e-12, rtol=0)  # the minimum-norm one
        assert not result.saturated.any()
        np.testing.assert_allclose(result.unmet, 0.0, atol=1e-9)


def test_unsaturated_is_pinv_even_with_dof_weights() -> None:
    tau = np.array([10.0, -5.0, 8.0, 1.0, -0.5, 3.0])
    weighted = ConstrainedAllocator(B, LO, HI, dof_weights=[1, 2, 10, 0.5, 0.5, 5], priorities=DEPTH_YAW_FIRST)
    np.testing.assert_allclose(weighted.allocate(tau).thrust, np.linalg.pinv(B) @ tau, atol=1e-12)


# ---------------------------------------------------------------------------- saturated


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tau=demand, w=weights)
def test_constrained_never_worse_than_clipped_pinv(tau: np.ndarray, w: np.ndarray) -> None:
    allocator = ConstrainedAllocator(B, LO, HI, dof_weights=w)
    result = allocator.allocate(tau)
    f = result.thrust
    assert np.all(f <= HI) and np.all(f >= LO)
    assert weighted_error(f, tau, w) <= weighted_error(PINV.allocate(tau), tau, w) + 1e-9
    np.testing.assert_allclose(result.achieved, B @ f, atol=1e-12)
    np.testing.assert_allclose(result.unmet, tau - B @ f, atol=1e-12)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tau=demand)
def test_priority_dofs_met_exactly_when_feasible_alone(tau: np.ndarray) -> None:
    result = PRIORITY.allocate(tau)
    f = result.thrust
    assert np.all(f <= HI) and np.all(f >= LO)
    ones = np.ones(6)
    # The top group is the best the box allows for it, so never worse than clipping there...
    assert weighted_error(f, tau, ones, [2, 5]) <= weighted_error(PINV.allocate(tau), tau, ones, [2, 5]) + 1e-9
    # ...and exact when depth and yaw are achievable on their own; the rest give way.
    if feasible_alone([2, 5], tau):
        np.testing.assert_allclose(result.unmet[[2, 5]], 0.0, atol=1e-6)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tau=priority_feasible_demand)
def test_priority_kept_while_everything_else_saturates(tau: np.ndarray) -> None:
    assume(feasible_alone([2, 5], tau))
    result = PRIORITY.allocate(tau)
    assert np.all(result.thrust <= HI) and np.all(result.thrust >= LO)
    np.testing.assert_allclose(result.unmet[[2, 5]], 0.0, atol=1e-6)


def test_clipping_bends_the_wrench_priorities_do_not() -> None:
    """Full-ahead surge plus a yaw demand: clipping loses the yaw, the priority stack keeps it."""
    tau = np.array([200.0, 0.0, 0.0, 0.0, 0.0, 30.0])
    clipped = B @ PINV.allocate(tau)
    assert abs(tau[5] - clipped[5]) > 10.0  # pinv + clip drops more than a third of the yaw moment
    result = PRIORITY.allocate(tau)
    assert result.unmet[5] == pytest.approx(0.0, abs=1e-9)
    assert result.unmet[0] > 0.0  # surge gives way
    # What surge is left: front and aft pairs split 36.3 / 36.3 - N/(2C) (the notes' algebra).
    arm = LX * math.sin(ALPHA) + LY * math.cos(ALPHA)
    x_left = math.cos(ALPHA) * (4 * F_MAX - 30.0 / arm)
    assert result.achieved[0] == pytest.approx(x_left, abs=1e-6)
    assert result.saturated.tolist() == [False, True, True, False, False, False, False]


def test_infeasible_depth_does_not_cost_feasible_yaw() -> None:
    """Depth beyond the vertical thrusters' reach; yaw (same stage, other thrusters) still exact."""
    tau = np.array([200.0, 30.0, 150.0, 5.0, 5.0, 60.0])
    result = PRIORITY.allocate(tau)
    assert result.achieved[2] == pytest.approx(3 * F_MAX, abs=1e-9)
    assert result.unmet[5] == pytest.approx(0.0, abs=1e-7)


def _reference_second_stage(tau: np.ndarray) -> float:
    """Stage-2 optimum by an independent route: bvls for stage 1, then SLSQP with stage 1 held."""
    s1 = lsq_linear(B[[2, 5]], tau[[2, 5]], bounds=(LO, HI), method="bvls", tol=1e-14)
    held = B[[2, 5]] @ s1.x
    rows = [0, 1, 3, 4]
    best = math.inf
    for x0 in (s1.x, PRIORITY.allocate(tau).thrust):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = minimize(
                lambda f: float(np.sum((B[rows] @ f - tau[rows]) ** 2)),
                x0,
                jac=lambda f: 2.0 * B[rows].T @ (B[rows] @ f - tau[rows]),
                method="SLSQP",
                bounds=list(zip(LO, HI, strict=True)),
                constraints=[{"type": "eq", "fun": lambda f: B[[2, 5]] @ f - held, "jac": lambda f: B[[2, 5]]}],
                options={"ftol": 1e-15, "maxiter": 500},
            )
        if np.max(np.abs(B[[2, 5]] @ sol.x - held)) < 1e-7:
            best = min(best, math.sqrt(sol.fun))
    return best


def test_second_stage_is_optimal_given_the_first() -> None:
    rng = np.random.default_rng(2017)
    for _ in range(40):
        tau = rng.uniform(-3.0, 3.0, 6) * CAPACITY
        ours = weighted_error(PRIORITY.allocate(tau).thrust, tau, np.ones(6), [0, 1, 3, 4])
        assert ours <= _reference_second_stage(tau) + 1e-6


@settings(max_examples=100, deadline=None)
@given(tau=demand)
def test_saturated_solution_has_minimum_norm_along_the_null_space(tau: np.ndarray) -> None:
    """Front and aft horizontal pairs can fight ((1, 1, -1, -1) is null(B)); the allocator does
    not: moving along the null space either grows the thrust norm or leaves the box."""
    f = FLAT.allocate(tau).thrust
    null = np.array([1.0, 1.0, -1.0, -1.0, 0.0, 0.0, 0.0]) / 2.0
    np.testing.assert_allclose(B @ null, 0.0, atol=1e-15)
    slope = float(f @ null)
    if abs(slope) > 1e-6:
        step = -np.sign(slope) * 1e-4 * null
        moved = f + step
        assert np.any(moved > HI + 1e-12) or np.any(moved < LO - 1e-12)


def test_result_flags_and_types() -> None:
    result = FLAT.allocate(np.array([500.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    assert isinstance(result, AllocationResult)
    np.testing.assert_allclose(result.thrust[:4], F_MAX)
    assert result.saturated.tolist() == [True] * 4 + [False] * 3
    assert result.unmet[0] == pytest.approx(500.0 - 4 * F_MAX * math.cos(ALPHA), abs=1e-9)


# ---------------------------------------------------------------------------- fast path vs reference


SOLVER_CASES = [(None, None), (DEPTH_YAW_FIRST, None), ([[2, 3, 4, 5], [0, 1]], [1, 2, 10, 0.5, 0.5, 5]),
                ([[5], [2], [0], [1], [3], [4]], None)]


@pytest.mark.parametrize(("priorities", "w"), SOLVER_CASES)
def test_active_set_path_matches_the_bvls_reference(priorities, w) -> None:
    """Same unique optimum by two routes: the verified active-set path and the multiplier loop."""
    fast = ConstrainedAllocator(B, LO, HI, dof_weights=w, priorities=priorities)
    reference = ConstrainedAllocator(B, LO, HI, dof_weights=w, priorities=priorities, solver="bvls")
    rng = np.random.default_rng(2017)
    saturated = 0
    for _ in range(150):
        tau = rng.uniform(-3.0, 3.0, 6) * CAPACITY
        result = fast.allocate(tau)
        saturated += bool(result.saturated.any())
        np.testing.assert_allclose(result.thrust, reference.allocate(tau).thrust, atol=1e-9, rtol=0)
    assert saturated > 100
    assert fast.fallbacks <= 3  # the fast path decides (almost) every saturated demand itself


def test_active_set_path_on_a_rank_deficient_layout() -> None:
    """Without T7, heave and pitch only move together: lexicographic map instead of B⁺, same answer."""
    b6 = B[:, :6]
    fast = ConstrainedAllocator(b6, LO[:6], HI[:6], priorities=DEPTH_YAW_FIRST)
    reference = ConstrainedAllocator(b6, LO[:6], HI[:6], priorities=DEPTH_YAW_FIRST, solver="bvls")
    rng = np.random.default_rng(7)
    for _ in range(60):
        tau = rng.uniform(-2.0, 2.0, 6) * CAPACITY
        np.testing.assert_allclose(fast.allocate(tau).thrust, reference.allocate(tau).thrust, atol=1e-9)


def test_degenerate_tiny_priority_demand_is_met_exactly() -> None:
    """Found by hypothesis: saturated surge/sway plus a 5e-8 N·m yaw demand. All four horizontal
    thrusters at full ahead give zero yaw; the optimum backs one off by ~1e-7 N to keep the yaw."""
    tau = np.array([2.0, -2.0, 0.0, 0.0, 0.0, 1e-09]) * CAPACITY
    result = PRIORITY.allocate(tau)
    assert abs(result.unmet[5]) <= 1e-12
    assert weighted_error(result.thrust, tau, np.ones(6), [2, 5]) <= weighted_error(
        PINV.allocate(tau), tau, np.ones(6), [2, 5]
    )


def test_allocate_depends_on_the_demand_alone() -> None:
    """No warm start: a fresh allocator and one with a long history return identical bits."""
    rng = np.random.default_rng(3)
    history = rng.uniform(-3.0, 3.0, (300, 6)) * CAPACITY
    used = ConstrainedAllocator(B, LO, HI, priorities=DEPTH_YAW_FIRST)
    for tau in history:
        used.allocate(tau)
    for tau in history[::-7]:
        fresh = ConstrainedAllocator(B, LO, HI, priorities=DEPTH_YAW_FIRST)
        np.testing.assert_array_equal(fresh.allocate(tau).thrust, used.allocate(tau).thrust)


# ---------------------------------------------------------------------------- input checks


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(ValueError, match="6 x N"):
        PseudoInverseAllocator(B[:5], LO, HI)
    with pytest.raises(ValueError, match="f_min > f_max"):
        ConstrainedAllocator(B, HI, LO)
    with pytest.raises(ValueError, match="6 entries"):
        FLAT.allocate(np.zeros(5))
    with pytest.raises(ValueError, match="finite"):
        PRIORITY.allocate(np.array([np.nan, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="outside 0..5"):
        ConstrainedAllocator(B, LO, HI, priorities=[[2, 6]])
    with pytest.raises(ValueError, match="twice"):
        ConstrainedAllocator(B, LO, HI, priorities=[[2, 5], [5]])
    with pytest.raises(ValueError, match="dof_weights"):
        ConstrainedAllocator(B, LO, HI, dof_weights=[1, 1, 1, 1, 1, -1])
    with pytest.raises(ValueError, match="solver"):
        ConstrainedAllocator(B, LO, HI, solver="qp")


def test_unlisted_dofs_form_the_last_group() -> None:
    allocator = ConstrainedAllocator(B, LO, HI, priorities=[[2, 3, 4, 5]])
    assert allocator.groups == [[2, 3, 4, 5], [0, 1]]

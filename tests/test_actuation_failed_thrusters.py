"""Allocation without failed thrusters (allocation.ReducedAllocator) on the iBubble layout.

iBubble: T1..T4 horizontal at (±0.45, ±0.35) m, 30° off the surge axis, T5..T7 vertical. With
T3 (aft port) dead, T1, T2, T4 still span surge, sway and yaw (their 3 × 3 block has determinant
-4·cos30°·sin30°·arm ≠ 0, arm = 0.45 sin30° + 0.35 cos30° = 0.528 m), so every unsaturated demand
is met exactly; pure surge then comes from the two front thrusters alone, f1 = f2 = X / (2 cos30°).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.actuators import allocation_matrix
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_control.allocation import (
    AllocationResult,
    ConstrainedAllocator,
    PseudoInverseAllocator,
    ReducedAllocator,
    unactuated_dofs,
)

pytestmark = pytest.mark.unit

THRUSTERS = load_vehicle(vehicle_file("ibubble")).thrusters
NAMES = [t.name for t in THRUSTERS]
B = allocation_matrix(THRUSTERS)
F_MIN = np.array([t.min_thrust for t in THRUSTERS])
F_MAX = np.array([t.max_thrust for t in THRUSTERS])
T1, T2, T3, T4, T5, T6, T7 = range(7)
SURGE, SWAY, HEAVE, ROLL, PITCH, YAW = range(6)
COS30 = math.cos(math.radians(30.0))


def constrained(B_r, lo, hi):
    return ConstrainedAllocator(B_r, lo, hi, priorities=[[2, 3, 4, 5], [0, 1]])


BUILDERS = {"constrained": constrained, "pseudo_inverse": PseudoInverseAllocator}


def thrust_of(result) -> np.ndarray:
    return result.thrust if isinstance(result, AllocationResult) else np.asarray(result)


@pytest.mark.parametrize("kind", sorted(BUILDERS))
def test_a_dead_horizontal_thruster_leaves_surge_sway_yaw_exact(kind: str) -> None:
    allocator = ReducedAllocator(BUILDERS[kind], B, F_MIN, F_MAX, [T3])
    assert allocator.unactuated == []
    np.testing.assert_array_equal(allocator.B_remaining, B[:, [T1, T2, T4, T5, T6, T7]])
    for tau in ([30.0, 0.0, 0.0, 0.0, 0.0, 0.0], [20.0, 6.0, 0.0, 0.0, 0.0, -3.0], [-10.0, -4.0, 15.0, 0.5, -1.0, 2.0]):
        tau = np.array(tau)
        f = thrust_of(allocator.allocate(tau))
        assert f[T3] == 0.0
        assert np.all(f >= F_MIN) and np.all(f <= F_MAX)  # unsaturated
        np.testing.assert_allclose(allocator.B_remaining @ np.delete(f, T3), tau, rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(B @ f, tau, rtol=0.0, atol=1e-9)
    pure = thrust_of(allocator.allocate(np.array([30.0, 0, 0, 0, 0, 0])))
    np.testing.assert_allclose(pure[[T1, T2, T4]], [30.0 / (2 * COS30), 30.0 / (2 * COS30), 0.0], atol=1e-9)


def test_the_reduced_constrained_allocator_is_the_constrained_allocator_on_the_remaining_columns() -> None:
    """Also when saturated: 100 N surge needs 57.7 N per front thruster, more than 36.3 N."""
    keep = [T1, T2, T4, T5, T6, T7]
    reduced = ReducedAllocator(constrained, B, F_MIN, F_MAX, [T3])
    direct = constrained(B[:, keep], F_MIN[keep], F_MAX[keep])
    for tau in (np.array([100.0, 0, 0, 0, 0, 0]), np.array([60.0, 20.0, 40.0, 2.0, 3.0, 20.0])):
        got, want = reduced.allocate(tau), direct.allocate(tau)
        np.testing.assert_array_equal(got.thrust[keep], want.thrust)
        assert got.thrust[T3] == 0.0 and not got.saturated[T3]
        np.testing.assert_array_equal(got.saturated[keep], want.saturated)
        np.testing.assert_array_equal(got.achieved, want.achieved)
        np.testing.assert_array_equal(got.unmet, want.unmet)
    saturated = reduced.allocate(np.array([100.0, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(saturated.thrust[[T1, T2]], [36.3, 36.3], atol=1e-9)
    assert saturated.achieved[SURGE] == pytest.approx(2 * 36.3 * COS30, abs=1e-9)  # 62.9 N of 100


@pytest.mark.parametrize(
    ("failed", "unactuated"),
    [
        ([], []),
        ([T3], []),
        # two verticals left: no combination of T6, T7 isolates heave, roll or pitch
        ([T5], [HEAVE, ROLL, PITCH]),
        # T1, T2 (front pair, mirrored directions): their sum is pure surge, their difference sway + yaw
        ([T3, T4], [SWAY, YAW]),
        # T1, T4 (starboard pair, same yaw arm sign): their difference is pure sway, their sum surge + yaw
        ([T2, T3], [SURGE, YAW]),
        # T5, T6 (front verticals): their difference is pure roll, their sum heave + pitch
        ([T7], [HEAVE, PITCH]),
        ([T1, T2, T3], [SURGE, SWAY, YAW]),
        ([T5, T6, T7], [HEAVE, ROLL, PITCH]),
        (list(range(7)), list(range(6))),
    ],
)
def test_which_dofs_become_unactuated(failed: list[int], unactuated: list[int]) -> None:
    allocator = ReducedAllocator(PseudoInverseAllocator, B, F_MIN, F_MAX, failed)
    assert allocator.unactuated == unactuated
    if failed and len(failed) < 7:
        assert unactuated_dofs(np.delete(B, failed, axis=1)) == unactuated


def test_with_every_thruster_failed_nothing_is_commanded() -> None:
    allocator = ReducedAllocator(constrained, B, F_MIN, F_MAX, range(7))
    result = allocator.allocate(np.array([10.0, 0, 5.0, 0, 0, 1.0]))
    assert not np.any(result.thrust) and not np.any(result.achieved)
    np.testing.assert_array_equal(result.unmet, [10.0, 0, 5.0, 0, 0, 1.0])
    assert allocator.fallbacks == 0


def test_bad_failed_indices_are_refused() -> None:
    with pytest.raises(ValueError, match="outside"):
        ReducedAllocator(constrained, B, F_MIN, F_MAX, [7])
    with pytest.raises(ValueError, match="finite"):
        ReducedAllocator(constrained, B, F_MIN, F_MAX, [T3]).allocate(np.array([math.nan, 0, 0, 0, 0, 0]))

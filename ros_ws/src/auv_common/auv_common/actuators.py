"""Thruster geometry: allocation matrix τ = B T and what the thruster set can do.

B is built from positions and directions, never typed in, so the allocation matrix printed in a
thesis (iBubble eq. 2.16) becomes a test of the vehicle file rather than a second source of truth.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from auv_common.vehicle import Thruster


def allocation_matrix(thrusters: Sequence[Thruster]) -> np.ndarray:
    """(6, N) matrix, column i = [d_i; r_i × d_i] in FRD: the wrench of 1 N on thruster i."""
    B = np.zeros((6, len(thrusters)))
    for i, thruster in enumerate(thrusters):
        B[:3, i] = thruster.direction
        B[3:, i] = np.cross(thruster.position, thruster.direction)
    return B


def actuated_dofs(B: np.ndarray, tol: float = 1e-9) -> list[bool]:
    """Per DOF, whether the unit wrench e_j lies in the column space of B (||B B⁺ e_j − e_j|| < tol)."""
    B = np.asarray(B, dtype=float)
    projector = B @ np.linalg.pinv(B)
    return [bool(np.linalg.norm(projector[:, j] - np.eye(B.shape[0])[:, j]) < tol) for j in range(B.shape[0])]


def max_pure_wrench(
    B: np.ndarray, lower: Sequence[float], upper: Sequence[float], direction: Sequence[float]
) -> tuple[float, np.ndarray]:
    """Largest s >= 0 with B T = s·direction and lower <= T <= upper, and a T that achieves it.

    This is the honest "full thrust" in one DOF: all other DOFs stay exactly zero, so e.g. pure
    sway on the iBubble is limited by the weaker reverse thrust of half its horizontal thrusters.
    s comes from a linear programme; T is the minimum-norm B⁺(s·direction) when that respects the
    limits (the LP vertex may needlessly load thrusters along the null space of B).
    """
    B = np.asarray(B, dtype=float)
    n = B.shape[1]
    d = np.asarray(direction, dtype=float).reshape(-1, 1)
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = [(float(lo), float(hi)) for lo, hi in zip(lower, upper, strict=True)] + [(0.0, None)]
    from scipy.optimize import linprog  # imported here: a node that never asks pays nothing at start-up

    result = linprog(cost, A_eq=np.hstack([B, -d]), b_eq=np.zeros(B.shape[0]), bounds=bounds, method="highs")
    if not result.success:
        raise ValueError(f"max_pure_wrench: linear programme failed: {result.message}")
    s = float(result.x[-1])
    thrust = np.linalg.pinv(B) @ (s * d[:, 0])
    feasible = np.allclose(B @ thrust, s * d[:, 0], atol=1e-9 * max(1.0, s))
    margin = 1e-9 * max(1.0, float(np.max(np.abs(upper))), float(np.max(np.abs(lower))))
    if feasible and np.all(thrust >= np.asarray(lower) - margin) and np.all(thrust <= np.asarray(upper) + margin):
        return s, np.clip(thrust, lower, upper)
    return s, np.asarray(result.x[:-1])

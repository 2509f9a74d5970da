"""Thrust allocation: body wrench τ (FRD, [X, Y, Z, K, M, N]) -> per-thruster thrust f, τ = B f.

Two allocators share one interface (allocators.Allocator: `thrust(τ)`, `unactuated`, `fallbacks`;
registered by name in allocators.ALLOCATORS):

* `PseudoInverseAllocator` is the classic baseline (UUV Simulator's thruster manager):
  f = clip(B⁺ τ). Clipping each thruster on its own bends the achieved wrench: a saturated
  surge demand can eat the yaw moment, and nothing says which DOF gave way.
* `ConstrainedAllocator` solves the bounded least-squares problem instead, optionally as a
  lexicographic (prioritised) stack: depth and heading first, the rest with what is left.

Lexicographic method. For DOF groups G1 > G2 > ... the problem is
  stage k: minimise ||W_k (B_k f - τ_k)||²  s.t.  f_min <= f <= f_max  and no earlier stage
  gets worse;  last stage: minimise ||f||² among all those solutions.
Each stage's optimum is unique *in (weighted) wrench space* (a strictly convex function of
W_k B_k f over a convex set), so "stage j does not get worse" is exactly the linear equality
W_j B_j f = W_j B_j f_j* (the wrench it achieved). Stage k is therefore a bounded least-squares problem with linear
equalities. It is solved by the method of multipliers on top of `scipy.optimize.lsq_linear`
('bvls', an exact active-set solver for box constraints): the equalities enter as rows of
weight 1 whose targets are shifted by the accumulated residual, against the stage objective at
weight 1e-4, so each multiplier update shrinks the equality residual by ~1e-8 for a
well-conditioned B. After every bvls solve, the thrusters it left free are re-solved exactly by
a chain of SVD null-space least squares with the others on their bounds (the same stack
without bounds: a convex problem keeps its optimum when inactive constraints are dropped).
That exact answer is taken as soon as it stays in the box, holds the earlier stages and is no
worse on stage k; on the iBubble this happens after the first solve, so a saturated demand
costs one bvls per stage. The minimum-norm rule is simply the last stage (objective ||f||²).

Speed. That multiplier path ("bvls") is the robust reference and costs 0.5-1 ms per saturated
demand, mostly solver overhead. The default path ("active_set", module `active_set`) guesses the
bound set with one NNLS on a weighted stand-in problem, solves the stack exactly on it and accepts
the answer only after checking the KKT conditions of every stage; repairs a wrong guess a few
times and otherwise falls back to "bvls" (counted in `fallbacks`). Both return the same optimum
(it is unique), and `allocate` depends on τ alone: no warm start, nothing carried between calls.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from auv_control.active_set import PrioritySolver, solve_and_null

__all__ = [
    "AllocationResult",
    "ConstrainedAllocator",
    "PseudoInverseAllocator",
    "ReducedAllocator",
    "unactuated_dofs",
]

N_DOF = 6
_BOUND_TOL = 1e-9  # a thruster within this of a bound counts as saturated
_RANK_TOL = 1e-10  # singular values of normalised stage matrices below this are zero
_AL_WEIGHT = 1e-4  # stage objective weight against the held (equality) rows in the multiplier loop
_AL_TOL = 1e-11  # equality residual (normalised rows) at which the multiplier loop stops
_AL_MAX_ITER = 12
SOLVERS = ("active_set", "bvls")


@dataclass(frozen=True)
class AllocationResult:
    """What the allocator decided: thrusts, the wrench they make, and what was given up.

    thrust (N,): per-thruster force. achieved (6,): B @ thrust. saturated (N,): thruster at a
    bound (within 1e-9). unmet (6,): demand minus achieved, the wrench the vehicle will miss.
    """

    thrust: np.ndarray
    achieved: np.ndarray
    saturated: np.ndarray
    unmet: np.ndarray


def _check_problem(B: np.ndarray, f_min: np.ndarray, f_max: np.ndarray) -> tuple[np.ndarray, ...]:
    B = np.array(B, dtype=float)
    if B.ndim != 2 or B.shape[0] != N_DOF or B.shape[1] < 1:
        raise ValueError(f"allocation matrix must be 6 x N with N >= 1, got shape {B.shape}")
    n = B.shape[1]
    lo = np.broadcast_to(np.asarray(f_min, dtype=float), (n,)).copy()
    hi = np.broadcast_to(np.asarray(f_max, dtype=float), (n,)).copy()
    if not (np.all(np.isfinite(B)) and np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("allocation matrix and thrust limits must be finite")
    if np.any(lo > hi):
        bad = np.flatnonzero(lo > hi).tolist()
        raise ValueError(f"f_min > f_max for thrusters {bad}")
    return B, lo, hi


def _check_tau(tau: np.ndarray) -> np.ndarray:
    tau = np.asarray(tau, dtype=float).reshape(-1)
    if tau.shape != (N_DOF,):
        raise ValueError(f"wrench must have 6 entries [X, Y, Z, K, M, N], got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        raise ValueError(f"wrench must be finite, got {tau}")
    return tau


def _saturated(f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return (f >= hi - _BOUND_TOL) | (f <= lo + _BOUND_TOL)


def unactuated_dofs(B: np.ndarray) -> list[int]:
    """DOFs the thrusters cannot push on their own: j is actuated iff e_j lies in range(B).

    A DOF that only moves together with others (e.g. roll on a vehicle whose only vertical
    thrusters sit on the centre line) is reported too, since no thrust gives it alone.
    """
    B = np.asarray(B, dtype=float)
    if B.ndim != 2 or B.shape[0] != N_DOF:
        raise ValueError(f"allocation matrix must be 6 x N, got shape {B.shape}")
    projector = B @ np.linalg.pinv(B, rcond=_RANK_TOL)
    residual = np.linalg.norm(np.eye(N_DOF) - projector, axis=0)
    return [j for j in range(N_DOF) if residual[j] > 1e-9]


class PseudoInverseAllocator:
    """Baseline f = clip(B⁺ τ): exact and minimum-norm when unsaturated, wrench-bending when not."""

    def __init__(self, B: np.ndarray, f_min: np.ndarray, f_max: np.ndarray) -> None:
        self.B, self.f_min, self.f_max = _check_problem(B, f_min, f_max)
        self.B_pinv = np.linalg.pinv(self.B)

    @property
    def n_thrusters(self) -> int:
        return self.B.shape[1]

    fallbacks = 0  # no slow path to fall back to

    @property
    def unactuated(self) -> list[int]:
        return unactuated_dofs(self.B)

    def allocate(self, tau: np.ndarray) -> np.ndarray:
        """Per-thruster thrust, each clipped to its own limits."""
        return np.clip(self.B_pinv @ _check_tau(tau), self.f_min, self.f_max)

    def thrust(self, tau: np.ndarray) -> np.ndarray:
        """Per-thruster thrust (N): the Allocator interface."""
        return self.allocate(tau)


class ConstrainedAllocator:
    """Bounded, weighted, optionally prioritised least-squares allocation (see module docstring).

    dof_weights (6,): W in ||W (B f - τ)||, relative importance inside a priority group.
    priorities: DOF-index groups, highest first, e.g. [[2, 5], [0, 1, 3, 4]] (depth & yaw
    first). DOFs not listed form a last group; None means one group with all six DOFs.
    Unsaturated demands return B⁺ τ exactly (it is then the lexicographic optimum).
    solver: "active_set" (fast, verified, default) or "bvls" (the reference multiplier loop).
    """

    def __init__(
        self,
        B: np.ndarray,
        f_min: np.ndarray,
        f_max: np.ndarray,
        dof_weights: Sequence[float] | np.ndarray | None = None,
        priorities: Sequence[Sequence[int]] | None = None,
        solver: str = "active_set",
    ) -> None:
        self.B, self.f_min, self.f_max = _check_problem(B, f_min, f_max)
        if solver not in SOLVERS:
            raise ValueError(f"unknown allocation solver {solver!r}, known: {list(SOLVERS)}")
        self.solver = solver
        weights = np.ones(N_DOF) if dof_weights is None else np.asarray(dof_weights, dtype=float).reshape(-1)
        if weights.shape != (N_DOF,) or not np.all(np.isfinite(weights)) or np.any(weights < 0.0):
            raise ValueError(f"dof_weights must be 6 finite non-negative numbers, got {dof_weights}")
        self.dof_weights = weights
        self.groups = self._check_priorities(priorities)
        # Stage matrices C_k = W_k B_k (for the reported errors) and their normalised versions
        # S_k = C_k / ||C_k||, with the minimum-norm stage I / max|f| appended, for the solves.
        self._rows = [np.array(g, dtype=int) for g in self.groups]
        self._C = [weights[r, None] * self.B[r] for r in self._rows]
        self._scale = [max(float(np.linalg.norm(c, 2)), 1e-12) for c in self._C]
        f_scale = max(1.0, float(np.max(np.abs(np.r_[self.f_min, self.f_max]))))
        self._S = [c / sc for c, sc in zip(self._C, self._scale, strict=True)]
        self._S.append(np.eye(self.B.shape[1]) / f_scale)
        self._held = [np.vstack(self._S[:k]) if k else np.zeros((0, self.B.shape[1])) for k in range(len(self._S))]
        self._stacks = [np.vstack([self._held[k], _AL_WEIGHT * S]) for k, S in enumerate(self._S)]
        self.B_pinv = np.linalg.pinv(self.B)
        full_rank = np.linalg.matrix_rank(self.B) == N_DOF
        # Unconstrained lexicographic solution is linear in τ: f = L τ (= B⁺ τ when rank B = 6).
        self._L = self.B_pinv if full_rank else self._lexicographic_map()
        demand_map = np.vstack(
            [weights[r, None] * np.eye(N_DOF)[r] / sc for r, sc in zip(self._rows, self._scale, strict=True)]
        )
        self._fast = PrioritySolver(self._S[:-1], demand_map, self.f_min, self.f_max)
        self.fallbacks = 0  # saturated demands the active-set path handed to bvls (speed statistic)

    @property
    def n_thrusters(self) -> int:
        return self.B.shape[1]

    @property
    def unactuated(self) -> list[int]:
        return unactuated_dofs(self.B)

    @staticmethod
    def _check_priorities(priorities: Sequence[Sequence[int]] | None) -> list[list[int]]:
        if priorities is None:
            return [list(range(N_DOF))]
        groups: list[list[int]] = []
        seen: set[int] = set()
        for group in priorities:
            members = [int(j) for j in group]
            for j in members:
                if not 0 <= j < N_DOF:
                    raise ValueError(f"priority DOF index {j} outside 0..5 (X, Y, Z, K, M, N)")
                if j in seen:
                    raise ValueError(f"priority DOF index {j} listed twice in {priorities}")
                seen.add(j)
            if members:
                groups.append(members)
        rest = [j for j in range(N_DOF) if j not in seen]
        if rest:
            groups.append(rest)
        return groups

    # ------------------------------------------------------------------ exact stack on the free set

    def _polish(self, free: np.ndarray, f_fixed: np.ndarray, targets: list[np.ndarray]) -> np.ndarray:
        """Exact lexicographic solution of stages 0..len(targets)-1 without bounds, then minimum norm.

        Thrusters outside `free` are held at f_fixed. targets[j] is what the normalised rows S_j
        should reach: the demand for the stage being decided, the achieved wrench for earlier
        ones (kept as equalities). Targets may carry several right-hand-side columns (for L).
        """
        cols = targets[0].shape[1:] if targets else ()
        f = np.broadcast_to(f_fixed.reshape((-1,) + (1,) * len(cols)), f_fixed.shape + cols).copy()
        idx = np.flatnonzero(free)
        f[idx] = 0.0
        x = np.zeros((idx.size,) + cols)
        basis = np.eye(idx.size)
        for S, target in zip(self._S, targets, strict=False):
            if basis.shape[1] == 0:
                break
            SF = S[:, idx]
            M = SF @ basis
            z, null = solve_and_null(M, target - S @ f - SF @ x)
            x = x + basis @ z
            basis = basis @ null
        if basis.shape[1]:
            x = x - basis @ (basis.T @ x)  # minimum-norm thrust among the exact solutions
        f[idx] = x
        return f

    def _lexicographic_map(self) -> np.ndarray:
        n = self.n_thrusters
        targets = [
            self.dof_weights[r, None] * np.eye(N_DOF)[r] / sc for r, sc in zip(self._rows, self._scale, strict=True)
        ]
        return self._polish(np.ones(n, dtype=bool), np.zeros(n), targets)

    def _stage_errors(self, f: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Weighted wrench error ||W_k (B_k f - τ_k)|| of each priority group."""
        return np.array(
            [np.linalg.norm(C @ f - self.dof_weights[r] * tau[r]) for r, C in zip(self._rows, self._C, strict=True)]
        )

    # ------------------------------------------------------------------ one stage: multipliers + polish

    def _bvls(self, A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from scipy.optimize import lsq_linear  # imported on first use: start-up stays light

        with np.errstate(divide="ignore", invalid="ignore"):  # bvls's step-length ratios hit 0/0 harmlessly
            sol = lsq_linear(
                A, b, bounds=(self.f_min, self.f_max), method="bvls", tol=1e-15, max_iter=4 * self.n_thrusters
            )
        return np.clip(sol.x, self.f_min, self.f_max), np.asarray(sol.active_mask)

    def _solve_stage(self, k: int, demand: np.ndarray, achieved: list[np.ndarray]) -> np.ndarray:
        """Stage k: best S_k f -> demand over the box, earlier stages held at what they achieved."""
        held = np.concatenate(achieved) if achieved else np.zeros(0)
        shift = np.zeros_like(held)
        for _ in range(_AL_MAX_ITER):
            f, active = self._bvls(self._stacks[k], np.concatenate([held + shift, _AL_WEIGHT * demand]))
            exact = self._exact_on_free_set(k, f, active, demand, achieved, held)
            if exact is not None:
                return exact
            residual = self._held[k] @ f - held
            if not residual.size or np.max(np.abs(residual)) <= _AL_TOL:
                return f
            shift -= residual
        return f

    def _exact_on_free_set(
        self,
        k: int,
        f: np.ndarray,
        active: np.ndarray,
        demand: np.ndarray,
        achieved: list[np.ndarray],
        held: np.ndarray,
    ) -> np.ndarray | None:
        """Exact re-solve with the bound set bvls settled on, or None if it does not hold up.

        It must stay in the box, keep the earlier stages' wrench to 1e-11 and not lose on stage k
        to the iterate by more than 1e-6 relative (the iterate may buy a sliver of stage k by
        bending the held rows, which the exact answer rightly refuses).
        """
        fixed_at = np.where(active < 0, self.f_min, np.where(active > 0, self.f_max, 0.0))
        exact = self._polish(active == 0, fixed_at, [*achieved, demand])
        if np.any(exact > self.f_max + _BOUND_TOL) or np.any(exact < self.f_min - _BOUND_TOL):
            return None
        exact = np.clip(exact, self.f_min, self.f_max)
        if held.size and np.max(np.abs(self._held[k] @ exact - held)) > _AL_TOL:
            return None
        e_exact = np.linalg.norm(self._S[k] @ exact - demand)
        e_iter = np.linalg.norm(self._S[k] @ f - demand)
        return exact if e_exact <= e_iter + 1e-6 * (1.0 + e_iter) else None

    def _solve_saturated(self, tau: np.ndarray) -> np.ndarray:
        demands = [self.dof_weights[r] * tau[r] / sc for r, sc in zip(self._rows, self._scale, strict=True)]
        demands.append(np.zeros(self.n_thrusters))
        f: np.ndarray | None = None
        achieved: list[np.ndarray] = []
        for k, (S, demand) in enumerate(zip(self._S, demands, strict=True)):
            met = f is not None and np.linalg.norm(S @ f - demand) <= 1e-13 * (1.0 + np.linalg.norm(demand))
            if not met:  # a stage the current solution already meets exactly has nothing to decide
                f = self._solve_stage(k, demand, achieved)
            achieved.append(S @ f)
        assert f is not None
        return f

    def _solve_fast(self, tau: np.ndarray) -> np.ndarray:
        """Active-set path; when it gives up, bvls, then the active-set proof seeded by bvls's answer.

        The second pass sharpens bvls in degenerate cases (its bound mask has a tolerance), and
        otherwise returns bvls's answer unchanged.
        """
        f = self._fast.solve(tau)
        if f is None:
            self.fallbacks += 1
            reference = self._solve_saturated(tau)
            f = self._fast.solve(tau, start=reference)
            if f is None:
                f = reference
        return f

    # ------------------------------------------------------------------ public

    def allocate(self, tau: np.ndarray) -> AllocationResult:
        """Thrusts within limits that meet the priority groups in order, best effort below."""
        tau = _check_tau(tau)
        f = self._L @ tau
        if np.any(f > self.f_max) or np.any(f < self.f_min):
            f = self._solve_fast(tau) if self.solver == "active_set" else self._solve_saturated(tau)
        achieved = self.B @ f
        return AllocationResult(
            thrust=f, achieved=achieved, saturated=_saturated(f, self.f_min, self.f_max), unmet=tau - achieved
        )

    def thrust(self, tau: np.ndarray) -> np.ndarray:
        """Per-thruster thrust (N): the Allocator interface."""
        return self.allocate(tau).thrust


class ReducedAllocator:
    """Allocation with failed thrusters: their columns leave B, the rest share the wrench.

    `build(B_r, f_min_r, f_max_r)` makes the inner allocator (either kind above) on the remaining
    columns, so it meets every demand the remaining thrusters can meet exactly (B_r f_r = τ when
    unsaturated and τ in range(B_r)) and prioritises as before when saturated. Failed thrusters
    get exactly 0 N. `unactuated` is re-computed on B_r; with no thruster left every DOF is.
    allocate() returns what the inner allocator returns (AllocationResult or thrust array),
    scattered back to all N thrusters.
    """

    def __init__(
        self,
        build: Callable[[np.ndarray, np.ndarray, np.ndarray], object],
        B: np.ndarray,
        f_min: np.ndarray,
        f_max: np.ndarray,
        failed: Iterable[int],
    ) -> None:
        self.B, self.f_min, self.f_max = _check_problem(B, f_min, f_max)
        n = self.B.shape[1]
        self.failed = sorted({int(i) for i in failed})
        if any(not 0 <= i < n for i in self.failed):
            raise ValueError(f"failed thruster indices {self.failed} outside 0..{n - 1}")
        self.keep = np.array([i for i in range(n) if i not in self.failed], dtype=int)
        self.B_remaining = self.B[:, self.keep]
        self.inner = build(self.B_remaining, self.f_min[self.keep], self.f_max[self.keep]) if self.keep.size else None
        self.unactuated = unactuated_dofs(self.B_remaining) if self.keep.size else list(range(N_DOF))

    @property
    def n_thrusters(self) -> int:
        return self.B.shape[1]

    @property
    def fallbacks(self) -> int:
        return 0 if self.inner is None else int(self.inner.fallbacks)

    def _scatter(self, values: np.ndarray, fill: float | bool = 0.0) -> np.ndarray:
        out = np.full(self.n_thrusters, fill, dtype=np.asarray(values).dtype)
        out[self.keep] = values
        return out

    def allocate(self, tau: np.ndarray) -> AllocationResult | np.ndarray:
        tau = _check_tau(tau)
        if self.inner is None:
            zero = np.zeros(self.n_thrusters)
            return AllocationResult(zero, np.zeros(N_DOF), np.zeros(self.n_thrusters, dtype=bool), tau.copy())
        result = self.inner.allocate(tau)
        if isinstance(result, AllocationResult):
            return AllocationResult(
                thrust=self._scatter(result.thrust),
                achieved=result.achieved,
                saturated=self._scatter(result.saturated, False),
                unmet=result.unmet,
            )
        return self._scatter(np.asarray(result, dtype=float))

    def thrust(self, tau: np.ndarray) -> np.ndarray:
        """Per-thruster thrust (N), 0 for the failed ones: the Allocator interface."""
        tau = _check_tau(tau)
        if self.inner is None:
            return np.zeros(self.n_thrusters)
        return self._scatter(np.asarray(self.inner.thrust(tau), dtype=float))

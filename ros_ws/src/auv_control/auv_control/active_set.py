"""Fast exact path of the prioritised allocator: guess the bound set, solve on it, prove it optimal.

Why: the multiplier loop over scipy's bvls in `allocation` is exact but costs 0.5-1 ms per
saturated demand, most of it in solver overhead. Here the same lexicographic problem (stages
S_k f -> d_k in priority order over the box f_min <= f <= f_max, last stage ||f|| / f_scale) is
solved with about one `scipy.optimize.nnls` call per step, and the answer is *verified*:

1. Guess. One weighted problem stands in for the stack: minimise Σ_k ρ^(2k) ||S_k f - d_k||² over
   the box. The last stage (the identity) gives its matrix M full column rank, so with
   M = U Σ Vᵀ and w = Σ Vᵀ f - Uᵀ r it is a least-distance programme min ||w|| s.t. G w >= h,
   and Lawson & Hanson's LDP theorem (Solving Least Squares Problems, ch. 23) solves that with
   one NNLS on the (n+1) x 2n matrix [Gᵀ; hᵀ]. The bounds NNLS leaves active are the guess.
   ρ trades accuracy of the guess (small ρ) against conditioning (ρ^(K-1) is the weight span).
2. Solve exactly. With the guessed thrusters on their bounds, the stack without bounds on the
   others is a chain of null-space least squares, linear in (τ, fixed thrusts); its matrices
   depend only on the bound pattern and are cached (a pure function: results never depend on
   what was allocated before).
3. Prove. The result is accepted only if it lies in the box and, for every stage k, satisfies
   the KKT conditions of "stage k with the earlier stages held": some λ and μ >= 0 give
   ∇φ_k + H_kᵀ λ = μ on lower bounds, -μ on upper bounds, 0 elsewhere. Projecting onto
   null(H_k) removes λ and leaves one tiny NNLS in μ whose residual must vanish. KKT is
   sufficient for a convex programme with linear constraints, so an accepted answer is the
   lexicographic optimum (to the tolerance) however it was guessed.
4. Repair. Thrusters the first exact solve pushes out of the box are pinned to those bounds
   until it lands inside; then a bound whose multiplier has the wrong sign is released and the
   solution moves toward the new face optimum, stopping at the first bound it meets (a primal
   active-set step with ratio test: each step is a lexicographic descent). After a few releases
   the caller falls back to its robust path.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

__all__ = ["PrioritySolver", "lexicographic_map", "solve_and_null"]

RANK_TOL = 1e-10  # singular values of normalised stage matrices below this are zero
BOUND_TOL = 1e-12  # relative to f_scale: overshoot of the exact solve still taken as on the bound
KKT_TOL = 1e-11  # relative KKT residual accepted as optimal
MAX_STEPS = 8  # released bounds before the caller's robust path
CACHE_SIZE = 256  # bound patterns whose exact-solve matrices are kept


def solve_and_null(M: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm least-squares z of M z = rhs, and an orthonormal basis of null(M).

    M comes from a normalised stage matrix, so an absolute singular-value cut is right: a stage
    already pinned down by earlier ones (M pure round-off) adds nothing.
    """
    u, s, vt = np.linalg.svd(M, full_matrices=True)
    rank = int(np.count_nonzero(s > RANK_TOL))
    z = vt[:rank].T @ ((u[:, :rank].T @ rhs) / s[:rank].reshape((rank,) + (1,) * (rhs.ndim - 1)))
    return z, vt[rank:].T


def lexicographic_map(stages: Sequence[np.ndarray], idx: np.ndarray) -> np.ndarray:
    """P with x = P t: the prioritised least squares of S_k[:, idx] x -> t_k, then minimum norm.

    t stacks the targets of all stages in order; no bounds. Used once per bound pattern.
    """
    total = sum(S.shape[0] for S in stages)
    x = np.zeros((idx.size, total))
    basis = np.eye(idx.size)
    row = 0
    for S in stages:
        rows = S.shape[0]
        if basis.shape[1]:
            SF = S[:, idx]
            target = np.zeros((rows, total))
            target[:, row : row + rows] = np.eye(rows)
            z, null = solve_and_null(SF @ basis, target - SF @ x)
            x = x + basis @ z
            basis = basis @ null
        row += rows
    if basis.shape[1]:
        x = x - basis @ (basis.T @ x)  # minimum norm among the exact solutions
    return x


def _range_projector(H: np.ndarray, n: int) -> np.ndarray:
    """I - Q Qᵀ, Q an orthonormal basis of range(Hᵀ): removes what held stages' multipliers absorb."""
    if H.shape[0] == 0:
        return np.eye(n)
    _, s, vt = np.linalg.svd(H, full_matrices=False)
    q = vt[: int(np.count_nonzero(s > RANK_TOL))].T
    return np.eye(n) - q @ q.T


class PrioritySolver:
    """Guess-solve-prove solver of the lexicographic bounded least squares (module docstring).

    groups: normalised stage matrices S_k (k_rows x n), highest priority first, without the
    minimum-norm stage. demand_map (Σ k_rows x 6): stacked stage targets d = demand_map @ τ.
    """

    def __init__(
        self,
        groups: Sequence[np.ndarray],
        demand_map: np.ndarray,
        f_min: np.ndarray,
        f_max: np.ndarray,
    ) -> None:
        self.f_min, self.f_max = f_min, f_max
        n = f_min.size
        self.n = n
        self.f_scale = max(1.0, float(np.max(np.abs(np.r_[f_min, f_max]))))
        self.bound_tol = BOUND_TOL * self.f_scale
        self.groups = [np.asarray(S, dtype=float) for S in groups]
        self.demand_map = demand_map
        self.S_groups = np.vstack(self.groups)
        self._stage_rows = np.cumsum([0] + [S.shape[0] for S in self.groups])
        stages = [*self.groups, np.eye(n) / self.f_scale]
        held = [np.vstack(stages[:k]) if k else np.zeros((0, n)) for k in range(len(stages))]
        self._projectors = [_range_projector(H, n) for H in held]
        self._init_guess(stages)
        self._maps: OrderedDict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = OrderedDict()

    def _init_guess(self, stages: list[np.ndarray]) -> None:
        n, K = self.n, len(stages)
        rho = max(1e-2, 1e-6 ** (1.0 / (K - 1)))
        omega = np.concatenate([np.full(S.shape[0], rho**k) for k, S in enumerate(stages)])
        M = omega[:, None] * np.vstack(stages)
        u, s, vt = np.linalg.svd(M, full_matrices=False)
        K_w = vt.T / s  # f = K_w (w + Uᵀ r)
        demand_full = np.vstack([self.demand_map, np.zeros((n, self.demand_map.shape[1]))])
        self._f_weighted = K_w @ u.T @ (omega[:, None] * demand_full)  # unconstrained weighted optimum per τ
        self._ldp = np.zeros((n + 1, 2 * n))
        self._ldp[:n, :n] = K_w.T  # f >= f_min
        self._ldp[:n, n:] = -K_w.T  # -f >= -f_max
        self._ldp_rhs = np.zeros(n + 1)
        self._ldp_rhs[n] = 1.0

    # ------------------------------------------------------------------ 1. guess

    def guess(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(at_min, at_max) masks of the weighted stand-in problem (one NNLS)."""
        n = self.n
        f_u = self._f_weighted @ tau
        E = self._ldp.copy()
        E[n, :n] = self.f_min - f_u
        E[n, n:] = f_u - self.f_max
        from scipy.optimize import nnls  # imported on first use: start-up stays light

        mult, _ = nnls(E, self._ldp_rhs)
        return mult[:n] > 0.0, mult[n:] > 0.0

    # ------------------------------------------------------------------ 2. exact solve on a bound set

    def _free_set_map(self, free: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        key = free.tobytes()
        cached = self._maps.get(key)
        if cached is not None:
            self._maps.move_to_end(key)
            return cached
        idx, fixed = np.flatnonzero(free), np.flatnonzero(~free)
        P = lexicographic_map(self.groups, idx)
        entry = (idx, fixed, P @ self.demand_map, -P @ self.S_groups[:, fixed])
        self._maps[key] = entry
        if len(self._maps) > CACHE_SIZE:
            self._maps.popitem(last=False)
        return entry

    def solve_on(self, tau: np.ndarray, at_min: np.ndarray, at_max: np.ndarray) -> np.ndarray:
        """Exact lexicographic thrust with the masked thrusters on their bounds, the rest free."""
        idx, fixed, A, C = self._free_set_map(~(at_min | at_max))
        f = np.where(at_min, self.f_min, self.f_max)
        f[idx] = A @ tau + C @ f[fixed]
        return f

    # ------------------------------------------------------------------ 3. proof

    def _bound_columns(self, at_min: np.ndarray, at_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices and signs of the admissible multiplier directions (+e_i at f_min, -e_i at f_max)."""
        lo, hi = np.flatnonzero(at_min), np.flatnonzero(at_max)
        return np.concatenate([lo, hi]), np.concatenate([np.ones(lo.size), -np.ones(hi.size)])

    def violated_stage(
        self, f: np.ndarray, tau: np.ndarray, at_min: np.ndarray, at_max: np.ndarray
    ) -> tuple[int, np.ndarray, np.ndarray] | None:
        """None if f is lexicographically optimal, else (stage, P_k g_k, signed bound columns)."""
        target = self.demand_map @ tau
        achieved = self.S_groups @ f
        cols, signs = self._bound_columns(at_min, at_max)
        rows = self._stage_rows
        for k, P in enumerate(self._projectors):
            if k < len(self.groups):
                a, t = achieved[rows[k] : rows[k + 1]], target[rows[k] : rows[k + 1]]
                g = self.groups[k].T @ (a - t)
                scale = 1.0 + math.sqrt(a @ a) + math.sqrt(t @ t)
            else:  # minimum-norm stage, S = I / f_scale
                g = f / self.f_scale**2
                scale = 1.0 + math.sqrt(f @ f) / self.f_scale
            Pg = P @ g
            tol = KKT_TOL * scale
            if Pg @ Pg <= tol * tol:
                continue
            A = P[:, cols] * signs
            from scipy.optimize import nnls

            if cols.size and nnls(A, Pg)[1] <= tol:
                continue
            return k, Pg, A
        return None

    # ------------------------------------------------------------------ 4. the loop

    def solve(self, tau: np.ndarray, start: np.ndarray | None = None) -> np.ndarray | None:
        """Proven lexicographic optimum for τ, or None (the caller's robust path decides).

        start: a thrust vector whose bounds seed the bound set instead of the NNLS guess (e.g. the
        robust path's answer, to certify or sharpen it).
        """
        if start is None:
            at_min, at_max = self.guess(tau)
        else:
            at_min, at_max = start <= self.f_min + self.bound_tol, start >= self.f_max - self.bound_tol
        f = None
        for _ in range(self.n + 1):  # phase 1: pin what leaves the box until the face optimum is inside
            f = self.solve_on(tau, at_min, at_max)
            over, under = f > self.f_max + self.bound_tol, f < self.f_min - self.bound_tol
            if not (over.any() or under.any()):
                break
            at_max, at_min = at_max | over, at_min | under
        else:
            return None
        f = np.clip(f, self.f_min, self.f_max)
        for _ in range(MAX_STEPS):  # phase 2: primal active set, releasing wrong-sign bounds
            violation = self.violated_stage(f, tau, at_min, at_max)
            if violation is None:
                return f
            released = self._release(violation, at_min, at_max)
            if released is None:
                return None
            at_min, at_max = released
            f, at_min, at_max = self._step(f, tau, at_min, at_max)
        return None

    def _step(
        self, f: np.ndarray, tau: np.ndarray, at_min: np.ndarray, at_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Move toward the face optimum, stopping at (and pinning) each bound met on the way.

        Convexity makes every stage no worse along the segment, so each step is a lexicographic
        descent; ends on the (feasible) optimum of the final face.
        """
        for _ in range(self.n + 1):
            target = self.solve_on(tau, at_min, at_max)
            d = target - f
            with np.errstate(divide="ignore", invalid="ignore"):
                room = np.where(d > 0.0, (self.f_max - f) / d, np.where(d < 0.0, (self.f_min - f) / d, np.inf))
            room = np.maximum(room, 0.0)
            block = int(np.argmin(room))
            if room[block] >= 1.0:
                return np.clip(target, self.f_min, self.f_max), at_min, at_max
            f = f + room[block] * d
            at_min, at_max = at_min.copy(), at_max.copy()
            if d[block] > 0.0:
                at_max[block], f[block] = True, self.f_max[block]
            else:
                at_min[block], f[block] = True, self.f_min[block]
        return np.clip(f, self.f_min, self.f_max), at_min, at_max

    def _release(
        self, violation: tuple[int, np.ndarray, np.ndarray], at_min: np.ndarray, at_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Free the bound whose least-squares multiplier is most negative; None if none is."""
        _, Pg, A = violation
        cols, _ = self._bound_columns(at_min, at_max)
        if not cols.size:
            return None
        mu = np.linalg.lstsq(A, Pg, rcond=None)[0]
        worst = int(np.argmin(mu))
        if not mu[worst] < 0.0:
            return None
        i = cols[worst]
        at_min, at_max = at_min.copy(), at_max.copy()
        at_min[i] = at_max[i] = False
        return at_min, at_max

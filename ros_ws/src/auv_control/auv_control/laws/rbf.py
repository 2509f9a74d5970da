"""Gaussian RBF network on a tensor grid of centres, evaluated by separability (Xu et al. 2020 §3.1).

Xu et al. 2020 flies 9⁵ = 59,049 nodes (9 centres per input on [−7, 7], width 20). Evaluated naively,
each step computes 59,049 five-dimensional distances and exponentials (`features_naive`). On a
grid the Gaussian factorises,

    h_j(x) = exp(−‖x − c_j‖² / 2b²) = Π_d exp(−(x_d − c_{j,d})² / 2b²),

so 5 × 9 exponentials and a Kronecker product give the same vector. The weights Ŵ (l × m) are
kept as s·V so that the σ-modification's decay Ŵ ← (1 − γλ dt) Ŵ costs one multiplication of s
instead of a pass over all l·m weights; the learning step is one rank-1 update of V.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GridRbf"]

RENORMALISE_BELOW = 1e-6  # fold s back into V before it underflows


class GridRbf:
    """l = n^d Gaussian nodes on [−span, span]^d, m outputs, weights Ŵ = s·V (see the module docstring)."""

    def __init__(self, dims: int, per_dim: int, span: float, width: float, outputs: int) -> None:
        if dims < 1 or per_dim < 1 or not span > 0.0 or not width > 0.0 or outputs < 1:
            raise ValueError(f"RBF grid needs dims, per_dim, outputs >= 1 and span, width > 0, got "
                             f"{dims}, {per_dim}, {span}, {width}, {outputs}")
        self.dims, self.per_dim, self.width = dims, per_dim, float(width)
        self.centres_1d = np.linspace(-span, span, per_dim) if per_dim > 1 else np.zeros(1)
        self.size = per_dim**dims
        self.outputs = outputs
        self.reset()

    def reset(self) -> None:
        self._v = np.zeros((self.outputs, self.size))  # V transposed: each output's weights contiguous
        self._s = 1.0

    @property
    def weights(self) -> np.ndarray:
        """Ŵ (l × m), materialised (for tests and diagnostics, not the hot path)."""
        return self._s * self._v.T

    def features(self, x: np.ndarray) -> np.ndarray:
        """h(x) (l,) by separability: Kronecker product of the per-input Gaussians."""
        x = np.asarray(x, dtype=float)
        g = np.exp(-((x[:, None] - self.centres_1d[None, :]) ** 2) / (2.0 * self.width**2))
        h = g[0]
        for d in range(1, self.dims):
            h = np.multiply.outer(h, g[d]).ravel()
        return h

    def features_naive(self, x: np.ndarray) -> np.ndarray:
        """The same h(x) from the full (l × d) centre table: the cost the separable form avoids."""
        grids = np.meshgrid(*([self.centres_1d] * self.dims), indexing="ij")
        centres = np.stack([g.ravel() for g in grids], axis=1)
        d2 = np.sum((centres - np.asarray(x, dtype=float)[None, :]) ** 2, axis=1)
        return np.exp(-d2 / (2.0 * self.width**2))

    def output(self, h: np.ndarray) -> np.ndarray:
        """Ŵᵀ h (m,)."""
        return self._s * (self._v @ h)

    def learn(self, h: np.ndarray, error: np.ndarray, gamma: np.ndarray, lam: np.ndarray, dt: float,
              active: np.ndarray) -> None:
        """One Euler step of dŴ_k/dt = γ_k (h e_k − λ_k Ŵ_k) for the outputs k where `active` (per-output γ, λ)."""
        gamma, lam = np.broadcast_to(gamma, (self.outputs,)), np.broadcast_to(lam, (self.outputs,))
        active = np.asarray(active, dtype=bool)
        if not np.any(active):
            return
        decay = np.where(active, 1.0 - gamma * lam * dt, 1.0)
        if np.all(decay == decay[0]):
            self._s *= float(decay[0])
        else:  # per-output decay: fold it into each output's row
            self._v *= decay[:, None]
        gain = np.where(active, gamma * dt * np.asarray(error, dtype=float), 0.0) / self._s
        for k in np.flatnonzero(gain):
            self._v[k] += gain[k] * h
        if abs(self._s) < RENORMALISE_BELOW:
            self._v *= self._s
            self._s = 1.0

    def shift_output(self, h: np.ndarray, delta: np.ndarray) -> None:
        """Minimum-norm change of Ŵ that adds delta to Ŵᵀh (bumpless seeding)."""
        hh = float(h @ h)
        if hh > 0.0:
            self._v += np.multiply.outer(np.asarray(delta, dtype=float) / (hh * self._s), h)

"""Start-up gain design of Chism's cross-track sliding-mode autopilot (Chism 1990 notes §1.9, §3.1, §7).

Why at start-up: the gains are a function of the vehicle and the speed, not numbers to type in.
The vehicle file gives the prime coefficients; this module builds the thesis's linear design
model (eq. 2.1) at the design speed u and places the poles:

    ψ̇ = r,   v̇ = a11 u v + a12 u r + b1 u² δ,   ṙ = a21 u v + a22 u r + b2 u² δ,   ẏ = v + u ψ
    x = [ψ − α, v, r, y] (+ y_I with ẏ_I = y for the integral laws)

a11 … b2 solve the planar sway/yaw pair [M22 M26; M62 M66] [v̇; ṙ] = [Y; N] of the listing
(Y = (ρ/2)L²(Yv u v + Yδr u² δ) + ((ρ/2)L³ Yr − m) u r, N = (ρ/2)L³(Nv u v + Nδr u² δ) + (ρ/2)L⁴ Nr u r).

Design (notes §3.1, items 1–4 of §7): K by Ackermann's formula with one closed-loop pole at 0
and the given (negative) poles, so that eig(A − bK) = {0, poles}; the law's linear part is
k = −K (δ = k·x + k_n sat(σ/φ)); the sliding surface s is the left eigenvector of A − bK for the
zero eigenvalue, normalised so that sᵀb = −‖b‖ (the thesis's coordinate-transform method with
C1 = 1, which is what makes φ = 0.5 and k_n mean what they mean in the thesis).

Units: the thesis's, ft, s, rad (v and y in ft/s and ft). The laws convert at their boundary, so
k_n, φ and the published gains keep their printed values. At u = 6 ft/s with poles
{−0.35, −0.36, −0.37} this gives V17 (k = [0.9556, −0.1085, 1.2286, 0], s = [2.9805, 0.2199,
3.4445, 0.0700]) and with the integrator pole −0.05 V18; tests/test_sdv_design.py checks both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auv_common.nps_auv2_params import FT, NpsAuv2Params

__all__ = ["DesignModel", "SlidingGains", "check_design_speed", "design_model", "design_gains", "place_with_zero",
           "sliding_gains"]

MIN_CONDITION = 1e-12  # reciprocal condition number below which the controllability matrix is singular


@dataclass(frozen=True)
class DesignModel:
    """The thesis's linear steering coefficients (ft units: a11, b1 1/ft; a21, b2 1/ft²; a22 1/ft)."""

    a11: float
    a12: float
    a21: float
    a22: float
    b1: float
    b2: float

    def matrices(self, u: float, integral: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """A, b of eq. 2.5 at speed u (ft/s): x = [ψ, v, r, y] (+ y_I)."""
        A = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, self.a11 * u, self.a12 * u, 0.0],
            [0.0, self.a21 * u, self.a22 * u, 0.0],
            [u, 1.0, 0.0, 0.0],
        ])
        b = np.array([0.0, self.b1 * u * u, self.b2 * u * u, 0.0])
        if integral:
            A = np.pad(A, ((0, 1), (0, 1)))
            A[4, 3] = 1.0
            b = np.append(b, 0.0)
        return A, b


def design_model(params: NpsAuv2Params) -> DesignModel:
    """a11 … b2 of the vehicle file (notes §1.9; the thesis prints −0.04538 … −0.004273 for the SDV)."""
    M = params.mass_matrix
    M2 = np.array([[M[1, 1], M[1, 5]], [M[5, 1], M[5, 5]]])
    d = params.dimensional
    per_uv = np.array([d("Yv"), d("Nv")])
    per_ur = np.array([d("Yr") - params.mass, d("Nr")])
    per_uud = np.array([d("Ydr"), d("Ndr")])
    (a11, a21), (a12, a22), (b1, b2) = (np.linalg.solve(M2, col) for col in (per_uv, per_ur, per_uud))
    # SI -> ft: a11, a22, b1 carry 1/length, a21 and b2 1/length², a12 none.
    return DesignModel(a11=a11 * FT, a12=a12, a21=a21 * FT**2, a22=a22 * FT, b1=b1 * FT, b2=b2 * FT**2)


def place_with_zero(A: np.ndarray, b: np.ndarray, poles: Sequence[float]) -> np.ndarray:
    """K with eig(A − bK) = {0} ∪ poles, by Ackermann's formula; ValueError if b cannot place them."""
    n = A.shape[0]
    if len(poles) != n - 1:
        raise ValueError(f"need {n - 1} poles besides the one at 0, got {len(poles)}")
    controllability = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    if not np.all(np.isfinite(controllability)) or np.linalg.cond(controllability) * MIN_CONDITION > 1.0:
        raise ValueError("poles cannot be placed: the design model is not controllable from the rudder "
                         "at this speed (controllability matrix singular)")
    coefficients = np.real(np.poly(np.append(np.asarray(poles, dtype=float), 0.0)))
    phi = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(coefficients))
    last = np.zeros(n)
    last[-1] = 1.0
    return last @ np.linalg.solve(controllability, phi)


@dataclass(frozen=True)
class SlidingGains:
    """k (δ = k·x + k_n sat(σ/φ)) and s (σ = sᵀx), thesis units; b the design input vector."""

    k: np.ndarray
    s: np.ndarray
    b: np.ndarray
    speed: float  # ft/s
    poles: tuple[float, ...]

    @property
    def integral(self) -> bool:
        return self.k.size == 5

    @property
    def b_norm(self) -> float:
        return float(np.linalg.norm(self.b))


def check_design_speed(speed_ft: float) -> None:
    """ValueError unless the design speed is finite and > 0 (the model has no rudder authority at 0)."""
    if not (math.isfinite(speed_ft) and speed_ft > 0.0):
        raise ValueError(f"design speed must be > 0 (the design model is singular at u = {speed_ft:g} ft/s: "
                         "the rudder has no authority)")


def design_gains(model: DesignModel, speed_ft: float, poles: Sequence[float]) -> SlidingGains:
    """Pole placement + left eigenvector (module docstring). 3 poles: plain law; 4: with the integrator.

    ValueError naming the reason: a speed where the model is singular, poles that are not finite
    and negative (or repeated, where the left null vector is not unique), an uncontrollable model.
    """
    check_design_speed(speed_ft)
    poles = tuple(float(p) for p in poles)
    if len(poles) not in (3, 4):
        raise ValueError(f"need 3 poles (plain laws) or 4 (with the integrator pole), got {len(poles)}")
    A, b = model.matrices(speed_ft, integral=len(poles) == 4)
    return sliding_gains(A, b, poles, speed_ft)


def sliding_gains(A: np.ndarray, b: np.ndarray, poles: Sequence[float], speed_ft: float) -> SlidingGains:
    """K placing {0} ∪ poles, k = −K, and s the left null vector of A − bK with sᵀb = −‖b‖ (any state size).

    Shared by the cross-track design (design_gains) and the heading design (sdv_heading).
    """
    poles = tuple(float(p) for p in poles)
    for i, p in enumerate(poles):
        if not (math.isfinite(p) and p < 0.0):
            raise ValueError(f"pole {i + 1} = {p:g}: poles must be finite and < 0 (the 0 pole is added by the design)")
    K = place_with_zero(A, b, poles)
    closed = A - np.outer(b, K)
    achieved = np.sort(np.real(np.linalg.eigvals(closed)))
    wanted = np.sort(np.append(poles, 0.0))
    if not np.allclose(achieved, wanted, atol=1e-6 * max(1.0, float(np.max(np.abs(wanted))))):
        raise ValueError(f"poles cannot be placed: asked {wanted.tolist()}, the model gives {achieved.tolist()}")
    u, sv, vh = np.linalg.svd(closed.T)
    if sv[-1] > 1e-9 * max(1.0, sv[0]) or (sv.size > 1 and sv[-2] < 1e-9 * max(1.0, sv[0])):
        raise ValueError("sliding surface undefined: the zero eigenvalue of A − bK is not simple")
    s = vh[-1]
    sb = float(s @ b)
    if abs(sb) < 1e-12:
        raise ValueError("sliding surface undefined: sᵀb = 0 (the rudder does not move σ)")
    s = s * (-np.linalg.norm(b) / sb)
    k = -K
    k[np.abs(k) < 1e-12 * np.max(np.abs(k))] = 0.0  # k4 (plain) and k5 (integral) are zero by structure
    return SlidingGains(k=k, s=s, b=b, speed=float(speed_ft), poles=poles)

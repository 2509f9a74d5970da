"""Robust outer-loop control (Roy et al. 2013 §2.3): computed torque + unit-vector robust term.

    u  = η̈_d − K1 e1 − K2 e2 + Δu                                    (23)
    τ  = M̂ J⁻¹(u − J̇ν) + Ĉ(ν)ν + D̂(ν)ν + ĝ(η)       (body form of τ* = M̂* u + Ĥ, eq. 18)
    Δu = −δ BᵀPe/‖BᵀPe‖  if ‖BᵀPe‖ ≥ μ,  −(δ/μ) BᵀPe  otherwise      (33, boundary layer)
    δ  = (β Λ + β ‖K‖ ‖e‖ + b̄γ) / (1 − β)                            (32)

Choices, each where the paper is silent or damaged (notes §2.3-2.5):
* P solves Āᵀ P + P Ā = −Q on the CONTROLLED DOFs only (gains > 0, not locked): with the paper's
  roll gains 0 the full 12-state Ā is not Hurwitz and has no P > 0. Q = q·I (Q is not given).
  Per DOF, BᵀPe is then P₂₁e1 + P₂₂e2, a sliding variable; the robust term uses the Euclidean
  norm of the whole vector (a unit-vector law, Spong's reading).
* δ uses Spong's β‖K‖‖e‖ (the extraction lost the β): with an exact model β = 0 and γ = 0 the
  robust term vanishes and the closed loop is the nominal ë + K2 ė + K1 e = 0 (test F8); the
  extracted form without β is available as `bound_form: 1` (more conservative).
* `disturbance_bound` is b̄γ directly, in m/s² (the paper gives neither b̄ nor γ).
* Uncontrolled DOFs (both gains 0: roll in the paper, which has no roll actuator) get no wrench,
  so roll is left to the vehicle's passive stability, as on AUV-150.
* On a way-point mission the reference steps (a 90° heading change at a leg switch): e1 is clipped
  (`error_clip.*`, 0.5 m / 0.35 rad) and the differenced η̈_d bounded (`reference.max_accel`, A1),
  so the outer loop asks for what the thrusters can give. Without it, ROC on the default survey
  saturated every DOF after the first turn (δ grows with ‖e‖) and lost the vehicle. Errors below
  the clips (every F-case) see the paper's law unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_control.laws.model import (
    ReferenceRates,
    jacobian_dot_nu,
    jacobian_inverse,
    tracking_errors,
)
from auv_control.laws.model_based import ModelBasedLaw, gain_specs, gains

__all__ = ["RocLaw", "outer_loop_specs"]

MAX_GAIN = 1e4


def outer_loop_specs() -> list[ParamSpec]:
    """Roy et al. 2013 §2.4: K1 = K2 = diag(4, 4, 4, 0, 4, 4): ω = 2 rad/s, ζ = 1 per controlled DOF; and the
    bounds that keep the computed-torque outer loop inside the thrusters on a way-point mission."""
    return [*gain_specs("k1", (4.0, 4.0, 4.0, 0.0, 4.0, 4.0), "Outer-loop stiffness K1, 1/s²", MAX_GAIN),
            *gain_specs("k2", (4.0, 4.0, 4.0, 0.0, 4.0, 4.0), "Outer-loop damping K2, 1/s", MAX_GAIN),
            ParamSpec("error_clip.position", 0.5, "Position error fed to the outer loop is clipped to this norm, m "
                      "(approach at ≈ clip·K1/K2 m/s; 0 = off, the paper's unbounded law).", minimum=0.0, maximum=1e3),
            ParamSpec("error_clip.angle", 0.35, "Attitude errors fed to the outer loop are clipped to this, rad "
                      "(turns at ≈ clip·K1/K2 rad/s; 0 = off).", minimum=0.0, maximum=math.pi),
            ParamSpec("reference.max_accel", 0.5, "Bound on the differenced reference acceleration η̈_d "
                      "(m/s², rad/s²; Roy et al. 2013 A1: ‖η̈_d‖ < Λ). A leg switch steps the reference rate.",
                      minimum=0.0, maximum=100.0)]


class RocLaw(ModelBasedLaw):
    """Roy et al.'s (2013) ROC on the vehicle's nominal Fossen model (see the module docstring)."""

    name = "roc"
    summary = "Robust outer-loop control on the nominal Fossen model (Roy et al. 2013)."
    _SPECS = (
        *outer_loop_specs(),
        ParamSpec("beta", 0.425, "Bound β on ‖b b̂⁻¹ − I‖ (assumption A2), < 1.", minimum=0.0, maximum=0.99),
        ParamSpec("mu", 0.1, "Boundary-layer width μ of the robust term (0 = the discontinuous law 29).",
                  minimum=0.0, maximum=100.0),
        ParamSpec("accel_bound", 0.15, "Λ: bound on ‖η̈_d‖, m/s² (0.1503 on the paper's lawn-mower path).",
                  minimum=0.0, maximum=100.0),
        ParamSpec("disturbance_bound", 0.05, "b̄γ: bound on ‖M*⁻¹ΔH‖, m/s² (not given by the seed).",
                  minimum=0.0, maximum=100.0),
        ParamSpec("lyapunov_q", 1.0, "Q = q·I of the Lyapunov equation (not given by the seed).",
                  minimum=1e-6, maximum=1e6),
        ParamSpec("bound_form", 0.0, "0: δ with Spong's β‖K‖‖e‖; 1: the extracted (32) without β.",
                  minimum=0.0, maximum=1.0),
    )

    def _setup(self, p) -> None:
        self.k1, self.k2 = gains(p, "k1"), gains(p, "k2")
        self.controlled = [i for i in range(6) if self.k1[i] > 0.0 and self.k2[i] > 0.0 and i not in self.locked]
        self.uncontrolled = [i for i in range(6) if i not in self.controlled and i not in self.locked]
        q = p["lyapunov_q"]
        self.p21 = np.zeros(6)
        self.p22 = np.zeros(6)
        for i in self.controlled:
            a_bar = np.array([[0.0, 1.0], [-self.k1[i], -self.k2[i]]])
            from scipy.linalg import solve_continuous_lyapunov  # only this law needs scipy: imported here

            P = solve_continuous_lyapunov(a_bar.T, -q * np.eye(2))
            self.p21[i], self.p22[i] = P[1, 0], P[1, 1]
        K = np.hstack([np.diag(self.k1[self.controlled]), np.diag(self.k2[self.controlled])])
        self.k_norm = float(np.linalg.norm(K, 2)) if self.controlled else 0.0
        self.rates = ReferenceRates(p["reference.max_accel"])
        self._step_ref = None
        self.last_robust = np.zeros(6)

    def _reset_state(self) -> None:
        self.rates.reset()
        self.last_robust = np.zeros(6)

    def robust_term(self, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
        """Δu of eq. (33) on the controlled DOFs."""
        p = self.params
        s = self.p21 * e1 + self.p22 * e2
        s[self.uncontrolled + self.locked] = 0.0
        c = self.controlled
        e_norm = math.sqrt(float(e1[c] @ e1[c] + e2[c] @ e2[c]))
        beta = p["beta"]
        k_term = self.k_norm * e_norm * (beta if p["bound_form"] < 0.5 else 1.0)
        delta = (beta * p["accel_bound"] + k_term + p["disturbance_bound"]) / (1.0 - beta)
        norm = math.sqrt(float(s @ s))
        if delta == 0.0 or norm == 0.0:
            return np.zeros(6)
        mu = p["mu"]
        return -delta * s / norm if norm >= mu else -(delta / mu) * s

    def _wrench(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        eta, euler, nu, J, R, eta_dot = self._kinematics(state)
        eta_d, eta_d_dot, eta_d_ddot = self.rates(ref, dt, commit=False)
        self._step_ref = ref
        e1, e2 = tracking_errors(eta, eta_dot, eta_d, eta_d_dot, self.params["error_clip.position"],
                                 self.params["error_clip.angle"])
        u = eta_d_ddot - self.k1 * e1 - self.k2 * e2
        du = self.robust_term(e1, e2)
        self.last_robust = du
        a_star = u + du
        a_star[self.uncontrolled + self.locked] = 0.0
        nu_dot = jacobian_inverse(euler, R) @ (a_star - jacobian_dot_nu(euler, R, nu, eta_dot))
        nu_dot[self.locked] = 0.0
        tau = self.model.M @ nu_dot + self.model.bias(nu, R)
        tau[self.uncontrolled] = 0.0
        return tau

    def _after(self, applied: np.ndarray, commanded: np.ndarray, dt: float) -> None:
        if self._step_ref is not None:
            self.rates(self._step_ref, dt, commit=True)

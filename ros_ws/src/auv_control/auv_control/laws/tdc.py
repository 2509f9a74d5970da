"""Time-delay control (Roy et al. 2013 §2.2): the unknown dynamics are last step's.

    τ*(t) = τ*(t − L) + M̂ [u(t) − η̈(t − L)],   u = η̈_d − K1 e1 − K2 e2,   τ = Jᵀ τ*

(the implementation form of eqs. 9-12: H1(t − L) = τ*(t − L) − M̂ η̈(t − L)). M̂ is a constant
diagonal inertia; Roy et al. 2013 puts the added mass into the estimated term ("for TDC added mass terms
are included in ΔM"), so by default M̂ = diag(M_RB); `added_mass_in_nominal: 1` adds diag(M_A).

How η̈ is obtained. No accelerometer-grade η̈ exists in the estimate, so η̈(t − L) is the mean
earth-frame acceleration over the last delay, (η̇(t) − η̇(t − L)) / L, from the estimated
velocity. With a zero-order-hold wrench this is exactly the acceleration the held τ*(t − L)
produced (averaged), which is what the TDC identity needs; a finite difference at t − L would
lag a further half step. L is `time_delay` (50 ms) rounded to whole control periods, at least
one: at 10 Hz L = 100 ms, the control period (TDC cannot look back less than one sample).

τ*(t − L) is the wrench actually SENT (after the limits), so saturation cannot wind it up.
Uncontrolled DOFs (both gains 0, roll in the seed) and locked DOFs get no wrench.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_control.laws.model import ReferenceRates, tracking_errors
from auv_control.laws.model_based import ModelBasedLaw, gains
from auv_control.laws.roc import outer_loop_specs

__all__ = ["TdcLaw"]


class TdcLaw(ModelBasedLaw):
    """Roy et al.'s (2013) TDC (see the module docstring)."""

    name = "tdc"
    summary = "Time-delay control: model-free, the last step estimates the dynamics (Roy et al. 2013)."
    _SPECS = (
        *outer_loop_specs(),
        ParamSpec("time_delay", 0.05, "TDC delay t_d, s (rounded to whole control periods, at least one).",
                  minimum=0.0, maximum=10.0),
        ParamSpec("added_mass_in_nominal", 0.0, "1: M̂ includes diag(M_A); 0: M̂ = diag(M_RB) as in the seed.",
                  minimum=0.0, maximum=1.0),
    )

    def _setup(self, p) -> None:
        self.k1, self.k2 = gains(p, "k1"), gains(p, "k2")
        self.off = [i for i in range(6) if (self.k1[i] == 0.0 and self.k2[i] == 0.0) or i in self.locked]
        m_hat = np.diag(self.model.M_rb).copy()
        if p["added_mass_in_nominal"] >= 0.5:
            m_hat += np.diag(self.model.M_a)
        self.m_hat = m_hat
        self.rates = ReferenceRates(p["reference.max_accel"])
        self.history: deque[tuple[np.ndarray, np.ndarray]] = deque()
        self._step: dict | None = None
        self.last_acceleration = np.zeros(6)

    def _reset_state(self) -> None:
        self.rates.reset()
        self.history.clear()
        self.last_acceleration = np.zeros(6)

    def _delay_steps(self, dt: float) -> int:
        return max(1, round(self.params["time_delay"] / dt))

    def _wrench(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        eta, _euler, nu, J, _R, eta_dot = self._kinematics(state)
        eta_d, eta_d_dot, eta_d_ddot = self.rates(ref, dt, commit=False)
        e1, e2 = tracking_errors(eta, eta_dot, eta_d, eta_d_dot, self.params["error_clip.position"],
                                 self.params["error_clip.angle"])
        u = eta_d_ddot - self.k1 * e1 - self.k2 * e2
        n = self._delay_steps(dt)
        if len(self.history) >= n:
            tau_star_old, eta_dot_old = self.history[-n]
            accel = (eta_dot - eta_dot_old) / (n * dt)
        else:  # no delayed sample yet (start): τ*(t − L) = 0 and the vehicle taken as at rest
            tau_star_old, accel = np.zeros(6), np.zeros(6)
        tau_star = tau_star_old + self.m_hat * (u - accel)
        tau_star[self.off] = 0.0
        tau = J.T @ tau_star
        tau[self.off] = 0.0
        self._step = {"J": J, "eta_dot": eta_dot, "ref": ref, "n": n, "accel": accel, "u": u, "dt": dt}
        return tau

    def _seed(self, raw: np.ndarray, target: np.ndarray) -> bool:
        """Seed the delayed sample: τ*(t − L) = J⁻ᵀ·last wrench and η̈(t − L) = u(t), so τ*(t) = J⁻ᵀ·last."""
        step = self._step
        tau_star = np.linalg.solve(step["J"].T, target)
        tau_star[self.off] = 0.0
        # the samples at t − k·dt, k = n..1, as if the vehicle had been accelerating at u: accel = u now
        n, dt = step["n"], step["dt"]
        self.history.clear()
        for k in range(n, 0, -1):
            self.history.append((tau_star, step["eta_dot"] - step["u"] * k * dt))
        step["accel"] = step["u"]
        return True

    def _after(self, applied: np.ndarray, commanded: np.ndarray, dt: float) -> None:
        step = self._step
        if step is None:
            return
        self.rates(step["ref"], dt, commit=True)
        tau_star = np.linalg.solve(step["J"].T, applied)
        tau_star[self.off] = 0.0
        self.history.append((tau_star, step["eta_dot"]))
        while len(self.history) > max(step["n"], 1):
            self.history.popleft()
        self.last_acceleration = step["accel"]

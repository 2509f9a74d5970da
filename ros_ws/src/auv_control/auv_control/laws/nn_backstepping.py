"""Neural-network backstepping with input saturation (Xu et al. 2020 §2-3), surge/pitch/yaw.

Guidance (virtual velocities on the body-frame error, "point-ahead" convention, notes §2.2):
    ρ(t) = r1 + r2 e^{−k_ρ t},  z1 = Rᵀ(η1 − η1d) + [ρ, 0, 0]ᵀ,  ξ = Rᵀ η̇1d
    u_d = −k1 z1x + ξx − ρ̇,   r_d = (−k1 z1y + ξy − v)/ρ,   q_d = (k1 z1z − ξz + w)/ρ      (17)
Dynamics (backstepping, κ ∈ {u, q, r}, κe = κ − κ_d, κc ≈ κ̇_d from a Levant differentiator):
    τu = m̂11[−k2 ue − z1x  + uc − Ŵuᵀh − δ̂u tanh(ue/ε)] − ĝu
    τq = m̂55[−k2 qe + ρz1z + qc − Ŵqᵀh − δ̂q tanh(qe/ε)] − ĝq
    τr = m̂66[−k2 re − ρz1y + rc − Ŵrᵀh − δ̂r tanh(re/ε)] − ĝr
    dŴκ/dt = Γ1 (h κe − H1 Ŵκ),   dδ̂κ/dt = Γ2 (κe tanh(κe/ε) − H2 δ̂κ)
with ĝ = −(nominal Coriolis + damping + restoring) of the vehicle file at `nominal.*` scales, m̂ the
diagonal of the nominal M, h the 9⁵-node RBF of Z = [u, v, w, q, r] (rbf.py: separable, bounded cost).

Values that survive in the paper's text: r1 = 0.1, r2 = 10, K1 = I, K2 = 120 I, Γ1 = I, H1 = 0.5 I, Γ2 = I, H2 = I,
l_g = 1, l_f = 1.5, 9⁵ nodes on [−7, 7], width 20. Lost values, chosen here (documented and
tested in tests/test_control_rov_laws.py):
* ρ's decay rate k_ρ = 1 1/s (ρ must stay > 0: the law divides by it);
* the tanh width ε = 0.1 (the item lost after "H2 = I,");
* saturation handling: the command is clipped to the limits (the erf model G(τ) of the paper is
  the analysis' smooth stand-in for that clip) and adaptation of Ŵ and δ̂ is FROZEN on a channel
  while it saturates (`freeze_when_saturated`): the notes' check found that with Γ1 = I the
  network (‖h‖² ≈ 4.6e4, an integral gain of that size) otherwise winds up and diverges.
The law commands only surge force, pitch and yaw moments (sway and heave are unactuated in the
seed): Y, Z and K are 0. K2 = 120 needs a fast loop (the notes: ≲ 5 ms); at 10 Hz it is unstable.
"""

from __future__ import annotations

import math

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_common.rotations import rotation_matrix_from_euler
from auv_control.laws.model import ReferenceRates, state_eta
from auv_control.laws.model_based import ModelBasedLaw
from auv_control.laws.rbf import GridRbf

__all__ = ["NnBacksteppingLaw"]

CHANNELS = (0, 4, 5)  # body DOFs of the u, q, r channels (surge force, pitch and yaw moments)


class Levant:
    """First-order sliding-mode differentiator (Xu et al. 2020 Lemma 1), vectorised over channels, Euler steps."""

    def __init__(self, l_g: float, l_f: float, n: int) -> None:
        self.l_g, self.l_f, self.n = l_g, l_f, n
        self.f: np.ndarray | None = None
        self.c = np.zeros(n)

    def reset(self) -> None:
        self.f, self.c = None, np.zeros(self.n)

    def output(self, signal: np.ndarray) -> np.ndarray:
        """κc: the derivative estimate (before this step's update)."""
        return self.c.copy()

    def update(self, signal: np.ndarray, dt: float) -> None:
        if self.f is None:
            self.f = np.array(signal, dtype=float)
        diff = self.f - signal
        g = -self.l_f * np.sqrt(np.abs(diff)) * np.sign(diff) + self.c
        self.c = self.c - dt * self.l_g * np.sign(self.c - g)
        self.f = self.f + dt * g


class NnBacksteppingLaw(ModelBasedLaw):
    """Xu et al.'s (2020) 3-D tracking law (see the module docstring)."""

    name = "nn_backstepping"
    summary = "Neural-network backstepping 3-D tracking (Xu et al. 2020); needs >= 200 Hz control."
    # K2 = 120 needs a fast loop (the notes: a step of <= 5 ms); at 10 Hz the law is unstable
    min_control_rate = 200.0
    min_control_rate_reason = "its K2 = 120 needs a step of <= 5 ms; at 10 Hz it is unstable"
    _SPECS = (
        ParamSpec("r1", 0.1, "Final allowable radius ρ∞ (m) of the error space (Xu et al. 2020).", minimum=1e-3,
                  maximum=100.0),
        ParamSpec("r2", 10.0, "Initial extra radius (m): ρ(0) = r1 + r2 (Xu et al. 2020).", minimum=0.0, maximum=1e3),
        ParamSpec("rho_decay", 1.0, "Decay rate of ρ(t), 1/s (lost in the seed; chosen).", minimum=0.0,
                  maximum=100.0),
        ParamSpec("k1", 1.0, "Guidance gain K1 = k1 I (Xu et al. 2020: I).", minimum=0.0, maximum=1e3),
        ParamSpec("k2", 120.0, "Velocity-error gain K2 = k2 I, 1/s (Xu et al. 2020: 120 I).", minimum=0.0, maximum=1e4),
        ParamSpec("nn_gain", 1.0, "Γ1: NN learning rate (Xu et al. 2020: I).", minimum=0.0, maximum=1e3),
        ParamSpec("nn_leak", 0.5, "H1: NN σ-modification (Xu et al. 2020: 0.5 I).", minimum=0.0, maximum=1e3),
        ParamSpec("bound_gain", 1.0, "Γ2: adaptive-bound rate (Xu et al. 2020: I).", minimum=0.0, maximum=1e3),
        ParamSpec("bound_leak", 1.0, "H2: adaptive-bound leakage (Xu et al. 2020: I).", minimum=0.0, maximum=1e3),
        ParamSpec("tanh_width", 0.1, "ε of the tanh smoothing (lost in the seed; chosen).", minimum=1e-6,
                  maximum=100.0),
        ParamSpec("smd.l_g", 1.0, "Levant differentiator gain l_g (Xu et al. 2020).", minimum=0.0, maximum=1e3),
        ParamSpec("smd.l_f", 1.5, "Levant differentiator gain l_f (Xu et al. 2020).", minimum=0.0, maximum=1e3),
        ParamSpec("rbf.per_dim", 9.0, "RBF centres per input (Xu et al. 2020: 9, 9⁵ = 59,049 nodes).", minimum=1.0,
                  maximum=15.0),
        ParamSpec("rbf.span", 7.0, "RBF centres on [−span, span] per input (Xu et al. 2020: 7).", minimum=1e-3,
                  maximum=1e3),
        ParamSpec("rbf.width", 20.0, "RBF width b (Xu et al. 2020: 20).", minimum=1e-3, maximum=1e3),
        ParamSpec("freeze_when_saturated", 1.0, "1: no adaptation on a channel while its command saturates.",
                  minimum=0.0, maximum=1.0),
    )

    def _setup(self, p) -> None:
        per_dim = int(round(p["rbf.per_dim"]))
        self.rbf = GridRbf(5, per_dim, p["rbf.span"], p["rbf.width"], 3)
        M = self.model.M
        self.m_hat = np.array([M[i, i] for i in CHANNELS])
        self.smd = Levant(p["smd.l_g"], p["smd.l_f"], 3)
        self.rates = ReferenceRates()
        self._step: dict | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.rbf.reset()
        self.smd.reset()
        self.rates.reset()
        self.delta_hat = np.zeros(3)
        self.time = 0.0
        self.last_error = np.zeros(3)
        self.last_saturated = np.zeros(3, dtype=bool)

    def rho(self, t: float) -> tuple[float, float]:
        p = self.params
        decay = math.exp(-p["rho_decay"] * t)
        return p["r1"] + p["r2"] * decay, -p["rho_decay"] * p["r2"] * decay

    def _wrench(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        p = self.params
        eta, euler = state_eta(state)
        theta, psi = euler[1], euler[2]
        nu = np.asarray(state.velocity_body, dtype=float).copy()
        nu[self.locked] = 0.0
        u, v, w, _, q, r = nu
        R = rotation_matrix_from_euler(0.0, theta, psi)  # the paper's 5-DOF kinematics (φ = 0)
        eta_d, eta_d_dot, _ = self.rates(ref, dt, commit=False)
        rho, rho_dot = self.rho(self.time)
        z1 = R.T @ (eta[:3] - eta_d[:3]) + np.array([rho, 0.0, 0.0])
        xi = R.T @ eta_d_dot[:3]
        k1 = p["k1"]
        v_d = np.array([-k1 * z1[0] + xi[0] - rho_dot, (k1 * z1[2] - xi[2] + w) / rho, (-k1 * z1[1] + xi[1] - v) / rho])
        v_c = self.smd.output(v_d)  # [u̇_d, q̇_d, ṙ_d] estimates
        err = np.array([u, q, r]) - v_d
        h = self.rbf.features(np.array([u, v, w, q, r]))
        nn = self.rbf.output(h)
        robust = self.delta_hat * np.tanh(err / p["tanh_width"])
        coupling = np.array([-z1[0], rho * z1[2], -rho * z1[1]])
        g_hat = -self.model.bias(nu, rotation_matrix_from_euler(*euler))[list(CHANNELS)]
        cmd = self.m_hat * (-p["k2"] * err + coupling + v_c - nn - robust) - g_hat
        tau = np.zeros(6)
        tau[list(CHANNELS)] = cmd
        self._step = {"ref": ref, "v_d": v_d, "err": err, "h": h}
        self.last_error = err
        return tau

    def _seed(self, raw: np.ndarray, target: np.ndarray) -> bool:
        """Shift Ŵᵀh so the u, q, r commands equal the last wrench's (Y, Z, K stay 0: not this law's)."""
        idx = list(CHANNELS)
        delta_cmd = target[idx] - raw[idx]
        self.rbf.shift_output(self._step["h"], -delta_cmd / self.m_hat)
        raw[idx] = target[idx]
        target[:] = raw
        return True

    def _after(self, applied: np.ndarray, commanded: np.ndarray, dt: float) -> None:
        step = self._step
        if step is None:
            return
        p = self.params
        idx = list(CHANNELS)
        saturated = np.abs(applied[idx] - commanded[idx]) > 1e-12
        self.last_saturated = saturated
        active = ~saturated if p["freeze_when_saturated"] >= 0.5 else np.ones(3, dtype=bool)
        err = step["err"]
        self.rbf.learn(step["h"], err, p["nn_gain"], p["nn_leak"], dt, active)
        d_delta = p["bound_gain"] * (err * np.tanh(err / p["tanh_width"]) - p["bound_leak"] * self.delta_hat)
        self.delta_hat = np.where(active, self.delta_hat + dt * d_delta, self.delta_hat)
        self.smd.update(step["v_d"], dt)
        self.rates(step["ref"], dt, commit=True)
        self.time += dt

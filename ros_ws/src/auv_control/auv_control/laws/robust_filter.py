"""Robust filter control (Song & Arshad 2016 §2): nominal PD on M_RB plus a filtered disturbance.

    F   = ĝ + u_N' + u_R,     u_N' = M_RB (η̈_d + K_D ė + K_P e),   e = η_d − η      (19)-(21)
    u_R = F_LP q,  q = F − ĝ − M_RB η̈,  F_LP = f_s f_l / ((s + f_s)(s + f_l))        (26)-(30)

on the DOFs x, y, z, ψ (the paper's 4-DOF model). q needs η̈; the notes' acceleration-free form
(§2.4), used here, substitutes F and solves for u_R:

    u_R = G1(s)·u_N' − M_RB·G2(s)·η̇,   G1 = f_s f_l / (s (s + f_s + f_l)),   G2 = f_s f_l / (s + f_s + f_l)

Both are strictly proper, so u_R at t_k depends on the filter states only: no algebraic loop.
Each DOF's G1 (2 states) and G2 (1 state) are discretised EXACTLY for a zero-order-hold input
(matrix exponential of the augmented system, cached per dt), i.e. the states are the continuous
filters' states at every sample for inputs held over the step.

Saturation: when the limits clip F by Δ (earth frame), the plant felt F − Δ, so the consistent
q is (F − Δ) − ĝ − M_RB η̈ and G1's input becomes u_N' − Δ: the integrator in G1 cannot wind up.
Roll and pitch are not in the paper's model (passively stable, dropped); `level.*` adds an
optional PD on them (default 0, as in the seed). Bumpless start: G2's state is put at its
equilibrium for the current velocity and G1's output at the value that makes F the last wrench.
"""

from __future__ import annotations

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_control.laws.model import ReferenceRates, tracking_errors
from auv_control.laws.model_based import ModelBasedLaw

__all__ = ["RobustFilterLaw", "discretise"]

DOFS = (0, 1, 2, 5)  # x, y, z, ψ
NAMES = ("x", "y", "z", "yaw")
MAX_GAIN = 1e3


def discretise(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation: x+ = Φ x + Γ u with Φ = e^{A dt}, Γ = ∫₀^dt e^{Aτ} dτ B."""
    n, m = A.shape[0], B.shape[1]
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A, B
    from scipy.linalg import expm  # only this law needs scipy: imported here

    E = expm(aug * dt)
    return E[:n, :n], E[:n, n:]


class RobustFilterLaw(ModelBasedLaw):
    """Song & Arshad's (2016) two-loop controller (see the module docstring)."""

    name = "robust_filter"
    summary = "Two-loop robust filter controller for station keeping (Song & Arshad 2016)."
    _SPECS = (
        *[ParamSpec(f"kp.{n}", v, f"K_P of {n}, 1/s² (Song & Arshad 2016: 0.04 position, 0.4 yaw).", minimum=0.0,
                    maximum=MAX_GAIN) for n, v in zip(NAMES, (0.04, 0.04, 0.04, 0.4), strict=True)],
        *[ParamSpec(f"kd.{n}", 2.2, f"K_D of {n}, 1/s (Song & Arshad 2016: 2.2).", minimum=0.0, maximum=MAX_GAIN)
          for n in NAMES],
        ParamSpec("f_s", 6.0, "Robust filter's slow pole f_s, rad/s (Song & Arshad 2016: 6).", minimum=1e-3,
                  maximum=1e4),
        ParamSpec("f_l", 30.0, "Robust filter's fast pole f_l, rad/s (Song & Arshad 2016: 30, f_l >> f_s).",
                  minimum=1e-3, maximum=1e4),
        ParamSpec("level.kp", 0.0, "Optional roll/pitch levelling P gain, N·m/rad (0: the paper's 4-DOF law).",
                  minimum=0.0, maximum=1e4),
        ParamSpec("level.kd", 0.0, "Optional roll/pitch levelling D gain, N·m·s/rad.", minimum=0.0, maximum=1e4),
    )

    # Per-vehicle defaults (laws/base.py). The seed's gains are the JHUROV's (its row is empty). On the
    # iBubble, K_P = 0.04 1/s² settles in ≈ 250 s, far slower than a survey leg, so the position
    # stiffness is raised to 0.4 (still K_D² > 4 K_P: ζ = 1.7); and its 4.7 N·m/rad of restoring alone
    # does not hold it level while its thrusters work, so roll/pitch get the cascade's levelling PD.
    VEHICLE_DEFAULTS = {
        "jhurov": {},
        "ibubble": {"kp.x": 0.4, "kp.y": 0.4, "kp.z": 0.4, "level.kp": 10.0, "level.kd": 5.0},
    }

    def _setup(self, p) -> None:
        self.kp = np.array([p[f"kp.{n}"] for n in NAMES])
        self.kd = np.array([p[f"kd.{n}"] for n in NAMES])
        for kp, kd, n in zip(self.kp, self.kd, NAMES, strict=True):
            if not kd * kd > 4.0 * kp > 0.0:
                raise ValueError(f"control law 'robust_filter': {n} needs K_D² > 4 K_P > 0 "
                                 f"(Song & Arshad 2016 eq. 25), got K_P {kp}, K_D {kd}")
        fs, fl = p["f_s"], p["f_l"]
        self.c, self.a = fs * fl, fs + fl
        m = np.diag(self.model.M_rb)
        self.m_rb = np.array([m[i] for i in DOFS])
        self.rates = ReferenceRates()
        self._cache: dict[float, tuple[np.ndarray, ...]] = {}
        self._step: dict | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.rates.reset()
        self.x1 = np.zeros(4)  # G1 output (u_R's integral part), per DOF
        self.x2 = np.zeros(4)  # its derivative
        self.y = np.zeros(4)  # G2 state (lag on η̇)
        self.last_disturbance = np.zeros(4)

    def _coefficients(self, dt: float) -> tuple[np.ndarray, ...]:
        key = round(dt, 12)
        if key not in self._cache:
            phi1, gam1 = discretise(np.array([[0.0, 1.0], [0.0, -self.a]]), np.array([[0.0], [self.c]]), dt)
            phi2, gam2 = discretise(np.array([[-self.a]]), np.array([[self.c]]), dt)
            self._cache[key] = (phi1, gam1[:, 0], float(phi2[0, 0]), float(gam2[0, 0]))
        return self._cache[key]

    def _wrench(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        eta, euler, nu, J, R, eta_dot = self._kinematics(state)
        eta_d, eta_d_dot, eta_d_ddot = self.rates(ref, dt, commit=False)
        e1, e2 = tracking_errors(eta, eta_dot, eta_d, eta_d_dot)  # η − η_d: the paper's e is −e1
        idx = list(DOFS)
        u_n = self.m_rb * (eta_d_ddot[idx] - self.kd * e2[idx] - self.kp * e1[idx])
        g_star = np.linalg.solve(J.T, self.model.restoring(R))
        u_r = self.x1 - self.m_rb * self.y
        self.last_disturbance = u_r
        f_star = np.zeros(6)
        f_star[idx] = g_star[idx] + u_n + u_r
        tau = J.T @ f_star
        level = self.params["level.kp"], self.params["level.kd"]
        tau[3] += -level[0] * euler[0] - level[1] * nu[3]
        tau[4] += -level[0] * euler[1] - level[1] * nu[4]
        self._step = {"J": J, "eta_dot": eta_dot[idx], "u_n": u_n, "g": g_star[idx], "ref": ref, "level": tau[3:5]}
        return tau

    def _seed(self, raw: np.ndarray, target: np.ndarray) -> bool:
        step = self._step
        self.y = self.c / self.a * step["eta_dot"]  # G2 at rest for this velocity
        self.x2 = np.zeros(4)
        f_target = np.linalg.solve(step["J"].T, target)[list(DOFS)]
        self.x1 = f_target - step["g"] - step["u_n"] + self.m_rb * self.y
        return True

    def _after(self, applied: np.ndarray, commanded: np.ndarray, dt: float) -> None:
        step = self._step
        if step is None:
            return
        self.rates(step["ref"], dt, commit=True)
        J = step["J"]
        clipped = np.linalg.solve(J.T, commanded - applied)[list(DOFS)]  # Δ, earth frame
        phi1, gam1, phi2, gam2 = self._coefficients(dt)
        u1 = step["u_n"] - clipped
        x1 = phi1[0, 0] * self.x1 + phi1[0, 1] * self.x2 + gam1[0] * u1
        x2 = phi1[1, 0] * self.x1 + phi1[1, 1] * self.x2 + gam1[1] * u1
        self.x1, self.x2 = x1, x2
        self.y = phi2 * self.y + gam2 * step["eta_dot"]
        if not (np.all(np.isfinite(self.x1)) and np.all(np.isfinite(self.y))):
            self._reset_state()




"""Motor + ESC transfer functions, discretised exactly (zero-order hold) for any node rate.

The thrust a motor delivers lags its command. Mehdi 2017 identified the Blue Robotics T200 with
its ESC on a thrust bench as T(s) = (0.618 s + 75.55) / (s + 77.34) (§1.5): 0.618 of a step
appears at once, the rest follows with τ = 12.93 ms, DC gain 0.9769.

Why exact: the command is held between node ticks (ZOH), so the discrete model
x_{k+1} = Φ x_k + Γ u_k with Φ = e^{A dt}, Γ = ∫₀^dt e^{As} ds B reproduces the continuous
output at every sample instant whatever dt is; a 10 Hz node and a 1 kHz node see the same
motor. (UUV Simulator's Yoerger/Bessa models integrate by explicit Euler and never advance
their time stamp, so their dt grows without bound; this module keeps no clock at all.)

The simulator needs more than samples: it applies a constant force over each interval, and
only the interval *mean* delivers the right impulse. With u held on [t_k, t_k + dt),
  mean x = (1/dt) [ (∫₀^dt e^{As} ds) x_k + (∫₀^dt (dt - s) e^{As} ds) B u ],
and all three integrals come from one matrix exponential (Van Loan):
  exp([[A, I, 0], [0, 0, I], [0, 0, 0]] dt) = [[Φ, ∫e^{As}, ∫(dt-s)e^{As}], [0, I, dt I], [0, 0, I]],
which needs no A⁻¹, so integrators and other singular A work too.

Timing convention: every call to `step` / `interval_mean_step` is one sample instant t_k. It
first advances the state over the interval just ended (with the input held then), then latches
the new input u_k for [t_k, t_{k+1}). `step` returns y(t_k⁺) = C x_k + D u_k, the output right
after the new input is applied; `output_now` repeats it without advancing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.linalg import block_diag, expm

__all__ = [
    "T200_DEN",
    "T200_NUM",
    "DiscreteTransferFunction",
    "MotorBank",
    "zoh_matrices",
]

# Mehdi 2017 eq. 2.38, T200 + ESC from a bench step to PWM 1600 µs (numerator, denominator in s).
T200_NUM = (0.618, 75.55)
T200_DEN = (1.0, 77.34)


def _check_tf(num: Sequence[float], den: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    num_a = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    den_a = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    if den_a.size == 0:
        raise ValueError(f"transfer function denominator is zero: {den}")
    if not (np.all(np.isfinite(num_a)) and np.all(np.isfinite(den_a))):
        raise ValueError(f"transfer function coefficients must be finite: num={num}, den={den}")
    if num_a.size > den_a.size:
        raise ValueError(f"transfer function must be proper (deg num <= deg den): num={num}, den={den}")
    if num_a.size == 0:
        num_a = np.zeros(1)
    return num_a, den_a


def tf2ss(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Controller canonical form of a proper SISO transfer function, as scipy.signal.tf2ss forms it, to the bit.

    The same operations in the same order (normalise by den[0]; numerator columns with |c| <= 1e-14 in
    front dropped; pad to the denominator's length; D = n0, C = n[1:] - n0 den[1:], A = companion,
    B = e1), written out because importing scipy.signal costs a thruster node ~0.25 s of its start-up
    (tests/test_actuation_motor.py compares with scipy's on the shipped and random transfer functions).
    """
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    num, den = num / den[0], den / den[0]
    lead = 0
    while lead < num.size - 1 and abs(num[lead]) <= 1e-14:
        lead += 1
    num = num[lead:]
    K = den.size
    num = np.hstack((np.zeros(K - num.size), num))[np.newaxis, :]
    D = np.atleast_2d(num[:, 0])
    if K == 1:  # a static gain
        return np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), D.reshape(num.shape)
    A = np.r_[-np.array([den[1:]]), np.eye(K - 2, K - 1)]
    B = np.eye(K - 1, 1)
    C = num[:, 1:] - np.outer(num[:, 0], den[1:])
    return A, B, C, D.reshape((C.shape[0], B.shape[1]))


def _realise(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Controllable canonical form; a static gain has no state."""
    if den.size == 1:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), float(num[-1] / den[0])
    A, B, C, D = tf2ss(num, den)
    return A, B, C, float(D[0, 0])


def zoh_matrices(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact ZOH step and interval-mean matrices of ẋ = A x + B u (Van Loan, no A⁻¹).

    Returns (Φ, Γ, Mx, Mu): x_{k+1} = Φ x_k + Γ u_k and mean of x over the interval
    = Mx x_k + Mu u_k.
    """
    if not dt > 0.0:
        raise ValueError(f"sample time must be > 0, got {dt}")
    n = A.shape[0]
    if n == 0:
        empty = np.zeros((0, 0))
        return empty, np.zeros((0, B.shape[1])), empty, np.zeros((0, B.shape[1]))
    eye = np.eye(n)
    E = np.zeros((3 * n, 3 * n))
    E[:n, :n] = A
    E[:n, n : 2 * n] = eye
    E[n : 2 * n, 2 * n :] = eye
    X = expm(E * dt)
    phi, int1, int2 = X[:n, :n], X[:n, n : 2 * n], X[:n, 2 * n :]
    return phi, int1 @ B, int1 / dt, int2 @ B / dt


class MotorBank:
    """N independent SISO transfer functions stepped together (block-diagonal state space).

    nums/dens: one TF (a coefficient sequence, copied to every channel; n then required) or one
    per channel (a sequence of sequences). All channels share dt; u and y are (N,) arrays.
    """

    def __init__(
        self,
        nums: Sequence[float] | Sequence[Sequence[float]],
        dens: Sequence[float] | Sequence[Sequence[float]],
        dt: float,
        n: int | None = None,
    ) -> None:
        nums_l, dens_l = self._per_channel(nums, n), self._per_channel(dens, n)
        if len(nums_l) != len(dens_l):
            raise ValueError(f"{len(nums_l)} numerators but {len(dens_l)} denominators")
        if not nums_l:
            raise ValueError("a motor bank needs at least one channel")
        self.dt = float(dt)
        if not (np.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"sample time must be a finite number > 0, got {dt!r}")
        self.n = len(nums_l)
        parts = [_realise(*_check_tf(nu, de)) for nu, de in zip(nums_l, dens_l, strict=True)]
        self.A = block_diag(*[p[0] for p in parts]) if any(p[0].size for p in parts) else np.zeros((0, 0))
        nx = self.A.shape[0]
        self.B = np.zeros((nx, self.n))
        self.C = np.zeros((self.n, nx))
        row = 0
        for i, (a, b, c, _) in enumerate(parts):
            m = a.shape[0]
            self.B[row : row + m, i] = b[:, 0]
            self.C[i, row : row + m] = c[0]
            row += m
        self.D = np.array([p[3] for p in parts])
        self.phi, self.gamma, self._mean_x, self._mean_u = zoh_matrices(self.A, self.B, self.dt)
        self.x = np.zeros(nx)
        self.u = np.zeros(self.n)

    @staticmethod
    def _per_channel(coeffs, n: int | None) -> list:
        items = list(coeffs)
        nested = bool(items) and all(isinstance(c, Sequence | np.ndarray) for c in items)
        if nested:
            if n is not None and n != len(items):
                raise ValueError(f"n = {n} but {len(items)} per-channel coefficient lists were given")
            return items
        if n is None:
            raise ValueError("a single transfer function needs the channel count n")
        if n < 1:
            raise ValueError(f"channel count must be >= 1, got {n}")
        return [items] * n

    @property
    def dc_gain(self) -> np.ndarray:
        """Static gain per channel (inf for a channel with a pole at 0)."""
        if self.A.size == 0:
            return self.D.copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            try:
                return self.D - np.diag(self.C @ np.linalg.solve(self.A, self.B))
            except np.linalg.LinAlgError:
                return np.full(self.n, np.inf)

    def _input(self, u) -> np.ndarray:
        u = np.broadcast_to(np.asarray(u, dtype=float), (self.n,)).copy()
        if not np.all(np.isfinite(u)):
            raise ValueError(f"motor command must be finite, got {u}")
        return u

    def _advance_and_latch(self, u) -> np.ndarray:
        u = self._input(u)
        self.x = self.phi @ self.x + self.gamma @ self.u
        self.u = u
        return u

    def step(self, u) -> np.ndarray:
        """New sample instant: advance over the last interval, apply u, return y(t_k⁺)."""
        u = self._advance_and_latch(u)
        return self.C @ self.x + self.D * u

    def interval_mean_step(self, u) -> np.ndarray:
        """New sample instant: apply u and return the exact mean output over [t_k, t_k + dt)."""
        u = self._advance_and_latch(u)
        return self.C @ (self._mean_x @ self.x + self._mean_u @ u) + self.D * u

    def output_now(self) -> np.ndarray:
        """y(t_k⁺) = C x_k + D u_k for the latest instant (reporting; does not advance)."""
        return self.C @ self.x + self.D * self.u

    def reset(self, u0=0.0) -> None:
        """Back to rest, or to the steady state of a constant input u0 (e.g. a trim thrust)."""
        u0 = self._input(u0)
        if self.A.size == 0:
            self.x = np.zeros(0)
        elif np.any(u0 != 0.0):
            try:
                self.x = -np.linalg.solve(self.A, self.B @ u0)
            except np.linalg.LinAlgError as exc:
                raise ValueError("no steady state for a non-zero input: the transfer function has a pole at 0") from exc
        else:
            self.x = np.zeros(self.A.shape[0])
        self.u = u0


class DiscreteTransferFunction:
    """One proper continuous TF num(s)/den(s) discretised exactly by ZOH at period dt (SISO)."""

    def __init__(self, num: Sequence[float], den: Sequence[float], dt: float) -> None:
        self._bank = MotorBank([list(num)], [list(den)], dt)
        self.dt = self._bank.dt

    @property
    def phi(self) -> np.ndarray:
        return self._bank.phi

    @property
    def gamma(self) -> np.ndarray:
        return self._bank.gamma

    @property
    def dc_gain(self) -> float:
        return float(self._bank.dc_gain[0])

    def step(self, u: float) -> float:
        """New sample instant: advance over the last interval, apply u, return y(t_k⁺)."""
        return float(self._bank.step(u)[0])

    def interval_mean_step(self, u: float) -> float:
        """New sample instant: apply u and return the exact mean output over [t_k, t_k + dt)."""
        return float(self._bank.interval_mean_step(u)[0])

    def output_now(self) -> float:
        """y(t_k⁺) for the latest instant (does not advance)."""
        return float(self._bank.output_now()[0])

    def reset(self, u0: float = 0.0) -> None:
        """Back to rest, or to the steady state of a constant input u0."""
        self._bank.reset(u0)

"""First-order actuator lag with a rate limit: fin servos (angle) and propeller shafts (rpm).

Model per channel: T ẏ + y = c (T > 0), with |ẏ| <= rate_limit and |y| <= limit. Discretised as
  1. the exact zero-order-hold step of the lag: y_lag = Φ y_k + (1 - Φ) c, Φ = e^(-dt/T);
  2. the rate limit applied once per node step: y_{k+1} = y_k + clip(y_lag - y_k, ±rate_limit·dt);
  3. the position limit.
Without an active rate limit the samples are those of the continuous lag at any node rate (the
ZOH is exact); while the rate limit binds the angle ramps at exactly rate_limit, so it too is
rate-independent, and only the corner where the ramp hands over to the lag depends on dt (by at
most one step). That is "independent of the node rate as far as a rate limit allows".

SDV numbers (Chism 1990 notes §1.10): the baseline listing has no servo dynamics; Ch. VII adds
T_r δ̇ + δ = δ_c with T_r = 0.5 s. Its rate is not given: 0.5 rad/s (29 °/s, a typical
steering-gear figure; full 0.8 rad travel in 1.6 s) is our choice. The rpm lag has no source value.

Timing convention (as `motor_model`): each call is one sample instant t_k; it first advances
the state over the interval just ended with the command held then, then latches the new command.
`step` returns y(t_k); `interval_mean_step` the mean of y over [t_k, t_k + dt) under the new
command (exact for the lag, the ramp's mean when the rate limit binds).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["FIN_RATE_LIMIT", "FIN_TIME_CONSTANT", "RateLimitedLag"]

FIN_TIME_CONSTANT = 0.5  # s, T_r of Chism Ch. VII eq. 7.1
FIN_RATE_LIMIT = 0.5  # rad/s, our choice (not in the source)


class RateLimitedLag:
    """N channels of T ẏ + y = c with rate and position limits (module docstring).

    time_constant, rate_limit, limit: scalars or (n,) arrays; rate_limit/limit may be math.inf.
    """

    def __init__(
        self,
        dt: float,
        time_constant: float | np.ndarray,
        rate_limit: float | np.ndarray = math.inf,
        limit: float | np.ndarray = math.inf,
        n: int = 1,
    ) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"sample time must be a finite number > 0, got {dt!r}")
        if n < 1:
            raise ValueError(f"channel count must be >= 1, got {n}")
        self.dt, self.n = float(dt), int(n)
        T = np.broadcast_to(np.asarray(time_constant, dtype=float), (n,)).copy()
        rate = np.broadcast_to(np.asarray(rate_limit, dtype=float), (n,)).copy()
        lim = np.broadcast_to(np.asarray(limit, dtype=float), (n,)).copy()
        if not (np.all(np.isfinite(T)) and np.all(T > 0.0)):
            raise ValueError(f"time constants must be finite and > 0, got {T}")
        if np.any(np.isnan(rate)) or np.any(rate <= 0.0) or np.any(np.isnan(lim)) or np.any(lim <= 0.0):
            raise ValueError(f"rate and position limits must be > 0, got {rate}, {lim}")
        self.time_constant, self.rate_limit, self.limit = T, rate, lim
        self.phi = np.exp(-self.dt / T)
        # Mean of the ZOH lag response over one interval: y_k + (c - y_k)·(1 - T(1 - Φ)/dt).
        self._mean_gain = 1.0 - T * (1.0 - self.phi) / self.dt
        self.y = np.zeros(n)
        self.command = np.zeros(n)

    def _latch(self, command) -> np.ndarray:
        c = np.broadcast_to(np.asarray(command, dtype=float), (self.n,)).copy()
        if not np.all(np.isfinite(c)):
            raise ValueError(f"actuator command must be finite, got {c}")
        self.y = self._advance(self.y, self.command)
        self.command = np.clip(c, -self.limit, self.limit)
        return self.command

    def _advance(self, y: np.ndarray, c: np.ndarray) -> np.ndarray:
        lag = self.phi * y + (1.0 - self.phi) * c
        max_move = self.rate_limit * self.dt
        return np.clip(y + np.clip(lag - y, -max_move, max_move), -self.limit, self.limit)

    def step(self, command) -> np.ndarray:
        """New sample instant: advance over the last interval, latch the command, return y(t_k)."""
        self._latch(command)
        return self.y.copy()

    def interval_mean_step(self, command) -> np.ndarray:
        """New sample instant; return the mean of y over [t_k, t_k + dt) under the new command."""
        c = self._latch(command)
        lag_mean = self.y + (c - self.y) * self._mean_gain
        end = self._advance(self.y, c)
        limited = np.abs(self.phi * self.y + (1.0 - self.phi) * c - self.y) > self.rate_limit * self.dt
        return np.where(limited, 0.5 * (self.y + end), lag_mean)

    def reset(self, y0: float | np.ndarray = 0.0) -> None:
        """At rest at y0 with the command y0 (steady)."""
        y = np.clip(np.broadcast_to(np.asarray(y0, dtype=float), (self.n,)).copy(), -self.limit, self.limit)
        self.y, self.command = y, y.copy()

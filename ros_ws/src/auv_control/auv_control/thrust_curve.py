"""T200 thrust <-> ESC command curve: a quadratic with a dead band and a weaker reverse branch.

The allocator and the motor transfer function work in newtons; an ESC takes a PWM pulse width.
Blue Robotics' public T200 data at 12 V (Mehdi 2017 notes §1.5): 1100-1900 µs, stop at 1500 µs,
no thrust within about ±25 µs of it, about 3.7 kgf forward and 2.9 kgf reverse at the ends, and
thrust roughly quadratic in the pulse offset outside the dead band. With the normalised command
x = (pwm - 1500) / 400 in [-1, 1] and d = 25 / 400 the documented approximation is

    T(x) = k_f (x - d)²   for x > d,     T(x) = -k_r (x + d)²   for x < -d,     0 otherwise,

with k_f, k_r fixed by the end points: T(1) = 36.3 N, T(-1) = -28.4 N (the vehicle file's limits),
so k_f = 36.3 / (1 - d)² = 41.30 N and k_r = 28.4 / (1 - d)² = 32.31 N. The real curve is a little
fuller near the dead band edges and flatter near the ends; the error matters for a PWM log, not
for the simulator, which applies thrust. The inverse maps a thrust to the command at the edge of
the dead band plus the quadratic root (zero thrust -> 1500 µs exactly, the ESC's stop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["T200_DEADBAND", "ThrustCurve"]

T200_DEADBAND = 25.0 / 400.0  # normalised half-width of the ESC dead band (±25 µs of 400 µs)


@dataclass(frozen=True, eq=False)
class ThrustCurve:
    """Per-thruster quadratic-with-dead-band curve (arrays broadcast over thrusters).

    max_thrust (> 0) and min_thrust (< 0) are the thrusts at x = +1 and x = -1 in N.
    """

    max_thrust: np.ndarray | float = 36.3
    min_thrust: np.ndarray | float = -28.4
    deadband: float = T200_DEADBAND
    pwm_center_us: float = 1500.0
    pwm_half_range_us: float = 400.0

    def __post_init__(self) -> None:
        hi = np.asarray(self.max_thrust, dtype=float)
        lo = np.asarray(self.min_thrust, dtype=float)
        if not (np.all(np.isfinite(hi)) and np.all(np.isfinite(lo)) and np.all(hi > 0.0) and np.all(lo < 0.0)):
            raise ValueError(f"thrust curve needs max_thrust > 0 > min_thrust, got {hi}, {lo}")
        if not 0.0 <= self.deadband < 1.0:
            raise ValueError(f"dead band must lie in [0, 1) (normalised), got {self.deadband}")
        if not self.pwm_half_range_us > 0.0:
            raise ValueError(f"pwm_half_range_us must be > 0, got {self.pwm_half_range_us}")
        object.__setattr__(self, "max_thrust", hi)
        object.__setattr__(self, "min_thrust", lo)

    @property
    def k_forward(self) -> np.ndarray:
        """N per (normalised command)² on the forward branch."""
        return self.max_thrust / (1.0 - self.deadband) ** 2

    @property
    def k_reverse(self) -> np.ndarray:
        """N per (normalised command)² on the reverse branch (positive number)."""
        return -self.min_thrust / (1.0 - self.deadband) ** 2

    def thrust(self, x: np.ndarray | float) -> np.ndarray:
        """Steady thrust (N) for a normalised command x (clamped to [-1, 1])."""
        x = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
        d = self.deadband
        forward = self.k_forward * np.maximum(x - d, 0.0) ** 2
        reverse = self.k_reverse * np.maximum(-x - d, 0.0) ** 2
        return forward - reverse

    def command(self, thrust: np.ndarray | float) -> np.ndarray:
        """Normalised command in [-1, 1] giving this thrust (clamped to the curve's range)."""
        t = np.clip(np.asarray(thrust, dtype=float), self.min_thrust, self.max_thrust)
        d = self.deadband
        forward = d + np.sqrt(np.maximum(t, 0.0) / self.k_forward)
        reverse = -d - np.sqrt(np.maximum(-t, 0.0) / self.k_reverse)
        return np.where(t > 0.0, forward, np.where(t < 0.0, reverse, 0.0))

    def pwm_from_command(self, x: np.ndarray | float) -> np.ndarray:
        return self.pwm_center_us + self.pwm_half_range_us * np.clip(np.asarray(x, dtype=float), -1.0, 1.0)

    def command_from_pwm(self, pwm_us: np.ndarray | float) -> np.ndarray:
        return np.clip((np.asarray(pwm_us, dtype=float) - self.pwm_center_us) / self.pwm_half_range_us, -1.0, 1.0)

    def pwm(self, thrust: np.ndarray | float) -> np.ndarray:
        """Pulse width (µs) the ESC would be sent for this thrust."""
        return self.pwm_from_command(self.command(thrust))

    def thrust_from_pwm(self, pwm_us: np.ndarray | float) -> np.ndarray:
        return self.thrust(self.command_from_pwm(pwm_us))

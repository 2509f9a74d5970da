"""Discrete PID with back-calculation anti-windup (Mehdi 2017 Algorithm 1) and a hysteresis deadband.

Algorithm 1 (after Åström & Hägglund), h the sample time:
    bi = ki h,  ad = Tf / (Tf + h),  bd = kd / (Tf + h),  kt = h / Tt
    P = kp (r - y)
    D = ad D - bd (y - y_old)                  derivative of the *measurement*, low-pass filtered
    v = P + I + D (+ feed-forward)
    u = sat(v, u_min, u_max)
    I = I + bi (r - y) + kt (u - v)            back-calculation: I tracks what the actuator did
Why each choice: P and I act on the error, D on the measurement, so a set-point step gives
no derivative kick; the tracking term bleeds the integrator whenever the output saturates,
so it cannot wind up during long saturations (a depth change at full thrust) and overshoot
on the way back. The feed-forward enters before the saturation, so the anti-windup sees it.

`HysteresisDeadband` is Algorithm 2 with the latch kept between calls (the thesis listing
resets it to False at the top of every call, which disables the hysteresis altogether).
"""

from __future__ import annotations

import math

from auv_common.frames import wrap_angle

__all__ = ["AntiWindupPid", "HysteresisDeadband"]

DERIVATIVE_N = 10.0  # default filter: Tf = Td / N (Åström's usual N between 8 and 20)


class AntiWindupPid:
    """PID of Mehdi 2017 Algorithm 1 with feed-forward and optional angle wrapping.

    kp, ki, kd: parallel gains (u = kp e + ki ∫e + kd d(-y)/dt). dt: nominal sample time.
    u_min, u_max: actuator limits the back-calculation tracks. tf: derivative filter time
    constant (default Td/10, Td = kd/kp). tt: tracking time constant (default √(Ti·Td), or Ti
    without D, Ti = kp/ki; never below dt, since kt = dt/Tt > 1 over-corrects); math.inf turns
    anti-windup off (for comparison only). angle: error and measurement increments are wrapped
    to (-π, π] (heading loops).
    """

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        dt: float,
        u_min: float = -math.inf,
        u_max: float = math.inf,
        tf: float | None = None,
        tt: float | None = None,
        angle: bool = False,
    ) -> None:
        for name, value in (("kp", kp), ("ki", ki), ("kd", kd)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"PID gain {name} must be finite and >= 0, got {value}")
        if not u_min < u_max:
            raise ValueError(f"PID output limits must satisfy u_min < u_max, got [{u_min}, {u_max}]")
        if tf is not None and not (math.isfinite(tf) and tf >= 0.0):
            raise ValueError(f"derivative filter time constant must be >= 0, got {tf}")
        if tt is not None and not tt > 0.0:
            raise ValueError(f"tracking time constant must be > 0, got {tt}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.angle = angle
        self._tf_user, self._tt_user = tf, tt
        self.dt = 0.0
        self._set_dt(dt)
        self.reset()

    # ------------------------------------------------------------------ coefficients

    def _default_tf(self) -> float:
        if self.kd == 0.0:
            return 0.0
        return self.kd / (self.kp * DERIVATIVE_N) if self.kp > 0.0 else self.dt

    def _default_tt(self) -> float:
        if self.ki == 0.0:
            return math.inf
        ti = self.kp / self.ki
        if ti <= 0.0:  # pure integral controller: track in one step
            return self.dt
        td = self.kd / self.kp
        return math.sqrt(ti * td) if td > 0.0 else ti

    def _set_dt(self, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"PID sample time must be finite and > 0, got {dt}")
        self.dt = float(dt)
        self.tf = self._default_tf() if self._tf_user is None else float(self._tf_user)
        tt = self._default_tt() if self._tt_user is None else float(self._tt_user)
        self.tt = tt if math.isinf(tt) else max(tt, self.dt)
        h = self.dt
        self._bi = self.ki * h
        self._ad = self.tf / (self.tf + h)
        self._bd = self.kd / (self.tf + h)
        self._kt = 0.0 if math.isinf(self.tt) else h / self.tt

    # ------------------------------------------------------------------ state

    def reset(self, y0: float | None = None, integral: float = 0.0) -> None:
        """Clear the filter; y0 seeds the derivative (None: first update seeds it, no kick)."""
        self.integral = float(integral)
        self.derivative = 0.0
        self.y_old = None if y0 is None else float(y0)
        self.last_unsaturated = 0.0
        self.last_output = 0.0

    @property
    def saturated(self) -> bool:
        """True if the last output was clipped."""
        return self.last_output != self.last_unsaturated

    def update(self, r: float, y: float, ff: float = 0.0, dt: float | None = None) -> float:
        """One step of Algorithm 1: set-point r, measurement y, feed-forward ff; returns u.

        dt overrides the sample time for this and later steps (a late or early tick).
        """
        if dt is not None and dt != self.dt:
            self._set_dt(dt)
        if self.y_old is None:
            self.y_old = y
        e = wrap_angle(r - y) if self.angle else r - y
        dy = wrap_angle(y - self.y_old) if self.angle else y - self.y_old
        p = self.kp * e
        self.derivative = self._ad * self.derivative - self._bd * dy
        v = p + self.integral + self.derivative + ff
        u = min(max(v, self.u_min), self.u_max)
        self.integral += self._bi * e + self._kt * (u - v)
        self.y_old = y
        self.last_unsaturated, self.last_output = v, u
        return u


class HysteresisDeadband:
    """Schmitt-trigger deadband on an error (Mehdi 2017 Algorithm 2, latch kept between calls).

    Outside δ2 the error passes. Once it drops below δ1 the output latches to zero and stays
    zero until the error leaves δ2 again; between δ1 and δ2 the previous state decides. Stops
    the vehicle chasing small, noisy set-point motion (a diver's acoustic fix) once settled.
    """

    def __init__(self, delta1: float, delta2: float) -> None:
        if not (math.isfinite(delta1) and math.isfinite(delta2) and 0.0 <= delta1 < delta2):
            raise ValueError(f"hysteresis thresholds must satisfy 0 <= delta1 < delta2, got {delta1}, {delta2}")
        self.delta1, self.delta2 = float(delta1), float(delta2)
        self.latched = False

    def reset(self) -> None:
        """Forget the latch (e.g. on a new set-point from the mission)."""
        self.latched = False

    def __call__(self, error: float) -> float:
        """Error to pass on to the PID: error itself, or 0 while settled."""
        magnitude = abs(error)
        if magnitude > self.delta2:
            self.latched = False
        elif magnitude < self.delta1:
            self.latched = True
        return 0.0 if self.latched else error

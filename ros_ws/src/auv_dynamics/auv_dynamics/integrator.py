"""Fixed-step integration of the vehicle state.

Classic RK4 with a fixed step: the simulator publishes on a fixed clock, and a fixed step keeps
runs bit-for-bit repeatable. The quaternion is renormalised after each step (RK4 does not keep
|q| = 1 exactly); the sign of q is left alone, both signs are the same attitude.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_dynamics.fossen import QUAT
from auv_dynamics.physics_backend import COMPILED

if TYPE_CHECKING:
    from auv_dynamics.fossen import FossenModel
    from auv_dynamics.models import VehicleModel


def rk4_step(f: Callable[..., np.ndarray], x: np.ndarray, dt: float, *args: Any) -> np.ndarray:
    """One classic 4th-order Runge–Kutta step of ẋ = f(x, *args), args held over the step."""
    h = 0.5 * dt
    k1 = f(x, *args)
    k2 = f(x + h * k1, *args)
    k3 = f(x + h * k2, *args)
    k4 = f(x + dt * k3, *args)
    return x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def normalize_quaternion(x: np.ndarray) -> np.ndarray:
    """The state with its quaternion scaled back to unit norm (in place, returned).

    The norm is an explicit left-to-right scalar sum, not np.linalg.norm: that one is a BLAS ddot,
    whose kernel (and so whose last bit) depends on the CPU OpenBLAS picks, and the compiled kernels
    must be able to reproduce it. On the Haswell-class kernel it is the same bits (a sequential
    mul-then-add loop for n < 16): changing it left every reference trajectory unchanged.
    """
    qw, qx, qy, qz = x[QUAT].tolist()
    x[QUAT] /= math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    return x


def step_vehicle(
    model: VehicleModel | FossenModel,
    x: np.ndarray,
    tau: Sequence[float],
    dt: float,
    current_ned: Sequence[float] | None = None,
    tau_env: Sequence[float] | None = None,
) -> np.ndarray:
    """Advance the 13-state by dt with τ, current and τ_env held constant (zero-order hold).

    tau is whatever model.derivative takes second: a wrench for FossenModel, the actuator vector
    for a VehicleModel (models.py). A model whose physics is "compiled" (physics_backend.py) takes the
    whole step in one numba kernel call, with the same bits as the two reference lines below.
    """
    if getattr(model, "physics", None) == COMPILED:
        return model.compiled_step(x, tau, dt, current_ned, tau_env)
    x_next = rk4_step(model.derivative, np.asarray(x, dtype=float), dt, tau, current_ned, tau_env)
    return normalize_quaternion(x_next)

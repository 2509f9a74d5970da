"""Which implementation of the vehicle physics runs: the pure-Python reference or the numba kernels.

One switch: the `physics=` option of the model constructors, else the environment variable
AUV_PHYSICS = python | compiled | auto (unset = auto: compiled when numba imports, python otherwise).
Both paths give the same bits (tests/test_dynamics_compiled.py); the Python code stays the reference,
so it must stay reachable for checking and debugging. Asking for "compiled" without numba is an error,
not a silent fall-back. No rclpy here: the kernels run in tools and tests without ROS.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence

import numpy as np

ENV_VAR = "AUV_PHYSICS"
PYTHON = "python"
COMPILED = "compiled"
AUTO = "auto"
CHOICES = (PYTHON, COMPILED, AUTO)


@functools.cache
def numba_importable() -> bool:
    """True when numba imports here (cached: the answer does not change within a process)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def resolve_physics(physics: str | None = None) -> str:
    """PYTHON or COMPILED for a constructor's `physics` option (None: read AUV_PHYSICS)."""
    choice = (physics if physics is not None else os.environ.get(ENV_VAR, "") or AUTO).strip().lower()
    if choice not in CHOICES:
        raise ValueError(f"physics must be one of {', '.join(CHOICES)} ({ENV_VAR}), got {choice!r}")
    if choice == PYTHON:
        return PYTHON
    if numba_importable():
        return COMPILED
    if choice == COMPILED:
        raise RuntimeError(f"compiled physics asked for ({ENV_VAR}=compiled or physics='compiled') but numba "
                           "does not import; install requirements.txt or use python")
    return PYTHON


_ABSENT = {n: np.zeros(n) for n in (3, 6)}


def kernel_vector(value: Sequence[float] | np.ndarray, n: int, what: str) -> np.ndarray:
    """value as a contiguous float64 (n,) array; the kernels do not bounds-check, so the shape is checked here."""
    a = np.ascontiguousarray(value, dtype=np.float64)
    if not a.flags.writeable:  # a read-only array is another numba type: one more compilation, one more cache entry
        a = a.copy()
    if a.shape != (n,):
        raise ValueError(f"{what} must have {n} entries, got shape {a.shape}")
    return a


def optional_vector(value: Sequence[float] | np.ndarray | None, n: int, what: str) -> tuple[np.ndarray, bool]:
    """(array, present): the kernels mirror the reference's `is None` branches with a flag, not with zeros,
    because adding a zero vector can turn a -0.0 into +0.0 and the results must match to the bit."""
    if value is None:
        return _ABSENT[n], False
    return kernel_vector(value, n, what), True


def warm_up() -> tuple[str, ...]:
    """Compile every kernel once (or load it from numba's cache, NUMBA_CACHE_DIR): scripts/setup_env.sh runs
    this after installing, so a simulator's start-up does not pay the compilation. Returns the vehicles run."""
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_dynamics.integrator import step_vehicle
    from auv_dynamics.models import make_vehicle_model

    vehicles = ("ibubble", "sdv")  # one per kernel module: the kernels' types do not depend on the vehicle
    for name in vehicles:
        model = make_vehicle_model(load_vehicle(vehicle_file(name)), COMPILED)
        x = np.array([0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
        u = np.zeros(len(model.actuator_names))
        step_vehicle(model, x, u, 0.01, np.zeros(3), np.zeros(6))
        model.derivative(x, u)
        model.acceleration(x, u, np.zeros(3), np.zeros(6))
    return vehicles

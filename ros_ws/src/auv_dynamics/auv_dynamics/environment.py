"""Water around the vehicle: ocean current models, velocity in NED as a function of time.

The dynamics only needs v_c(t) in NED; any model with a `velocity(t)` method (a later
Gauss–Markov current, a tidal table) plugs into the simulator without touching the core.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class CurrentModel(Protocol):
    """Anything that gives the current velocity [vN, vE, vD] (m/s) at time t (s)."""

    def velocity(self, t: float) -> np.ndarray: ...


class ConstantCurrent:
    """Uniform, irrotational current constant in NED (the case the Fossen model handles exactly)."""

    def __init__(self, velocity_ned: np.ndarray | list[float] | tuple[float, ...] = (0.0, 0.0, 0.0)) -> None:
        v = np.array(velocity_ned, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"current velocity must be 3 finite numbers [vN, vE, vD], got {velocity_ned!r}")
        v.flags.writeable = False
        self.velocity_ned = v

    def velocity(self, t: float) -> np.ndarray:
        """v_c in NED (m/s); independent of t."""
        return self.velocity_ned.copy()

    def __repr__(self) -> str:
        return f"ConstantCurrent({self.velocity_ned.tolist()})"

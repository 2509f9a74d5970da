"""Re-run a control law open-loop on a recorded run's estimate and reference (pure, no rclpy).

The controller node's lockstep step is: take the step's estimate and reference, dt = the stamp
difference (the nominal period on the first step), apply a due law swap (initialize_law from the
current inputs and the last wrench sent), compute, replace a non-finite wrench by zero. Doing the
same here, on the same inputs with the same law and parameters, gives the same floats: the
recorded wrench bit for bit. With other laws or parameters it shows what they would have asked
for on the same inputs (open loop: the vehicle's motion is the recorded one).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_control.laws import initialize_law, make_control_law

__all__ = ["Step", "rerun_law"]


@dataclass(frozen=True)
class Step:
    """One lockstep step's inputs: stamp, estimate (None if none valid yet) and reference."""

    t_ns: int
    state: NavState | None
    reference: Reference | None


def rerun_law(steps: Iterable[Step], law: str, params: Mapping[str, Mapping[str, Any]], vehicle: Any,
              control_rate: float, schedule: Iterable[tuple[int, str]] = ()) -> list[tuple[int, np.ndarray]]:
    """[(t_ns, wrench FRD)] the controller node would have sent; params = {law name: its parameters}."""
    pending = sorted(schedule)
    running = make_control_law(law, params.get(law, {}), vehicle)
    last_state = last_ref = None
    last_ns: int | None = None
    last_tau = np.zeros(6)
    out = []
    for step in steps:
        if step.state is not None:
            last_state = step.state
        if step.reference is not None:
            last_ref = step.reference
        dt = 1.0 / control_rate if last_ns is None else max((step.t_ns - last_ns) / 1e9, 1e-6)
        last_ns = step.t_ns
        while pending and pending[0][0] <= step.t_ns:
            _, name = pending.pop(0)
            running = make_control_law(name, params.get(name, {}), vehicle)
            if last_state is not None and last_ref is not None:
                initialize_law(running, last_state, last_ref, last_tau)
            else:
                running.reset()
        if last_state is None or last_ref is None:
            tau = np.zeros(6)
        else:
            tau = np.asarray(running.compute(last_state, last_ref, dt), dtype=float)
            if not np.all(np.isfinite(tau)):
                tau = np.zeros(6)
        last_tau = tau
        out.append((step.t_ns, tau))
    return out

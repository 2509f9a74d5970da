#!/usr/bin/env python3
"""Print the cost of one control-law step for every registered law, and of the SDV design at start-up.

    .venv/bin/python scripts/benchmark_laws.py

Each law is built for a vehicle it can fly (thruster laws: ibubble; fin-and-propeller laws: sdv)
and stepped on a moving state against a reference with a leg course, as the controller node
calls it. Figures are wall-clock on this machine, printed, never asserted. `bench_laws()` is the
function other benchmarks can call (issue 10's laws appear here once registered).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts"))


def _per_call_us(fn, calls: int, repeats: int = 5) -> float:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(samples)


def bench_laws(calls: int = 2000) -> dict[str, float]:
    """µs per `compute` of every registered law, and µs per SDV gain design (pole placement + s)."""
    from auv_common.nav_types import NavState, Reference
    from auv_common.rotations import quaternion_from_euler
    from auv_common.vehicle import load_vehicle
    from auv_control.laws import CONTROL_LAWS, make_control_law
    from auv_control.laws.sdv_design import design_gains, design_model

    vehicles = {name: load_vehicle(name) for name in ("ibubble", "sdv")}
    state = NavState(position_ned=np.array([3.0, 1.0, 10.2]), quaternion=quaternion_from_euler(0.0, 0.02, 0.3),
                     velocity_body=np.array([1.8, 0.05, 0.01, 0.0, 0.002, 0.01]))
    ref = Reference(position_ned=np.array([3.0, 0.0, 10.0]), yaw=0.2, velocity_body=np.array([1.8, 0.0, 0.0]),
                    course=0.0)
    out: dict[str, float] = {}
    for name in CONTROL_LAWS:
        law = None
        for vehicle in vehicles.values():
            try:
                law = make_control_law(name, {}, vehicle)
                break
            except ValueError:
                continue
        if law is None:
            continue
        out[f"law_step_{name}_us"] = _per_call_us(lambda law=law: law.compute(state, ref, 0.1), calls)
    model = design_model(vehicles["sdv"])
    out["sdv_design_us"] = _per_call_us(lambda: design_gains(model, 6.0, [-0.35, -0.36, -0.37, -0.05]), 200)
    return out


def main() -> None:
    for key, value in bench_laws().items():
        print(f"{key:32s} {value:10.1f}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Cost per step of every registered control law on this machine (prints figures, asserts nothing).

    .venv/bin/python scripts/benchmark_laws.py                # every law, 2000 steps each
    .venv/bin/python scripts/benchmark_laws.py --laws roc,tdc --steps 5000 --vehicle jhurov

Each law runs its `compute` on a slowly moving state and reference (so filters, histories and the
network's adaptation do real work) at 10 Hz steps. The figure is the best of --repeat blocks in
CPU time of this process (time.process_time: on a shared machine the wall time, printed too, also
counts the other processes' turns on the cores). Targets (issue 10): <= 200 µs per step for every
law, <= 2 ms for nn_backstepping. Also printed: the naive evaluation of Xu et al.'s (2020) 59,049-node RBF
(the cost the separable form in auv_control/laws/rbf.py avoids). A law that cannot fly --vehicle
(the SDV's fin laws on a thruster vehicle, or the reverse) is run on the SDV or on the iBubble
instead, and the SDV's start-up gain design (pole placement + left eigenvector) is timed too.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.rotations import quaternion_from_euler
from auv_common.vehicle import load_vehicle, vehicle_file

TARGET_US = {"nn_backstepping": 2000.0}
DEFAULT_TARGET_US = 200.0


def inputs(k: int) -> tuple[NavState, Reference]:
    t = 0.1 * k
    state = NavState(position_ned=np.array([0.5 * t, math.sin(0.1 * t), 2.0 + 0.1 * math.sin(0.05 * t)]),
                     quaternion=quaternion_from_euler(0.01 * math.sin(t), 0.02 * math.cos(t), 0.1 * t),
                     velocity_body=np.array([0.5, 0.02, 0.01, 0.001, 0.002, 0.1]))
    ref = Reference(position_ned=np.array([0.5 * t + 0.2, 0.0, 2.0]), yaw=0.1 * t + 0.05,
                    velocity_body=np.array([0.5, 0.0, 0.0]), yaw_rate=0.1)
    return state, ref


def cost_us(law, steps: int, repeat: int) -> tuple[float, float]:
    """(best CPU µs per step, best wall µs per step) over `repeat` blocks of `steps` calls."""
    for k in range(20):
        law.compute(*inputs(k), 0.1)
    prepared = [inputs(k) for k in range(20, 20 + steps)]
    best_cpu = best_wall = math.inf
    for _ in range(repeat):
        cpu, wall = time.process_time(), time.perf_counter()
        for state, ref in prepared:
            law.compute(state, ref, 0.1)
        best_cpu = min(best_cpu, (time.process_time() - cpu) / steps * 1e6)
        best_wall = min(best_wall, (time.perf_counter() - wall) / steps * 1e6)
    return best_cpu, best_wall


def _law_for(make_control_law, name: str, vehicle):
    """The law built for `vehicle`, else for the vehicle of the other actuation kind (SDV or iBubble)."""
    try:
        return make_control_law(name, {}, vehicle), vehicle
    except ValueError:
        other = load_vehicle(vehicle_file("ibubble" if vehicle.name == "sdv" else "sdv"))
        return make_control_law(name, {}, other), other


def _print_sdv_design_cost(calls: int = 200) -> None:
    from auv_control.laws.sliding_mode_design import design_gains, design_model

    model = design_model(load_vehicle(vehicle_file("sdv")))
    cpu = time.process_time()
    for _ in range(calls):
        design_gains(model, 6.0, [-0.35, -0.36, -0.37, -0.05])
    print(f"  {'sdv gain design':22s} {(time.process_time() - cpu) / calls * 1e6:9.1f} µs per start-up design")


def main(argv: list[str] | None = None) -> int:
    from auv_control.laws import CONTROL_LAWS, make_control_law

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--laws", default=",".join(CONTROL_LAWS), help="comma-separated laws (default: all)")
    parser.add_argument("--vehicle", default="ibubble")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=3)
    a = parser.parse_args(argv)
    vehicle = load_vehicle(vehicle_file(a.vehicle))
    print(f"control law cost per step, vehicle {vehicle.name}, best of {a.repeat} x {a.steps} steps")
    for name in [n.strip() for n in a.laws.split(",") if n.strip()]:
        law, flown_on = _law_for(make_control_law, name, vehicle)
        steps = max(50, a.steps // 10) if name == "nn_backstepping" else a.steps
        us, wall = cost_us(law, steps, a.repeat)
        target = TARGET_US.get(name, DEFAULT_TARGET_US)
        print(f"  {name:22s} {us:9.1f} µs/step CPU ({wall:9.1f} wall)   target <= {target:.0f} µs: "
              f"{'ok' if us <= target else 'OVER'}{'' if flown_on is vehicle else f'  (on {flown_on.name})'}")
        if name == "nn_backstepping":
            x = np.array([0.5, 0.02, 0.01, 0.002, 0.1])
            for label, fn in (("separable h(x)", law.rbf.features), ("naive h(x)", law.rbf.features_naive)):
                n = 200 if label.startswith("separable") else 20
                start = time.process_time()
                for _ in range(n):
                    fn(x)
                print(f"    {label:16s} {(time.process_time() - start) / n * 1e6:9.1f} µs CPU "
                      f"({law.rbf.size} nodes)")
    _print_sdv_design_cost()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

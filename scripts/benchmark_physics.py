#!/usr/bin/env python3
"""Print what the compiled physics buys: per-step cost, python vs compiled, per shipped vehicle, and its start-up price.

    .venv/bin/python scripts/benchmark_physics.py            # all vehicles, cold and warm start-up
    .venv/bin/python scripts/benchmark_physics.py --steps 5000

Per step: one integrator.step_vehicle (RK4, 0.01 s, with current and τ_env, as the simulator calls it)
and one Simulator physics step (that, plus sensors, current, wrench, acceleration for the IMU), median of
5 repeats. Start-up, in fresh processes: cold = importing the kernels and calling each once in an empty
numba cache (the compilation); warm = the same with the cache that run left (what setup_env.sh makes
every start-up pay). Wall-clock figures of this machine; printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

VEHICLES = ("ibubble", "jhurov", "jhurov_alt_drag", "sdv")

_START_UP = """
import json, time
import numpy as np
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.models import make_vehicle_model
params = [load_vehicle(vehicle_file(name)) for name in ("ibubble", "sdv")]  # one per kernel module
t0 = time.perf_counter()
from auv_dynamics import compiled_fossen, compiled_nps_auv2  # numba itself, llvmlite, the kernel modules
t1 = time.perf_counter()
for p in params:
    model = make_vehicle_model(p, "compiled")
    x, u = np.array([0, 0, 1.0, 1, 0, 0, 0, 0.5, 0, 0, 0, 0, 0]), np.zeros(len(model.actuator_names))
    step_vehicle(model, x, u, 0.01, np.zeros(3), np.zeros(6))
    model.derivative(x, u)
    model.acceleration(x, u, np.zeros(3), np.zeros(6))
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "first_calls": t2 - t1}))
"""


def per_call_us(fn, calls: int, repeats: int = 5) -> float:
    """Median over repeats of the mean wall time of one call, microseconds."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(samples)


def state_and_actuators(name: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A cruising state and a steady actuator vector (benchmark.py's)."""
    if name == "sdv":
        x = np.array([0, 0, 10.0, 1, 0, 0, 0, 1.83, 0.01, 0.01, 0.0, 0.001, 0.01])
        return x, np.array([0.05, 0.02, -0.02, 500.0])
    return np.array([0, 0, 2.0, 1, 0, 0, 0, 0.5, 0.05, 0.02, 0.0, 0.0, 0.1]), np.full(n, 5.0)


def step_costs(name: str, steps: int) -> dict[str, float]:
    """µs per step_vehicle and per Simulator physics step, for each physics path."""
    from auv_common.nav_types import NavState
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_dynamics.environment import ConstantCurrent
    from auv_dynamics.integrator import step_vehicle
    from auv_dynamics.models import make_vehicle_model
    from auv_dynamics.simulator import Disturbances, SimClock, Simulator

    params = load_vehicle(vehicle_file(name))
    current, tau_env = np.array([0.1, 0.05, 0.0]), np.zeros(6)
    out = {}
    for physics in ("python", "compiled"):
        model = make_vehicle_model(params, physics)
        x, u = state_and_actuators(name, len(model.actuator_names))
        step_vehicle(model, x, u, 0.01, current, tau_env)  # compile outside the clock

        def one_step(model=model, x=x, u=u) -> None:
            step_vehicle(model, x, u, 0.01, current, tau_env)

        out[f"step_{physics}"] = per_call_us(one_step, steps)
        sim = Simulator(params, SimClock.from_rates(100.0, 100.0), 1, NavState(position_ned=x[:3].copy()),
                        Disturbances(current=ConstantCurrent(current)), physics=physics)
        sim.initial_samples()
        sim.set_actuators(u)
        out[f"sim_{physics}"] = per_call_us(sim.advance, max(steps // 4, 1))
    return out


def start_up(cache_dir: str) -> dict[str, float]:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    done = subprocess.run([sys.executable, "-c", _START_UP], env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="calls per timing repeat (default 2000)")
    parser.add_argument("--no-start-up", action="store_true", help="skip the cold / warm start-up runs")
    args = parser.parse_args()

    print(f"{'vehicle':16} {'step python':>12} {'step compiled':>14} {'speed-up':>9} "
          f"{'sim python':>11} {'sim compiled':>13} {'speed-up':>9}   (µs per 0.01 s physics step)")
    for name in VEHICLES:
        c = step_costs(name, args.steps)
        step_gain, sim_gain = c["step_python"] / c["step_compiled"], c["sim_python"] / c["sim_compiled"]
        print(f"{name:16} {c['step_python']:12.1f} {c['step_compiled']:14.2f} {step_gain:8.1f}x "
              f"{c['sim_python']:11.1f} {c['sim_compiled']:13.1f} {sim_gain:8.1f}x")

    if not args.no_start_up:
        with tempfile.TemporaryDirectory(prefix="numba_cache_") as cache:
            cold = start_up(cache)
            warm = start_up(cache)
        print(f"start-up, cold (empty cache: compile): import {cold['import']:.2f} s + first calls "
              f"{cold['first_calls']:.2f} s = {cold['import'] + cold['first_calls']:.2f} s")
        print(f"start-up, warm (cache filled):         import {warm['import']:.2f} s + first calls "
              f"{warm['first_calls']:.2f} s = {warm['import'] + warm['first_calls']:.2f} s")


if __name__ == "__main__":
    main()

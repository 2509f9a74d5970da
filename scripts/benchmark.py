#!/usr/bin/env python3
"""Print the speed figures of the project: core step costs and the graph's real-time factor.

    .venv/bin/python scripts/benchmark.py              # cores + one 120 s graph run, recording on
    .venv/bin/python scripts/benchmark.py --cores-only
    .venv/bin/python scripts/benchmark.py --ekf-only    # the estimator's 0.1 s step (target <= 500 us)

Numbers are wall-clock measurements on this machine; they are printed, never asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "scripts"))


def _per_call_us(fn, calls: int, repeats: int = 5, clock=time.perf_counter) -> float:
    """Median over repeats of the mean cost of one call, microseconds (wall clock unless told)."""
    samples = []
    for _ in range(repeats):
        t0 = clock()
        for _ in range(calls):
            fn()
        samples.append((clock() - t0) / calls * 1e6)
    return statistics.median(samples)


def bench_vehicle_models() -> dict[str, float]:
    """One RK4 step (0.01 s) of every shipped vehicle model, through the simulator's model interface."""
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_dynamics.integrator import step_vehicle
    from auv_dynamics.models import make_vehicle_model

    out = {}
    for name in ("ibubble", "jhurov", "sdv"):
        model = make_vehicle_model(load_vehicle(vehicle_file(name)))
        n = len(model.actuator_names)
        if name == "sdv":
            x = np.concatenate([[0, 0, 10.0], [1, 0, 0, 0], [1.83, 0.01, 0.01, 0.0, 0.001, 0.01]])
            u = np.array([0.05, 0.02, -0.02, 500.0])
        else:
            x = np.concatenate([[0, 0, 2.0], [1, 0, 0, 0], [0.5, 0.05, 0.02, 0.0, 0.0, 0.1]])
            u = np.full(n, 5.0)
        current = np.array([0.1, 0.05, 0.0])
        out[f"rk4_step_{name}_us"] = _per_call_us(lambda m=model, x=x, u=u, c=current: step_vehicle(m, x, u, 0.01, c),
                                                  2000)
    return out


def bench_cores() -> dict[str, float]:
    from auv_common.actuators import allocation_matrix
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_control.allocation import ConstrainedAllocator, PseudoInverseAllocator
    from auv_control.motor_model import MotorBank
    from auv_dynamics.fossen import FossenModel
    from auv_dynamics.integrator import step_vehicle

    vehicle = load_vehicle(vehicle_file("ibubble"))
    model = FossenModel(vehicle)
    x = np.concatenate([[0, 0, 2.0], [1, 0, 0, 0], [0.5, 0.05, 0.02, 0.01, 0.02, 0.1]])
    tau = np.array([40.0, 5.0, 3.0, 0.5, 0.3, 2.0])
    current = np.zeros(3)
    out = {
        "fossen_derivative_us": _per_call_us(lambda: model.derivative(x, tau, current), 5000),
        "rk4_step_us": _per_call_us(lambda: step_vehicle(model, x, tau, 0.01, current, np.zeros(6)), 2000),
    }
    out.update(bench_vehicle_models())
    B = allocation_matrix(vehicle.thrusters)
    f_min = np.array([t.min_thrust for t in vehicle.thrusters])
    f_max = np.array([t.max_thrust for t in vehicle.thrusters])
    motors = MotorBank([t.motor_num for t in vehicle.thrusters], [t.motor_den for t in vehicle.thrusters], 0.1)
    demand_ok = np.array([30.0, 10.0, 20.0, 1.0, 1.0, 5.0])
    demand_sat = np.array([200.0, 90.0, 150.0, 10.0, 10.0, 60.0])
    allocators = {
        "pinv": PseudoInverseAllocator(B, f_min, f_max),
        "constrained": ConstrainedAllocator(B, f_min, f_max, priorities=[[2, 3, 4, 5], [0, 1]]),
    }
    for name, alloc in allocators.items():
        for label, demand in (("unsaturated", demand_ok), ("saturated", demand_sat)):

            def step(alloc=alloc, demand=demand):
                result = alloc.allocate(demand)
                motors.interval_mean_step(np.asarray(getattr(result, "thrust", result)))

            out[f"allocate_{name}_{label}_plus_motor_us"] = _per_call_us(step, 2000)
    out.update(_bench_actuation(B, f_min, f_max, motors, demand_ok, demand_sat))

    out.update(bench_ekf())
    return out


def _ekf_batches(vehicle, sensors: dict, steps: int, seed: int = 1) -> list[list]:
    """Sensor batches of `steps` 0.1 s control steps on a 3 deg/s turn at 0.5 m/s, 2 m deep."""
    import math

    from auv_common.nav_types import NavState
    from auv_common.rotations import quaternion_from_euler
    from auv_dynamics.sensors import SensorSuite

    suite = SensorSuite(sensors, seed, vehicle.rho, vehicle.gravity, vehicle.geodetic_origin)
    rate, speed = math.radians(3.0), 0.5
    batches, pending = [], []
    for n in range(steps * 10 + 1):
        t = n * 0.01
        psi = rate * t
        pos = np.array([speed / rate * math.sin(psi), speed / rate * (1.0 - math.cos(psi)), 2.0])
        state = NavState(pos, quaternion_from_euler(0.0, 0.0, psi), np.array([speed, 0, 0, 0, 0, rate]))
        pending += suite.sample(n, 0.01, state, np.zeros(3))
        if n % 10 == 0:
            batches.append((t, pending))
            pending = []
    return batches


def bench_ekf() -> dict[str, float]:
    """One 0.1 s control step of the estimator core (every predict and update of the step's samples),
    as the node runs it: process(batch) then predict_to(step end). Samples are made beforehand, so only
    the filter is timed; each filter first runs 60 s to be initialised and in steady state."""
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_estimation.ekf_config import ekf_config_from_params
    from auv_estimation.filters import make_filter

    vehicle = load_vehicle(vehicle_file("ibubble"))
    delayed = {**vehicle.sensors, "usbl": {**vehicle.sensors["usbl"], "delay": 1.0}}
    out = {}
    for label, sensors, params in (("ins", vehicle.sensors, {}),
                                   ("ins_usbl_delay_1s", delayed, {}),
                                   ("constant_velocity", vehicle.sensors, {"process_model": "constant_velocity"})):
        batches = _ekf_batches(vehicle, sensors, 600 + 5 * 300)
        ekf = make_filter(ekf_config_from_params(params, vehicle))
        for t, batch in batches[:600]:
            ekf.process(batch)
            ekf.predict_to(t)
        timed = iter(batches[600:])

        def step(ekf=ekf, timed=timed) -> None:
            t, batch = next(timed)
            ekf.process(batch)
            ekf.predict_to(t)

        out[f"ekf_step_of_0.1s_{label}_us"] = _per_call_us(step, 150)
        # CPU time of this process: what the step costs when the machine is shared (wall time
        # then also counts the time other processes hold the core)
        out[f"ekf_step_of_0.1s_{label}_cpu_us"] = _per_call_us(step, 150, clock=time.process_time)
    return out


def _bench_actuation(B, f_min, f_max, motors, demand_ok, demand_sat) -> dict[str, float]:
    """What the thruster node does per step (allocation + motors + T200 PWM curve), and fins/propeller.

    "cold": a different random demand (up to 3x capacity) every call instead of one repeated
    demand; bound patterns still recur, as in flight, so the per-pattern matrices of the
    active-set path are mostly cached. "bvls" is the reference multiplier path it replaced.
    """
    from auv_control.allocation import ConstrainedAllocator
    from auv_control.fins import SDV_FIN_LINKS, FinAllocator, sdv_fin_specs
    from auv_control.propeller import PropellerAllocator, sdv_propeller_spec
    from auv_control.thrust_curve import ThrustCurve

    curve = ThrustCurve(max_thrust=f_max, min_thrust=f_min)
    priorities = [[2, 3, 4, 5], [0, 1]]
    rng = np.random.default_rng(1)
    cold = iter(rng.uniform(-3.0, 3.0, (10**6, 6)) * np.array([122.0, 55.0, 105.0, 13.0, 13.0, 50.0]))
    out: dict[str, float] = {}
    for solver in ("active_set", "bvls"):
        alloc = ConstrainedAllocator(B, f_min, f_max, priorities=priorities, solver=solver)
        for label, demand in (("unsaturated", lambda: demand_ok), ("saturated", lambda: demand_sat),
                              ("saturated_cold", lambda: next(cold))):

            def step(alloc=alloc, demand=demand):
                thrust = alloc.allocate(demand()).thrust
                motors.interval_mean_step(thrust)
                curve.pwm(thrust)

            out[f"thruster_step_{solver}_{label}_us"] = _per_call_us(step, 300 if solver == "bvls" else 2000)
    fins = FinAllocator(sdv_fin_specs(), SDV_FIN_LINKS)
    fin_demand = np.array([0.0, 0.0, 0.0, 0.0, 2000.0, 4000.0])
    out["fin_allocation_sdv_us"] = _per_call_us(lambda: fins.allocate(fin_demand, 1.8288), 5000)
    propeller = PropellerAllocator(sdv_propeller_spec())
    out["propeller_allocation_sdv_us"] = _per_call_us(lambda: propeller.allocate(300.0, 1.5), 5000)
    return out


def bench_graph(sim_time: float, control_rate: float) -> dict:
    from auv_graph import GraphRun, RunOptions

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(180 + os.getpid() % 50))
    with tempfile.TemporaryDirectory() as tmp:
        options = RunOptions(name="benchmark", sim_time=sim_time, runs_dir=Path(tmp), progress=False,
                             control_rate=control_rate)
        summary = GraphRun(options).execute()
    return {k: summary.get(k) for k in ("sim_time", "wall_time", "real_time_factor", "mission_status", "error")}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cores-only", action="store_true")
    parser.add_argument("--ekf-only", action="store_true", help="only the estimator's step cost")
    parser.add_argument("--sim-time", type=float, default=120.0)
    parser.add_argument("--control-rate", type=float, default=10.0)
    a = parser.parse_args()
    print("core step costs (median of 5, microseconds):")
    for name, value in (bench_ekf() if a.ekf_only else bench_cores()).items():
        print(f"  {name:45s} {value:9.1f}")
    if not (a.cores_only or a.ekf_only):
        print(f"graph, {a.sim_time:g} s sim time at {a.control_rate:g} Hz, recording on:")
        for name, value in bench_graph(a.sim_time, a.control_rate).items():
            print(f"  {name:45s} {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

#!/usr/bin/env python3
"""Print the speed figures of the project: core step costs and the graph's real-time factor.

    auv bench               # cores + 120 s graph runs (multi-process, composed), start-up, a campaign
    auv bench --cores-only
    auv bench --ekf-only    # the estimator's 0.1 s step (target <= 500 us)

(also `python -m auv_bringup.bench` and `.venv/bin/python scripts/benchmark.py`, the same program).

The graph figure is also given as round trips per lockstep step: the wall time of one step divided
by the wall time of one round trip between two stock rclpy processes (Node, SingleThreadedExecutor,
the graph's reliable QoS; measured before and after the run), so it says how many message hops a
step costs, whatever the machine's speed. The same step is also counted in round trips of the
graph's own endpoints (GraphNode + LeanExecutor), which are cheaper. Under it is the floor: the
same step made by the cores alone in one loop (simulator, estimator, executive, law, allocation),
with no message at all, in the same round trips.

Numbers are wall-clock measurements on this machine; they are printed, never asserted. A progress
bar on stderr (a terminal only) names the stage being measured.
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
    out.update(bench_message_free_step())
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
    bottom_only = {k: v for k, v in vehicle.sensors.items() if k != "dvl_water"}
    for label, sensors, params in (("ins", vehicle.sensors, {}),
                                   ("ins_no_water_track", bottom_only, {"estimate_current": False}),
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


def bench_message_free_step(steps: int = 300, warmup: int = 600) -> dict[str, float]:
    """One lockstep step of the default run made by its cores alone, in one loop and with no message:
    the simulator's step (10 RK4 physics steps and the sensors), the estimator over the step's
    samples, the mission executive, the PID law, and the thruster node's allocation, motors and PWM.

    Whatever a graph of these cores does about messages, its step costs at least this; in round
    trips it is the floor under the graph figures. Mean wall time per step over `steps` steps, after
    `warmup` steps (60 s) that initialise the filter and put the vehicle on the survey.
    """
    from auv_common.actuators import allocation_matrix
    from auv_common.nav_types import NavState
    from auv_common.vehicle import load_vehicle, vehicle_file
    from auv_control.allocation import ConstrainedAllocator
    from auv_control.laws import make_control_law
    from auv_control.motor_model import MotorBank
    from auv_control.thrust_curve import ThrustCurve
    from auv_dynamics.simulator import SimClock, Simulator
    from auv_estimation.ekf_config import ekf_config_from_params
    from auv_estimation.filters import make_filter
    from auv_guidance.executive import MissionExecutive
    from auv_guidance.mission import load_mission, mission_file

    vehicle = load_vehicle(vehicle_file("ibubble"))
    clock = SimClock.from_rates(10.0, 100.0)
    dt = clock.step_ns / 1e9
    sim = Simulator(vehicle, clock, 1, NavState())
    ekf = make_filter(ekf_config_from_params({}, vehicle))
    executive = MissionExecutive(load_mission(mission_file("default_survey")), np.zeros(3), vehicle)
    law = make_control_law("pid", {}, vehicle)
    thrusters = vehicle.thrusters
    f_min, f_max = np.array([t.min_thrust for t in thrusters]), np.array([t.max_thrust for t in thrusters])
    allocator = ConstrainedAllocator(allocation_matrix(thrusters), f_min, f_max, priorities=[[2, 3, 4, 5], [0, 1]])
    motors = MotorBank([t.motor_num for t in thrusters], [t.motor_den for t in thrusters], dt)
    curve = ThrustCurve(max_thrust=f_max, min_thrust=f_min)
    cost = dict.fromkeys(("simulator", "estimator", "planner", "controller", "thrusters"), 0.0)
    pending = sim.initial_samples()

    def step(k: int, timed: bool) -> None:
        nonlocal pending
        marks = [time.perf_counter()]
        samples, pending = pending + sim.advance(), []
        marks.append(time.perf_counter())
        t = (k + 1) * dt
        ekf.process(samples)
        ekf.predict_to(t)
        state = ekf.nav_state() if ekf.initialised else sim.state()
        marks.append(time.perf_counter())
        reference = executive.update(t, state).reference
        marks.append(time.perf_counter())
        tau = np.asarray(law.compute(state, reference, dt), dtype=float)
        marks.append(time.perf_counter())
        thrust = allocator.allocate(tau).thrust
        delivered = motors.interval_mean_step(thrust)
        curve.pwm(thrust)
        sim.set_actuators(delivered)
        marks.append(time.perf_counter())
        if timed:
            for name, start, end in zip(cost, marks[:-1], marks[1:], strict=True):
                cost[name] += end - start

    for k in range(warmup):
        step(k, timed=False)
    for k in range(warmup, warmup + steps):
        step(k, timed=True)
    out = {f"message_free_{name}_us": value / steps * 1e6 for name, value in cost.items()}
    out["message_free_step_us"] = sum(out.values())
    return out


PING, PONG = "/benchmark/ping", "/benchmark/pong"


def _endpoint(name: str, lean: bool, context=None):
    """(node, executor): stock rclpy (Node, SingleThreadedExecutor) or the graph's (GraphNode, LeanExecutor)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from auv_common.ros.graph_node import GraphNode
    from auv_common.ros.lean_executor import LeanExecutor

    if lean:
        node, executor = GraphNode(name, context=context, start_parameter_services=False), LeanExecutor(context=context)
    else:
        node = rclpy.create_node(name, context=context, start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    return node, executor


def echo_main(lean: bool) -> int:
    """The far end of the round-trip measurement: answer every ping with the same number."""
    import contextlib

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import UInt64

    from auv_common.ros.qos import LOCKSTEP_QOS

    rclpy.init()
    node, executor = _endpoint("benchmark_echo", lean)
    pub = node.create_publisher(UInt64, PONG, LOCKSTEP_QOS)
    node.create_subscription(UInt64, PING, pub.publish, LOCKSTEP_QOS)
    with contextlib.suppress(KeyboardInterrupt, ExternalShutdownException):
        try:
            executor.spin()
        except Exception:  # noqa: BLE001 - SIGTERM shut the context down under the stock executor's wait
            if rclpy.ok():
                raise
    return 0


def bench_round_trips(seconds: float = 3.0, lean: bool = False) -> float:
    """Round trips per wall second between two rclpy processes (publish, the other answers, receive),
    reliable QoS. Stock rclpy (Node, SingleThreadedExecutor) is the unit one lockstep step is counted
    in; lean=True measures the graph's own endpoints (GraphNode, LeanExecutor)."""
    import subprocess

    import rclpy
    from std_msgs.msg import UInt64

    from auv_common.ros.qos import LOCKSTEP_QOS

    # The echo dies with this process (even by SIGKILL) and is stopped by its pid, SIGKILL after a grace.
    echo = subprocess.Popen([sys.executable, "-m", "auv_bringup.die_with_parent", str(os.getpid()),
                             sys.executable, "-m", "auv_bringup.bench", "--echo-lean" if lean else "--echo"],
                            env=dict(os.environ), start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    node, executor = _endpoint("benchmark_ping", lean, context)
    got: list[int] = []
    node.create_subscription(UInt64, PONG, lambda m: got.append(m.data), LOCKSTEP_QOS)
    pub = node.create_publisher(UInt64, PING, LOCKSTEP_QOS)
    try:
        deadline = time.monotonic() + 120.0  # a loaded machine starts the echo slowly
        while time.monotonic() < deadline and not got:  # until the echo is matched both ways
            pub.publish(UInt64(data=0))
            executor.spin_once(timeout_sec=0.1)
        if not got:
            raise RuntimeError("the round-trip echo never answered within 120 s")
        count, start = 0, time.monotonic()
        while time.monotonic() - start < seconds:
            count += 1
            pub.publish(UInt64(data=count))
            answer_by = time.monotonic() + 60.0
            while not got or got[-1] != count:
                if time.monotonic() > answer_by or echo.poll() is not None:
                    raise RuntimeError(f"the round-trip echo stopped answering (ping {count})")
                executor.spin_once(timeout_sec=1.0)
        return count / (time.monotonic() - start)
    finally:
        echo.terminate()
        try:
            echo.wait(timeout=20)
        except subprocess.TimeoutExpired:
            echo.kill()
            echo.wait()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


CLOCK_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def process_usage(pid: int) -> tuple[float, float] | None:
    """(CPU seconds user+system, RSS MiB) of a live process from /proc; None once it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        rss_pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return None
    return (int(stat[11]) + int(stat[12])) / CLOCK_TICKS, rss_pages * PAGE / 2**20


class UsageSampler:
    """Samples CPU and RSS of bringup and every node once a wall second while a GraphRun executes; keeps
    the CPU of the last sample, the RSS of the last sample taken while sim time advanced (the end of
    the flight, before the summary reads the bag back) and the RSS when sim time first passed `checkpoint_s`."""

    def __init__(self, run, checkpoint_s: float) -> None:
        import threading

        self.run, self.checkpoint_ns = run, int(checkpoint_s * 1e9)
        # bringup is this process, which also ran the round-trip measurements: count from here
        self.own_cpu_before = (process_usage(os.getpid()) or (0.0, 0.0))[0]
        self.last: dict[str, tuple[float, float]] = {}
        self.at_checkpoint: dict[str, float] = {}
        # (CPU s, sim ns) at the first and the last sample taken in flight: CPU per step without start-up
        self.flight_first: dict[str, tuple[float, int]] = {}
        self.flight_last: dict[str, tuple[float, int]] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        flying_ns = -1
        while not self._stop.wait(1.0):
            pids = {"bringup": os.getpid(), **{n: p.pid for n, p in list(self.run.children.items())}}
            sample = {name: usage for name, pid in pids.items()
                      if (usage := process_usage(pid)) is not None and usage[1] > 0.0}  # a zombie reads 0 RSS
            if "bringup" in sample:
                cpu, rss = sample["bringup"]
                sample["bringup"] = (cpu - self.own_cpu_before, rss)
            for name, (cpu, _rss) in sample.items():  # CPU: to the end; RSS: while sim time still advances,
                self.last[name] = (cpu, self.last.get(name, (0.0, 0.0))[1])  # not while the summary reads the bag
            if self.run.sim_time_ns > flying_ns:
                flying_ns = self.run.sim_time_ns
                for name, (cpu, rss) in sample.items():
                    self.last[name] = (cpu, rss)
                    if flying_ns > 0:
                        self.flight_first.setdefault(name, (cpu, flying_ns))
                        self.flight_last[name] = (cpu, flying_ns)
            if not self.at_checkpoint and self.run.sim_time_ns >= self.checkpoint_ns:
                self.at_checkpoint = {name: rss for name, (_cpu, rss) in self.last.items()}

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)


def bench_graph(sim_time: float, control_rate: float, rss_checkpoint: float = 300.0, engine: str = "processes") -> dict:
    from auv_bringup.graph import GraphRun, RunOptions

    with tempfile.TemporaryDirectory() as tmp:
        options = RunOptions(name="benchmark", sim_time=sim_time, runs_dir=Path(tmp), progress=False,
                             control_rate=control_rate, engine=engine, print_events=False)
        run = GraphRun(options)
        sampler = UsageSampler(run, min(rss_checkpoint, sim_time / 2.0))
        try:
            summary = run.execute()
        finally:
            sampler.stop()
    out = {k: summary.get(k) for k in ("sim_time", "wall_time", "real_time_factor", "mission_status", "error",
                                       "release_wall_time")}
    for name, (cpu, rss) in sampler.last.items():
        start = sampler.at_checkpoint.get(name)
        growth = f", {100.0 * (rss / start - 1.0):+.1f} % since sim {sampler.checkpoint_ns / 1e9:g} s" if start else ""
        per_step = ""
        if name in sampler.flight_first and sampler.flight_last[name][1] > sampler.flight_first[name][1]:
            (cpu0, sim0), (cpu1, sim1) = sampler.flight_first[name], sampler.flight_last[name]
            per_step = f" ({1e3 * (cpu1 - cpu0) / ((sim1 - sim0) * 1e-9 * control_rate):.2f} ms per step in flight)"
        out[f"process {name}"] = f"CPU {cpu:.1f} s{per_step}, RSS {rss:.0f} MiB{growth}"
    return out


def bench_batch_step(sim_time: float, control_rate: float) -> dict:
    """The batch engine's lockstep step: wall time of the flight (release to end, recording on) per step."""
    from auv_bringup.graph import GraphRun, RunOptions

    with tempfile.TemporaryDirectory() as tmp:
        summary = GraphRun(RunOptions(name="benchmark_batch", sim_time=sim_time, runs_dir=Path(tmp), progress=False,
                                      control_rate=control_rate, engine="batch", print_events=False)).execute()
    steps = summary["sim_time"] * control_rate
    return {"step_us": summary["wall_time"] / steps * 1e6, "real_time_factor": summary["real_time_factor"],
            "release_wall_time": summary["release_wall_time"], "error": summary["error"]}


def bench_startup(engine: str, runs: int = 3) -> dict[str, float]:
    """Bringup as a user starts it (`bringup.py`, a fresh interpreter): seconds from the process's start to
    the simulator's release and to its exit, for a 1 s run without report (median of `runs`)."""
    import subprocess

    import yaml

    release, total = [], []
    for i in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.monotonic()
            proc = subprocess.run([sys.executable, "-m", "auv_bringup.bringup", "--engine", engine,
                                   "--sim-time", "1", "--no-progress", "--no-report", "--runs-dir", tmp,
                                   "--name", f"startup{i}"], capture_output=True, text=True, env=dict(os.environ))
            total.append(time.monotonic() - t0)
            summary = yaml.safe_load((Path(tmp) / f"startup{i}" / "summary.yaml").read_text())
            if proc.returncode not in (0, 1) or summary.get("error"):
                raise RuntimeError(f"start-up run failed: {summary.get('error') or proc.stderr[-500:]}")
            release.append(summary["release_since_process_start"])
    return {"to_release_s": statistics.median(release), "process_s": statistics.median(total)}


def bench_campaign(path: Path, workers: int) -> dict[str, float]:
    """A whole campaign as a user runs it (`campaign.py`, LocalCluster of `workers`), reports included:
    simulated seconds per wall second, in all and per worker (one per core)."""
    import csv
    import subprocess

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.monotonic()
        proc = subprocess.run([sys.executable, "-m", "auv_bringup.campaign", str(path), "--out", tmp,
                               "--workers", str(workers), "--no-progress"], capture_output=True, text=True,
                              env=dict(os.environ))
        wall = time.monotonic() - t0
        with (Path(tmp) / "campaign.csv").open() as f:
            rows = list(csv.DictReader(f))
    finished = [r for r in rows if r["status"] == "finished"]
    sim = sum(float(r["sim_time"]) for r in finished)
    if proc.returncode != 0:
        print(f"  campaign exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    return {"runs": len(rows), "finished": len(finished), "wall_s": wall, "sim_s": sim,
            "sim_per_wall": sim / wall, "sim_per_wall_per_core": sim / wall / workers}


def round_trips_per_step(real_time_factor: float | None, control_rate: float, round_trips_per_s: float) -> float | None:
    """What one lockstep step costs in wall time, counted in two-process round trips."""
    if not real_time_factor:
        return None
    return round_trips_per_s / (real_time_factor * control_rate)


class Stages:
    """The benchmark's progress: a bar on stderr over the stages (shown on a terminal only), figures on stdout."""

    def __init__(self, names: list[str], show: bool | None = None) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=len(names), desc="bench", unit="stage", file=sys.stderr, leave=False,
                        disable=None if show is None else not show, bar_format="{desc}: {n}/{total} {bar} {elapsed}")
        self.names = names

    def start(self, name: str) -> None:
        self.bar.set_description_str(f"bench: {name}")

    def done(self) -> None:
        self.bar.update(1)

    def say(self, line: str) -> None:
        self.bar.write(line, file=sys.stdout)
        sys.stdout.flush()

    def close(self) -> None:
        self.bar.close()


def main(argv: list[str] | None = None) -> int:
    from auv_bringup.campaign_file import CAMPAIGN_DIR

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cores-only", action="store_true")
    parser.add_argument("--ekf-only", action="store_true", help="only the estimator's step cost")
    parser.add_argument("--sim-time", type=float, default=120.0)
    parser.add_argument("--control-rate", type=float, default=10.0)
    parser.add_argument("--graph-only", action="store_true", help="skip the core step costs")
    parser.add_argument("--mode", choices=("multi", "composed", "both", "none"), default="both",
                        help="DDS graph run(s): the five processes, bringup --engine composed, both (default), none")
    parser.add_argument("--no-startup", action="store_true", help="skip the start-up times")
    parser.add_argument("--campaign", type=Path, default=CAMPAIGN_DIR / "pid_currents.yaml",
                        help="campaign for the throughput figure (default: the shipped 20-run pid_currents)")
    parser.add_argument("--no-campaign", action="store_true", help="skip the campaign throughput")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="campaign workers (one per core)")
    parser.add_argument("--rss-checkpoint", type=float, default=300.0,
                        help="sim time (s) of the first RSS reading; the last is at the end (default 300)")
    parser.add_argument("--echo", action="store_true", help=argparse.SUPPRESS)  # the round-trip far end
    parser.add_argument("--echo-lean", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = parser.parse_args(argv)
    # Every process this benchmark starts (echo, graphs, campaign workers) stays on loopback, on our domain.
    from auv_common.dds import apply_dds_environment

    apply_dds_environment()
    os.environ.setdefault("ROS_DOMAIN_ID", str(180 + os.getpid() % 50))
    if a.echo or a.echo_lean:
        return echo_main(lean=a.echo_lean)
    engines = {"multi": ("processes",), "composed": ("composed",), "both": ("processes", "composed"),
               "none": ()}[a.mode]
    plan = [] if a.graph_only else ["core step costs"]
    if not (a.cores_only or a.ekf_only):
        plan += ["message-free floor", "batch engine", *(f"graph ({e})" for e in engines)]
        plan += [] if a.no_startup else ["start-up"]
        plan += [] if a.no_campaign else ["campaign"]
    stages = Stages(plan, show=False if a.no_progress else None)
    try:
        _measure(a, engines, stages)
    finally:
        stages.close()
    return 0


def _measure(a: argparse.Namespace, engines: tuple[str, ...], stages: Stages) -> None:
    """Every stage of the plan, its figures printed as soon as they are measured."""
    say = stages.say
    if not a.graph_only:
        stages.start("core step costs")
        say("core step costs (median of 5, microseconds):")
        for name, value in (bench_ekf() if a.ekf_only else bench_cores()).items():
            say(f"  {name:45s} {value:9.1f}")
        stages.done()
    if a.cores_only or a.ekf_only:
        return
    stages.start("message-free floor")
    floor_us = bench_message_free_step()["message_free_step_us"]
    say(f"floor: the cores alone, no message: {floor_us:.0f} us per step")
    stages.done()
    stages.start("batch engine")
    batch = bench_batch_step(a.sim_time, a.control_rate)
    say(f"batch engine, {a.sim_time:g} s sim time at {a.control_rate:g} Hz, recording on:")
    say(f"  {'step cost':45s} {batch['step_us']:.0f} us = {batch['step_us'] / floor_us:.2f} x the floor "
        f"(RTF {batch['real_time_factor']})")
    stages.done()
    for engine in engines:
        stages.start(f"graph ({engine})")
        label = "composed (one process, one executor)" if engine == "composed" else "multi-process"
        before = bench_round_trips()
        say(f"graph, {label}, {a.sim_time:g} s sim time at {a.control_rate:g} Hz, recording on:")
        graph = bench_graph(a.sim_time, a.control_rate, a.rss_checkpoint, engine=engine)
        after = bench_round_trips()
        lean = bench_round_trips(lean=True)
        rate = (before + after) / 2.0
        for name, value in graph.items():
            say(f"  {name:45s} {value}")
        say(f"  {'two-process round trips per s':45s} {rate:.0f} (before {before:.0f}, after {after:.0f})")
        per_step = round_trips_per_step(graph.get("real_time_factor"), a.control_rate, rate)
        say(f"  {'round trips per lockstep step':45s} {'-' if per_step is None else f'{per_step:.1f}'}")
        say(f"  {'  floor: the cores alone, no message':45s} {floor_us:.0f} us per step = "
            f"{floor_us * 1e-6 * rate:.1f} round trips")
        say(f"  {'  batch engine step':45s} {batch['step_us']:.0f} us per step = "
            f"{batch['step_us'] * 1e-6 * rate:.1f} round trips")
        say(f"  {'  same, GraphNode + LeanExecutor round trips':45s} {lean:.0f} per s")
        lean_step = round_trips_per_step(graph.get("real_time_factor"), a.control_rate, lean)
        say(f"  {'  lockstep step in those round trips':45s} {'-' if lean_step is None else f'{lean_step:.1f}'}")
        stages.done()
    if not a.no_startup:
        stages.start("start-up")
        say("start-up, bringup.py from process start (median of 3, 1 s run, no report):")
        for engine in ("processes", "batch"):
            st = bench_startup(engine)
            say(f"  {engine:45s} to release {st['to_release_s']:.2f} s, whole process {st['process_s']:.2f} s")
        stages.done()
    if not a.no_campaign:
        stages.start("campaign")
        c = bench_campaign(a.campaign, a.workers)
        say(f"campaign {a.campaign.name} on {a.workers} workers (batch engine, reports included):")
        say(f"  {'runs finished':45s} {c['finished']} of {c['runs']}, {c['sim_s']:.0f} sim s in {c['wall_s']:.1f} s")
        say(f"  {'throughput':45s} {c['sim_per_wall']:.1f} x real time, {c['sim_per_wall_per_core']:.1f} x per core")
        stages.done()


if __name__ == "__main__":
    raise SystemExit(main())

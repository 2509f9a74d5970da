"""Fly a control-law core against the project's simulator core (auv_dynamics.simulator.Simulator).

The law's wrench is allocated to the vehicle's thrusters (pseudo-inverse, each thrust clipped to
its limits, as the thruster node's baseline allocator does) and held for one control step of
`substeps` physics steps, exactly as the graph does; nothing of the plant is re-implemented here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auv_common.actuators import allocation_matrix
from auv_common.nav_types import NavState, Reference
from auv_common.rotations import euler_from_quaternion
from auv_common.vehicle import VehicleParams
from auv_control.allocation import PseudoInverseAllocator
from auv_dynamics.simulator import Disturbances, SimClock, Simulator


@dataclass
class Flight:
    t: np.ndarray  # (n,) control-step times, s
    eta: np.ndarray  # (n, 6) [N, E, D, φ, θ, ψ] at each step (before the wrench)
    nu: np.ndarray  # (n, 6) body velocity
    eta_d: np.ndarray  # (n, 4) reference [N, E, D, ψ]
    tau: np.ndarray  # (n, 6) law's wrench
    applied: np.ndarray  # (n, 6) wrench the thrusters really gave (B·clipped thrusts)
    law_time_s: float = 0.0


def fly(law, plant: VehicleParams, reference: Callable[[float], Reference], duration: float, control_rate: float,
        substeps: int, initial: NavState | None = None, environment: Disturbances | None = None,
        on_step: Callable[[int, float, NavState, np.ndarray], None] | None = None) -> Flight:
    """Closed loop law + allocation + Simulator for `duration` s; the law sees the TRUE state."""
    clock = SimClock(step_ns=round(1e9 / control_rate), substeps=substeps)
    sim = Simulator(plant, clock, 1, initial or NavState(), environment)
    B = allocation_matrix(plant.thrusters)
    allocator = PseudoInverseAllocator(B, np.array([t.min_thrust for t in plant.thrusters]),
                                       np.array([t.max_thrust for t in plant.thrusters]))
    dt = clock.step_ns / 1e9
    rows: dict[str, list] = {k: [] for k in ("t", "eta", "nu", "eta_d", "tau", "applied")}
    for k in range(round(duration * control_rate)):
        t = k * dt
        state = sim.state()
        ref = reference(t)
        tau = np.asarray(law.compute(state, ref, dt), dtype=float)
        thrust = allocator.allocate(tau)
        sim.set_actuators(thrust)
        rows["t"].append(t)
        rows["eta"].append(np.concatenate([state.position_ned, euler_from_quaternion(state.quaternion)]))
        rows["nu"].append(np.array(state.velocity_body, dtype=float))
        rows["eta_d"].append(np.array([*ref.position_ned, ref.yaw]))
        rows["tau"].append(tau)
        rows["applied"].append(B @ thrust)
        if on_step is not None:
            on_step(k, t, state, tau)
        sim.advance()
    return Flight(**{k: np.array(v) for k, v in rows.items()})


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float) -> float:
    """First time after which |y − target| stays within band (inf if it never does)."""
    outside = np.flatnonzero(np.abs(y - target) > band)
    if outside.size == 0:
        return 0.0
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < t.size else float("inf")

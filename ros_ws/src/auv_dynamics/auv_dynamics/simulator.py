"""Headless simulator core: vehicle physics, environment and sensors on an integer time grid.

Time is counted in integer nanoseconds and physics steps, never by adding floats, so a run of
the same seed reproduces every stamp and every sample bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_dynamics.actuators import allocation_matrix
from auv_dynamics.environment import ConstantCurrent
from auv_dynamics.fossen import FossenModel
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.nav_types import NavState
from auv_dynamics.sensors import SensorSuite
from auv_dynamics.vehicle import VehicleParams

NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class SimClock:
    """A control step of `step_ns` split into `substeps` physics steps."""

    step_ns: int
    substeps: int

    def __post_init__(self) -> None:
        if self.step_ns <= 0 or self.substeps <= 0 or self.step_ns % self.substeps:
            raise ValueError(f"control step {self.step_ns} ns must split evenly into {self.substeps} physics steps")

    @property
    def physics_dt(self) -> float:
        return self.step_ns / self.substeps / NS_PER_S

    @property
    def physics_ns(self) -> int:
        return self.step_ns // self.substeps

    @classmethod
    def from_rates(cls, control_rate: float, physics_rate: float) -> SimClock:
        step_ns = round(NS_PER_S / control_rate)
        substeps = round(physics_rate / control_rate)
        if substeps < 1 or abs(substeps * control_rate - physics_rate) > 1e-6 * physics_rate:
            raise ValueError(
                f"physics_rate {physics_rate:g} Hz must be a whole multiple of control_rate {control_rate:g} Hz"
            )
        return cls(step_ns=step_ns, substeps=substeps)


def initial_state_vector(state: NavState) -> np.ndarray:
    return np.concatenate([state.position_ned, state.quaternion, state.velocity_body]).astype(float)


def nav_state_from_vector(x: np.ndarray) -> NavState:
    return NavState(position_ned=x[0:3].copy(), quaternion=x[3:7].copy(), velocity_body=x[7:13].copy())


class Simulator:
    """Advances the true vehicle one control step at a time with the thrust held constant.

    The thrust applied over a step is the thruster node's mean delivered thrust for that
    interval, so the impulse is exact whatever the control rate.
    """

    def __init__(
        self,
        vehicle: VehicleParams,
        clock: SimClock,
        seed: int,
        initial: NavState,
        current: ConstantCurrent | None = None,
    ) -> None:
        self.vehicle = vehicle
        self.clock = clock
        self.model = FossenModel(vehicle)
        self.B = allocation_matrix(vehicle.thrusters)
        self.thruster_names = [t.name for t in vehicle.thrusters]
        self.current = current or ConstantCurrent(np.zeros(3))
        self.sensors = SensorSuite(vehicle.sensors, seed, vehicle.rho, vehicle.gravity, vehicle.geodetic_origin)
        self.x = initial_state_vector(initial)
        self.thrust = np.zeros(len(self.thruster_names))
        self.physics_index = 0
        self.acceleration = np.zeros(6)

    @property
    def t_ns(self) -> int:
        return self.physics_index * self.clock.physics_ns

    @property
    def step_index(self) -> int:
        return self.physics_index // self.clock.substeps

    def state(self) -> NavState:
        return nav_state_from_vector(self.x)

    def wrench(self) -> np.ndarray:
        return self.B @ self.thrust

    def set_thrust(self, thrust: np.ndarray) -> None:
        if thrust.shape != self.thrust.shape or not np.all(np.isfinite(thrust)):
            raise ValueError("thrust vector has the wrong size or non-finite entries")
        self.thrust = thrust.astype(float)

    def initial_samples(self) -> list:
        """Sensor samples due at t = 0 (before the first step)."""
        self.acceleration = self._acceleration()
        return self.sensors.sample(0, self.clock.physics_dt, self.state(), self.acceleration[:3])

    def advance(self) -> list:
        """Integrate one control step; return the sensor samples that fell inside it, in time order."""
        tau = self.wrench()
        dt = self.clock.physics_dt
        samples: list = []
        for _ in range(self.clock.substeps):
            t = self.t_ns / NS_PER_S
            self.x = step_vehicle(self.model, self.x, tau, dt, self.current.velocity(t), np.zeros(6))
            self.physics_index += 1
            self.acceleration = self._acceleration()
            samples.extend(self.sensors.sample(self.physics_index, dt, self.state(), self.acceleration[:3]))
        return samples

    def _acceleration(self) -> np.ndarray:
        t = self.t_ns / NS_PER_S
        return self.model.acceleration(self.x, self.wrench(), self.current.velocity(t), np.zeros(6))

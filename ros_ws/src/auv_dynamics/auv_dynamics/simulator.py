"""Headless simulator core: vehicle physics, environment and sensors on an integer time grid.

Time is counted in integer nanoseconds and physics steps, never by adding floats, so a run of
the same seed reproduces every stamp and every sample bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_common.limits import physics_substeps
from auv_common.nav_types import NavState
from auv_common.nps_auv2_params import NpsAuv2Params
from auv_common.stamps import NS_PER_S
from auv_common.vehicle import VehicleParams
from auv_dynamics.environment import ConstantCurrent, CurrentModel, DisturbanceWrench
from auv_dynamics.faults import FaultSchedule, PlantThrusterFaults
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.models import make_vehicle_model
from auv_dynamics.plant_variation import ParameterVariation
from auv_dynamics.scenario import Scenario
from auv_dynamics.sensors import SensorSuite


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
        try:
            substeps = physics_substeps(control_rate, physics_rate)
        except ValueError as exc:
            raise ValueError(f"physics_rate {exc}") from None
        return cls(step_ns=step_ns, substeps=substeps)


def initial_state_vector(state: NavState) -> np.ndarray:
    return np.concatenate([state.position_ned, state.quaternion, state.velocity_body]).astype(float)


def nav_state_from_vector(x: np.ndarray) -> NavState:
    return NavState(position_ned=x[0:3].copy(), quaternion=x[3:7].copy(), velocity_body=x[7:13].copy())


@dataclass(frozen=True)
class Disturbances:
    """What the sea does besides the vehicle's own hydrodynamics (all optional), and injected faults."""

    current: CurrentModel | None = None
    wrench: DisturbanceWrench | None = None
    parameter_variation: ParameterVariation | None = None
    seabed_depth: float | None = None
    faults: FaultSchedule | None = None


class Simulator:
    """Advances the true vehicle one control step at a time with the actuator vector held constant.

    The vector is in the model's actuator_names order and units (thrust N, fin rad, propeller rpm).
    For thrusters it is the thruster node's mean delivered thrust over the interval, so the impulse
    is exact whatever the control rate. Current, disturbance wrench and payload variation are
    evaluated on the physics grid (the wrench at the step midpoint). Thruster faults act on the
    physics grid too: from the first physics step starting at or after `at`, the plant gets the
    faulted value (dead 0 N, stuck its thrust) whatever the held vector says. physics picks the
    model's implementation (physics_backend.py; None reads AUV_PHYSICS): both give the same bits.
    """

    def __init__(
        self,
        vehicle: VehicleParams | NpsAuv2Params,
        clock: SimClock,
        seed: int,
        initial: NavState,
        environment: Disturbances | None = None,
        physics: str | None = None,
    ) -> None:
        env = environment or Disturbances()
        self.vehicle = vehicle
        self.clock = clock
        self.base_model = make_vehicle_model(vehicle, physics)
        self.model = self.base_model
        self.current = env.current or ConstantCurrent(np.zeros(3))
        self.disturbance = env.wrench
        self.variation = env.parameter_variation
        self.faults = env.faults or FaultSchedule()
        self.sensors = SensorSuite(
            vehicle.sensors, seed, vehicle.rho, vehicle.gravity, vehicle.geodetic_origin, seabed_depth=env.seabed_depth,
            outages=self.faults,
        )
        x = initial_state_vector(initial)
        constrain = getattr(self.base_model, "constrain_state", None)
        self.x = constrain(x) if constrain else x
        self.actuators = np.zeros(len(self.base_model.actuator_names))
        self.thruster_faults = PlantThrusterFaults(self.faults, self.base_model.actuator_names)
        self.applied = self.actuators  # what the plant really gets this physics step (faults applied)
        self.physics_index = 0
        self.acceleration = np.zeros(6)
        self._zero_wrench = np.zeros(6)
        self._announced_ns = -1  # fault_events: transitions up to this time were told

    @property
    def t_ns(self) -> int:
        return self.physics_index * self.clock.physics_ns

    @property
    def step_index(self) -> int:
        return self.physics_index // self.clock.substeps

    def state(self) -> NavState:
        return nav_state_from_vector(self.x)

    def set_actuators(self, values: np.ndarray) -> None:
        """Hold these actuator values (model.actuator_names order) from the next step on."""
        values = np.asarray(values, dtype=float)
        if values.shape != self.actuators.shape or not np.all(np.isfinite(values)):
            raise ValueError("actuator vector has the wrong size or non-finite entries")
        self.actuators = values.copy()

    def initial_samples(self) -> list:
        """Sensor samples due at t = 0 (before the first step)."""
        self.applied = self.thruster_faults.apply(0, self.actuators)
        self.acceleration = self._acceleration(0.0)
        return self.sensors.sample(0, self.clock.physics_dt, self.state(), self.acceleration[:3],
                                   self.current.velocity(0.0))

    def advance(self) -> list:
        """Integrate one control step; return the sensor samples delivered inside it, in time order."""
        dt = self.clock.physics_dt
        samples: list = []
        for _ in range(self.clock.substeps):
            t = self.t_ns / NS_PER_S
            if self.variation is not None:
                self.model = self.variation.apply(self.base_model, t + 0.5 * dt)
            tau_env = self._environment_wrench(t + 0.5 * dt)
            self.applied = self.thruster_faults.apply(self.t_ns, self.actuators)
            self.x = step_vehicle(self.model, self.x, self.applied, dt, self.current.velocity(t), tau_env)
            self.physics_index += 1
            self.acceleration = self._acceleration(self.t_ns / NS_PER_S)
            samples.extend(self.sensors.sample(self.physics_index, dt, self.state(), self.acceleration[:3],
                                               self.current.velocity(self.t_ns / NS_PER_S)))
        return samples

    def _environment_wrench(self, t: float) -> np.ndarray:
        if self.disturbance is None:
            return self._zero_wrench
        return self.disturbance.wrench(t, self.x[3:7])

    def _acceleration(self, t: float) -> np.ndarray:
        return self.model.acceleration(self.x, self.applied, self.current.velocity(t), self._environment_wrench(t))

    def fault_events(self) -> list[str]:
        """The injected faults that began or ended since the last call, up to now (t_ns), as one line each:
        what the world did, for the run's events (the autopilot learns of it only through its sensors and
        the thruster node's reports)."""
        since, now = self._announced_ns, self.t_ns
        self._announced_ns = now
        out: list[tuple[int, str]] = []
        for f in self.faults.thrusters:
            if since < f.at_ns <= now:
                held = f"stuck at {f.thrust:g} N" if f.mode == "stuck" and f.thrust is not None else (
                    "stuck at its last thrust" if f.mode == "stuck" else "dead (0 N)")
                told = "never reported to the autopilot" if f.reported_ns is None else (
                    f"reported to the autopilot at {f.reported_ns / NS_PER_S:.3f} s")
                out.append((f.at_ns, f"injected fault: thruster {f.thruster} {held} from {f.at:.3f} s; {told}"))
        for o in self.faults.sensor_outages:
            start, end = round(o.start * NS_PER_S), round(o.end * NS_PER_S)
            if since < start <= now:
                out.append((start, f"injected fault: {o.sensor} outage from {o.start:.3f} s to {o.end:.3f} s"))
            if since < end <= now:
                out.append((end, f"injected fault: {o.sensor} outage over at {o.end:.3f} s"))
        return [text for _t, text in sorted(out)]

    def fault_values(self) -> dict[str, object]:
        """Diagnostics of the injected faults ({} without any): samples each outage suppressed so
        far (`<sensor>_outage_suppressed`) and the thrusters failed now (`thruster_faults`)."""
        values: dict[str, object] = {
            f"{name}_outage_suppressed": n for name, n in sorted(self.sensors.outage_suppressed.items())
        }
        if self.thruster_faults:
            values["thruster_faults"] = ",".join(self.thruster_faults.active(self.t_ns)) or "none"
        return values


def disturbances_from_scenario(scenario: Scenario, seed: int) -> Disturbances:
    env = scenario.environment
    return Disturbances(
        current=env.make_current(seed),
        wrench=env.disturbance,
        parameter_variation=env.parameter_variation,
        seabed_depth=env.seabed_depth,
        faults=scenario.faults,
    )

"""Scenario files: one YAML that fixes a whole run (vehicle, mission, start, water, sensors, seed).

A scenario is pure data, read strictly: unknown keys, wrong types and impossible values stop
start-up with the file and the dotted field named. Like missions the file speaks ROS where a
position is given (map ENU: x = east, y = north; depth positive down; yaw ENU, 0 = east,
counter-clockwise, as the bringup's --initial-pose); `initial_nav_state()` converts to the
cores' NED/FRD once. Disturbance forces are given in NED or body FRD axes, as the papers do.

This module reads and validates; the simulator builds the run from the result:
    plant params  = scenario.plant(vehicle)            (mismatch applied)
    current       = scenario.environment.make_current(scenario.seed)
    τ_env(t, q)   = scenario.environment.disturbance.wrench(t, q)
    model(t)      = scenario.environment.parameter_variation.apply(model, t)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import numpy as np
from pydantic import Discriminator, Field, PrivateAttr, Tag, ValidationInfo, field_validator, model_validator

from auv_common import frames
from auv_common.config import (
    ConfigError,
    Fields,
    file_reference,
    is_path_reference,
    named_file,
    packaged_config_dir,
    read_mapping,
)
from auv_common.limits import MAX_CURRENT, MAX_DEPTH, Coordinate, Depth, current_problem, physics_substeps
from auv_common.nav_types import NavState
from auv_common.nps_auv2_params import NpsAuv2Params
from auv_common.rotations import quaternion_from_euler
from auv_common.schema import FieldError, Number, Section, Text, magnitude, number, validate, vector
from auv_common.stamps import ns_from_seconds
from auv_common.timed_entries import LAW_SCHEDULE_PATTERN
from auv_common.vehicle import VehicleParams, load_vehicle, vehicle_file
from auv_dynamics.environment import (
    ConstantCurrent,
    CurrentModel,
    DisturbanceWrench,
    GaussMarkovCurrent,
    GaussMarkovCurrentConfig,
    GaussMarkovProcess,
    Signal,
    Sinusoid,
)
from auv_dynamics.faults import FaultSchedule, FaultsModel
from auv_dynamics.plant_variation import MISMATCH_FIELDS, ModelMismatch, ParameterVariation
from auv_dynamics.sensors import SensorSuite

SCENARIO_DIR = packaged_config_dir(__file__, "auv_dynamics", "scenarios")

T = TypeVar("T")

# Physical ranges of scenario numbers (any real AUV run fits; a value outside is a typo or a unit error).
MAX_BODY_SPEED = 10.0  # m/s and rad/s: start body velocity entries
MAX_WRENCH = 1e6  # N, N m: disturbance bias and amplitude
MAX_FREQUENCY = 1e3  # Hz: disturbance sinusoids (the physics rate is at most 1e4 Hz)
MAX_TIME_CONSTANT = 1e6  # s: Gauss-Markov time constants and current grid step
MAX_DIRECTION = 3600.0  # deg: Gauss-Markov current direction values
MAX_GAIN = 10.0  # payload variation gains and model-mismatch factor (x10 is no longer the same vehicle)
MAX_OMEGA = 1e3  # rad/s: payload variation


@dataclass(frozen=True)
class InitialState:
    """Start pose in map ENU (x east, y north, m; depth down, m; yaw ENU, rad) and body velocity in
    base_link FLU [u, v, w, p, q, r] (m/s, rad/s), REP-103."""

    x: float = 0.0
    y: float = 0.0
    depth: float = 0.0
    yaw: float = 0.0
    body_velocity: tuple[float, ...] = (0.0,) * 6

    @property
    def pose(self) -> list[float]:
        """[x, y, depth, yaw]: the bringup's --initial-pose / the simulator node's initial_pose."""
        return [self.x, self.y, self.depth, self.yaw]

    def nav_state(self) -> NavState:
        """The same start as NED position, level attitude body FRD -> NED and FRD velocity."""
        velocity = frames.wrench_flu_to_frd(np.array(self.body_velocity, dtype=float))
        return NavState(
            position_ned=frames.enu_to_ned(np.array([self.x, self.y, -self.depth])),
            quaternion=quaternion_from_euler(0.0, 0.0, frames.yaw_enu_to_ned(self.yaw)),
            velocity_body=velocity,
        )


@dataclass(frozen=True)
class Environment:
    """Current (constant or Gauss–Markov), optional disturbance wrench, payload variation, mismatch, seabed."""

    current: ConstantCurrent | GaussMarkovCurrentConfig = field(default_factory=ConstantCurrent)
    disturbance: DisturbanceWrench | None = None
    parameter_variation: ParameterVariation | None = None
    mismatch: ModelMismatch | None = None
    seabed_depth: float | None = None

    def make_current(self, seed: int) -> CurrentModel:
        """A fresh current model for a run of this seed (a Gauss–Markov realisation is stateful)."""
        if isinstance(self.current, GaussMarkovCurrentConfig):
            return GaussMarkovCurrent(self.current, seed)
        return self.current


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. vehicle and mission: packaged names or absolute paths."""

    name: str
    vehicle: str
    initial_state: InitialState
    duration: float
    seed: int
    mission: str | None = None
    environment: Environment = field(default_factory=Environment)
    sensors: Mapping[str, Any] = field(default_factory=dict)
    control_rate: float = 10.0
    physics_rate: float = 100.0
    description: str = ""
    source: str = ""
    faults: FaultSchedule = field(default_factory=FaultSchedule)  # faults.py: thruster failures, sensor outages
    controller: str | None = None  # control.law: the law to fly with (bringup's --controller default); None = pid
    law_schedule: tuple[str, ...] = ()  # control.law_schedule: 'law@seconds' swaps for the controller node
    control_parameters: Mapping[str, float] = field(default_factory=dict)  # control.parameters: '<law>.<key>'
    commands: tuple[tuple[int, str], ...] = ()  # (sim time ns, pause|resume|abort): the planner's command_schedule

    def initial_nav_state(self) -> NavState:
        return self.initial_state.nav_state()

    def vehicle_params(self) -> VehicleParams | NpsAuv2Params:
        """The vehicle file as controllers and estimators know it, with the scenario's sensor overrides."""
        vehicle = load_vehicle(self.vehicle)
        return dataclasses.replace(vehicle, sensors=merge_sensors(vehicle.sensors, self.sensors))

    def plant(self, vehicle: VehicleParams | NpsAuv2Params | None = None) -> VehicleParams | NpsAuv2Params:
        """What the simulator integrates: the vehicle with the scenario's model mismatch applied."""
        vehicle = self.vehicle_params() if vehicle is None else vehicle
        mismatch = self.environment.mismatch
        return vehicle if mismatch is None else mismatch.apply(vehicle)


def merge_sensors(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Vehicle sensors with scenario overrides: per sensor, keys replace keys; `sensor: null` removes it."""
    merged = {name: dict(cfg) if isinstance(cfg, Mapping) else cfg for name, cfg in base.items()}
    for name, cfg in overrides.items():
        if cfg is None:
            merged.pop(name, None)
        elif isinstance(cfg, Mapping) and isinstance(merged.get(name), Mapping):
            merged[name] = {**merged[name], **cfg}
        else:
            merged[name] = dict(cfg) if isinstance(cfg, Mapping) else cfg
    return merged


def scenario_file(name_or_path: str | Path) -> Path:
    """An existing path as is, or the packaged config/scenarios/<name>.yaml of a bare name."""
    return named_file(name_or_path, SCENARIO_DIR, "scenario")


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario (path or packaged name); any defect raises ConfigError naming the field."""
    data, source = read_mapping(scenario_file(path))
    model = validate(ScenarioModel, data, source, {"base": Path(source).resolve().parent})
    vehicle = model.vehicle_params
    sensors = dict(model.sensors or {})
    environment = model.environment.build()
    # the vehicle's own sensors first, so that their errors name the vehicle file; then the merged
    # set must parse as the simulator will parse it; errors name the scenario (its overrides)
    SensorSuite(Fields(dict(vehicle.sensors or {}), str(vehicle_file(model.vehicle)), "sensors"), 0, vehicle.rho,
                vehicle.gravity, vehicle.geodetic_origin, environment.seabed_depth)
    SensorSuite(Fields(merge_sensors(vehicle.sensors, sensors), source, "sensors"), 0, vehicle.rho, vehicle.gravity,
                vehicle.geodetic_origin, environment.seabed_depth)
    return Scenario(
        name=model.name or Path(source).stem,
        description=model.description,
        vehicle=model.vehicle,
        mission=model.mission,
        initial_state=model.initial_state.build(),
        environment=environment,
        sensors=sensors,
        duration=model.duration,
        seed=model.seed,
        control_rate=model.control_rate,
        physics_rate=model.physics_rate,
        source=source,
        faults=model.faults.build(),
        controller=model.control.law,
        law_schedule=tuple(model.control.law_schedule),
        control_parameters=dict(model.control.parameters),
        commands=tuple(sorted((ns_from_seconds(c.at), c.command) for c in model.commands)),
    )


# ------------------------------------------------------------------------------ schema


def _built(loc: tuple[str | int, ...], build: Callable[[], T]) -> T:
    """Run a core constructor; its ValueError becomes a FieldError at loc."""
    try:
        return build()
    except ValueError as exc:
        raise FieldError(loc, str(exc)) from exc


class InitialStateModel(Section):
    """Start pose in map ENU and body velocity in base_link FLU (see InitialState)."""

    x: Coordinate = 0.0
    y: Coordinate = 0.0
    depth: Depth = 0.0
    yaw: magnitude(2.0 * math.pi) = 0.0
    body_velocity: vector(magnitude(MAX_BODY_SPEED), 6) = [0.0] * 6

    def build(self) -> InitialState:
        return InitialState(self.x, self.y, self.depth, self.yaw, tuple(self.body_velocity))


def _gauss_markov_model(limit: float, name: str) -> type[Section]:
    """A Gauss-Markov section whose |mean|, |min|, |max|, |initial| and noise are bounded by limit (file units)."""

    class GaussMarkovModel(Section):
        mean: magnitude(limit)
        time_constant: number(gt=0.0, le=MAX_TIME_CONSTANT)
        noise: number(ge=0.0, le=limit)
        min: magnitude(limit) | None = None
        max: magnitude(limit) | None = None
        initial: magnitude(limit) | None = None

        @model_validator(mode="after")
        def _ordered(self) -> GaussMarkovModel:
            if self.min is not None and self.max is not None and not self.min < self.max:
                raise FieldError(("max",), f"must be > min, got [{self.min:g}, {self.max:g}]")
            return self

        def build(self, scale: float = 1.0, default_min: float = -math.inf, sign: float = 1.0) -> GaussMarkovProcess:
            """The process in core units: values times scale; sign -1 flips up (file) to down (core)."""
            low = default_min if self.min is None else self.min * scale
            high = math.inf if self.max is None else self.max * scale
            low, high = (low, high) if sign > 0 else (-high, -low)
            initial = None if self.initial is None else sign * self.initial * scale
            return _built(("initial" if self.initial is not None else "mean",), lambda: GaussMarkovProcess(
                sign * self.mean * scale, self.time_constant, self.noise * scale, low, high, initial))

    GaussMarkovModel.__name__ = GaussMarkovModel.__qualname__ = name
    return GaussMarkovModel


GaussMarkovSpeed = _gauss_markov_model(MAX_CURRENT, "GaussMarkovSpeed")
GaussMarkovDirection = _gauss_markov_model(MAX_DIRECTION, "GaussMarkovDirection")


class ConstantCurrentModel(Section):
    """type: constant; velocity [vx, vy, vz] map ENU (m/s, like --current)."""

    type: Literal["constant"]
    velocity: vector(Number, 3)

    @model_validator(mode="after")
    def _speed(self) -> ConstantCurrentModel:
        problem = current_problem(self.velocity)
        if problem:
            raise FieldError(("velocity",), problem)
        return self

    def build(self) -> ConstantCurrent:
        return ConstantCurrent(frames.enu_to_ned(np.array(self.velocity, dtype=float)))


class GaussMarkovCurrentModel(Section):
    """type: gauss_markov; speed (m/s), direction (deg, compass, toward), optional vertical_up (m/s, up)."""

    type: Literal["gauss_markov"]
    dt: number(gt=0.0, le=MAX_TIME_CONSTANT) = 0.1
    speed: GaussMarkovSpeed
    direction: GaussMarkovDirection
    vertical_up: GaussMarkovSpeed | None = None

    @model_validator(mode="after")
    def _builds(self) -> GaussMarkovCurrentModel:
        self.build()
        return self

    def build(self) -> GaussMarkovCurrentConfig:
        speed = _nested(("speed",), lambda: self.speed.build(default_min=0.0))
        direction = _nested(("direction",), lambda: self.direction.build(scale=math.pi / 180.0))
        vertical = None
        if self.vertical_up is not None:  # the file says up (ENU z); the core wants down (NED)
            vertical = _nested(("vertical_up",), lambda: self.vertical_up.build(sign=-1.0))
        return _built(("speed",), lambda: GaussMarkovCurrentConfig(speed, direction, vertical, self.dt))


def _nested(loc: tuple[str | int, ...], build: Callable[[], T]) -> T:
    """A child's FieldError re-rooted under loc."""
    try:
        return build()
    except FieldError as exc:
        raise FieldError(loc + exc.loc, exc.problem) from None


class SinusoidModel(Section):
    """bias + amplitude sin(2π frequency_hz t + phase); amplitude and frequency_hz come together."""

    bias: magnitude(MAX_WRENCH) = 0.0
    amplitude: magnitude(MAX_WRENCH) | None = None
    frequency_hz: number(ge=0.0, le=MAX_FREQUENCY) | None = None
    phase: Number | None = None

    @model_validator(mode="after")
    def _complete(self) -> SinusoidModel:
        if (self.amplitude is None) != (self.frequency_hz is None):
            raise FieldError(("frequency_hz" if self.frequency_hz is None else "amplitude",), "is missing")
        if self.phase is not None and self.amplitude is None:
            raise FieldError(("phase",), "needs an amplitude and a frequency_hz")
        return self

    def terms(self) -> tuple[Sinusoid, ...]:
        if self.amplitude is None:
            return ()
        return (Sinusoid(self.amplitude, self.frequency_hz, self.phase or 0.0),)


def _signal_kind(value: Any) -> str:
    return "sinusoid" if isinstance(value, Mapping) else "sum" if isinstance(value, list) else "constant"


# A number (constant), a {bias, amplitude, frequency_hz, phase} mapping, or a non-empty list of them (summed).
SignalSpec = Annotated[
    Annotated[magnitude(MAX_WRENCH), Tag("constant")]
    | Annotated[SinusoidModel, Tag("sinusoid")]
    | Annotated[Annotated[list[SinusoidModel], Field(min_length=1)], Tag("sum")],
    Discriminator(_signal_kind),
]


def _signal(spec: float | SinusoidModel | list[SinusoidModel]) -> Signal:
    if isinstance(spec, float):
        return Signal(spec)
    parts = spec if isinstance(spec, list) else [spec]
    return Signal(sum(p.bias for p in parts), tuple(t for p in parts for t in p.terms()))


class DisturbanceModel(Section):
    """A wrench in NED or body FRD axes: three force and three torque signals (N, N m)."""

    frame: Literal["ned", "body"]
    force: vector(SignalSpec, 3) = [0.0, 0.0, 0.0]
    torque: vector(SignalSpec, 3) = [0.0, 0.0, 0.0]

    def build(self) -> DisturbanceWrench:
        force, torque = (tuple(_signal(s) for s in v) for v in (self.force, self.torque))
        return DisturbanceWrench(self.frame, force, torque)


class ParameterVariationModel(Section):
    """Payload variation: gains on mass, inertia, added mass at omega (rad/s)."""

    mass_gain: number(ge=0.0, le=MAX_GAIN) = 0.0
    inertia_gain: number(ge=0.0, le=MAX_GAIN) = 0.0
    added_mass_gain: number(ge=0.0, le=MAX_GAIN) = 0.0
    omega: number(gt=0.0, le=MAX_OMEGA)
    phase: Number = 0.0

    @model_validator(mode="after")
    def _builds(self) -> ParameterVariationModel:
        self.build()
        return self

    def build(self) -> ParameterVariation:
        return _built(("omega",), lambda: ParameterVariation(
            self.mass_gain, self.inertia_gain, self.added_mass_gain, self.omega, self.phase))


class MismatchModel(Section):
    """The plant's coefficients = factor x the vehicle file's, for the listed fields."""

    factor: number(gt=0.0, le=MAX_GAIN)
    fields: list[Literal[MISMATCH_FIELDS]] = list(ModelMismatch().fields)

    @model_validator(mode="after")
    def _builds(self) -> MismatchModel:
        self.build()
        return self

    def build(self) -> ModelMismatch:
        return _built(("fields",), lambda: ModelMismatch(self.factor, tuple(self.fields)))


class EnvironmentModel(Section):
    """Current (constant or Gauss-Markov), disturbance, payload variation, model mismatch, seabed (m)."""

    current: Annotated[ConstantCurrentModel | GaussMarkovCurrentModel, Field(discriminator="type")] | None = None
    disturbance: DisturbanceModel | None = None
    parameter_variation: ParameterVariationModel | None = None
    mismatch: MismatchModel | None = None
    seabed_depth: number(gt=0.0, le=MAX_DEPTH) | None = None

    def build(self) -> Environment:
        def opt(part: Any) -> Any:
            return None if part is None else part.build()

        return Environment(
            current=ConstantCurrent() if self.current is None else self.current.build(),
            disturbance=opt(self.disturbance), parameter_variation=opt(self.parameter_variation),
            mismatch=opt(self.mismatch), seabed_depth=self.seabed_depth,
        )




class ControlModel(Section):
    """What the controller node is told: the law to fly, its parameters, live swaps at sim times.

    law is a registered control law name (auv_control.laws), used unless --controller is given;
    checked by bringup (unset: pid).
    law_schedule entries are 'law@seconds' (e.g. roc@30); bringup hands them to the controller's
    `law_schedule` parameter and checks the law names against the registry (auv_control.laws).
    parameters are law parameters '<law>.<key>' (e.g. roc.nominal.mass_scale: 0.8, a deliberately
    wrong nominal model), checked by bringup against the laws' specs and given to the controller.
    """

    law: Text | None = None
    law_schedule: list[Annotated[str, Field(pattern=f"^{LAW_SCHEDULE_PATTERN}$")]] = []
    parameters: dict[Annotated[str, Field(pattern=r"^[a-z_0-9]+\.[A-Za-z_0-9.]+$")], Number] = {}
class MissionCommandModel(Section):
    """A mission command at a sim time (s): the planner applies it at the first step stamped >= at."""

    command: Literal["pause", "resume", "abort"]
    at: number(ge=0.0, le=1e6)


class ScenarioModel(Section):
    """The scenario file (config/scenarios/<name>.yaml). vehicle/mission: packaged names or paths
    (relative to the scenario's directory); sensors: per-sensor overrides of the vehicle's (null removes)."""

    name: Text | None = None
    description: str = ""
    vehicle: Text
    mission: Text | None = None
    initial_state: InitialStateModel = InitialStateModel()
    environment: EnvironmentModel = EnvironmentModel()
    sensors: dict[str, Any] | None = None
    duration: number(gt=0.0)
    seed: Annotated[int, Field(ge=0)]
    control_rate: number(gt=0.0) = 10.0
    physics_rate: number(gt=0.0) = 100.0
    faults: FaultsModel = FaultsModel()
    control: ControlModel = ControlModel()
    commands: list[MissionCommandModel] = []  # mission commands at sim times (planner's command_schedule)
    _vehicle: Any = PrivateAttr(None)

    @field_validator("vehicle", "mission")
    @classmethod
    def _reference(cls, text: str | None, info: ValidationInfo) -> str | None:
        """A packaged name stays a name; a path is made absolute against the scenario's directory."""
        reference = file_reference(text, (info.context or {}).get("base", Path.cwd()))
        if reference is not None and is_path_reference(reference) and not Path(reference).is_file():
            raise FieldError((), f"no such file {reference}")
        return reference

    @model_validator(mode="after")
    def _consistent(self) -> ScenarioModel:
        try:
            params = load_vehicle(vehicle_file(self.vehicle))
        except ConfigError as exc:
            raise FieldError(("vehicle",), f"{self.vehicle!r} does not load: {exc}") from None
        self._vehicle = params
        try:
            physics_substeps(self.control_rate, self.physics_rate)  # the simulator's SimClock.from_rates rule
        except ValueError as exc:
            raise FieldError(("physics_rate",), str(exc)) from None
        env = self.environment
        for key in ("mismatch", "parameter_variation"):  # both act on Fossen mass/damping coefficients
            if getattr(env, key) is not None and params.model != "fossen":
                raise FieldError(("environment", key),
                                 f"needs a Fossen (model: fossen) vehicle, {self.vehicle!r} is {params.model!r}")
        if env.mismatch is not None:
            _built(("environment", "mismatch"), lambda: env.mismatch.build().apply(params))
        sensors = merge_sensors(params.sensors, self.sensors or {})
        _nested(("faults",), lambda: self.faults.check_against(params, sensors))
        return self

    @property
    def vehicle_params(self) -> VehicleParams | NpsAuv2Params:
        """The vehicle file as loaded by the validation."""
        return self._vehicle

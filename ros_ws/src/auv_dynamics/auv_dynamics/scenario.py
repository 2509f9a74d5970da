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
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_common import frames
from auv_common.config import ConfigError, Fields, load_yaml, named_file, packaged_config_dir, reject_unknown
from auv_common.nav_types import NavState
from auv_common.nps_auv2_params import NpsAuv2Params
from auv_common.rotations import quaternion_from_euler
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
from auv_dynamics.faults import FaultSchedule, parse_faults
from auv_dynamics.plant_variation import MISMATCH_FIELDS, ModelMismatch, ParameterVariation
from auv_dynamics.sensors import SensorSuite

SCENARIO_DIR = packaged_config_dir(__file__, "auv_dynamics", "scenarios")

_TOP_KEYS = {
    "name", "description", "vehicle", "mission", "initial_state", "environment", "sensors",
    "duration", "seed", "control_rate", "physics_rate", "faults",
}
_INITIAL_KEYS = {"x", "y", "depth", "yaw", "body_velocity"}
_ENVIRONMENT_KEYS = {"current", "disturbance", "parameter_variation", "mismatch", "seabed_depth"}
_GM_KEYS = {"mean", "time_constant", "noise", "min", "max", "initial"}
_SINUSOID_KEYS = {"bias", "amplitude", "frequency_hz", "phase"}

# Physical ranges of scenario numbers (any real AUV run fits; a value outside is a typo or a unit error).
MAX_CURRENT = 10.0  # m/s: current speed, any component or the constant current's magnitude
MAX_EXTENT = 1e6  # m: start x, y from the map origin
MAX_DEPTH = 11_000.0  # m: the deepest ocean; start depth and seabed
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
    root, source = load_yaml(scenario_file(path))
    reject_unknown(root, _TOP_KEYS)
    base = Path(source).resolve().parent
    vehicle = _reference(root, "vehicle", base)
    try:
        params = load_vehicle(vehicle_file(vehicle))
    except ConfigError as exc:
        raise root.error("vehicle", f"{vehicle!r} does not load: {exc}") from exc
    mission = _reference(root, "mission", base) if root.has("mission") and root.raw("mission") is not None else None

    sensors = root.raw("sensors", {}) or {}
    if not isinstance(sensors, Mapping):
        raise root.error("sensors", f"must be a mapping of sensor overrides, got {type(sensors).__name__}")
    environment = _environment(root.section("environment", {}))
    _check_sensors(root, merge_sensors(params.sensors, sensors), params, environment.seabed_depth)

    control_rate = root.number("control_rate", 10.0, positive=True)
    physics_rate = root.number("physics_rate", 100.0, positive=True)
    substeps = round(physics_rate / control_rate)  # the simulator's SimClock.from_rates rule
    if substeps < 1 or abs(substeps * control_rate - physics_rate) > 1e-6 * physics_rate:
        raise root.error("physics_rate", f"{physics_rate:g} Hz is no whole multiple of control_rate {control_rate:g}")
    env_fields = root.section("environment", {})
    for key in ("mismatch", "parameter_variation"):  # both act on Fossen mass/damping coefficients
        if getattr(environment, key) is not None and not isinstance(params, VehicleParams):
            raise env_fields.error(key, f"needs a Fossen (model: fossen) vehicle, {vehicle!r} is {params.model!r}")
    if environment.mismatch is not None:
        _wrap(env_fields, "mismatch", lambda: environment.mismatch.apply(params))

    return Scenario(
        name=root.text("name", Path(source).stem),
        description=_optional_text(root, "description"),
        vehicle=vehicle,
        mission=mission,
        initial_state=_initial_state(root.section("initial_state", {})),
        environment=environment,
        sensors=dict(sensors),
        duration=root.number("duration", positive=True),
        seed=root.integer("seed", minimum=0),
        control_rate=control_rate,
        physics_rate=physics_rate,
        source=source,
        faults=parse_faults(root.section("faults", {}), params, merge_sensors(params.sensors, sensors)),
    )


# ------------------------------------------------------------------------------ sections


def _wrap(fields: Fields, key: str, build: Any) -> Any:
    """Run a constructor; its ValueError becomes a ConfigError on fields.key."""
    try:
        return build()
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise fields.error(key, str(exc)) from exc


def _optional_text(fields: Fields, key: str) -> str:
    value = fields.raw(key, "")
    if not isinstance(value, str):
        raise fields.error(key, f"must be a string, got {value!r}")
    return value


def _reference(root: Fields, key: str, base: Path) -> str:
    """A packaged name stays a name; a path is made absolute against the scenario's directory."""
    text = root.text(key)
    if "/" in text or text.endswith((".yaml", ".yml")):
        path = Path(text).expanduser()
        path = path if path.is_absolute() else base / path
        if not path.is_file():
            raise root.error(key, f"no such file {path}")
        return str(path)
    return text


def _initial_state(fields: Fields) -> InitialState:
    reject_unknown(fields, _INITIAL_KEYS)
    velocity = fields.vector("body_velocity", 6, [0.0] * 6)
    for i, value in enumerate(velocity):
        if abs(value) > MAX_BODY_SPEED:
            raise ConfigError(fields.source, f"{fields.name('body_velocity')}[{i}]",
                              f"magnitude must be <= {MAX_BODY_SPEED:g}, got {value:g}")
    return InitialState(
        x=fields.number("x", 0.0, minimum=-MAX_EXTENT, maximum=MAX_EXTENT),
        y=fields.number("y", 0.0, minimum=-MAX_EXTENT, maximum=MAX_EXTENT),
        depth=fields.number("depth", 0.0, minimum=0.0, maximum=MAX_DEPTH),
        yaw=fields.number("yaw", 0.0, minimum=-2.0 * math.pi, maximum=2.0 * math.pi),
        body_velocity=tuple(float(v) for v in velocity),
    )


def _environment(fields: Fields) -> Environment:
    reject_unknown(fields, _ENVIRONMENT_KEYS)
    seabed = fields.raw("seabed_depth", None)
    return Environment(
        current=_current(fields.section("current")) if fields.has("current") else ConstantCurrent(),
        disturbance=_disturbance(fields.section("disturbance")) if fields.has("disturbance") else None,
        parameter_variation=_variation(fields.section("parameter_variation"))
        if fields.has("parameter_variation") else None,
        mismatch=_mismatch(fields.section("mismatch")) if fields.has("mismatch") else None,
        seabed_depth=None if seabed is None else fields.number("seabed_depth", positive=True, maximum=MAX_DEPTH),
    )


def _current(fields: Fields) -> ConstantCurrent | GaussMarkovCurrentConfig:
    """constant: velocity [vx, vy, vz] map ENU (m/s, like --current). gauss_markov: see ibubble_current.yaml."""
    kind = fields.text("type", choices=("constant", "gauss_markov"))
    if kind == "constant":
        reject_unknown(fields, {"type", "velocity"})
        velocity = fields.vector("velocity", 3)
        if not float(np.linalg.norm(velocity)) <= MAX_CURRENT:
            raise fields.error("velocity", f"speed must be <= {MAX_CURRENT:g} m/s, got {np.linalg.norm(velocity):g}")
        return ConstantCurrent(frames.enu_to_ned(velocity))
    reject_unknown(fields, {"type", "dt", "speed", "direction", "vertical_up"})
    speed = _gauss_markov(fields.section("speed"), scale=1.0, default_min=0.0, limit=MAX_CURRENT)
    direction = _gauss_markov(fields.section("direction"), scale=math.pi / 180.0, limit=MAX_DIRECTION)
    vertical = None
    if fields.has("vertical_up"):  # the file says up (ENU z); the core wants down (NED)
        up = _gauss_markov(fields.section("vertical_up"), scale=1.0, limit=MAX_CURRENT)
        vertical = _wrap(fields, "vertical_up", lambda: GaussMarkovProcess(
            -up.mean, up.time_constant, up.noise, -up.maximum, -up.minimum,
            None if up.initial is None else -up.initial,
        ))
    dt = fields.number("dt", 0.1, positive=True, maximum=MAX_TIME_CONSTANT)
    return _wrap(fields, "speed", lambda: GaussMarkovCurrentConfig(speed, direction, vertical, dt))


def _gauss_markov(
    fields: Fields, scale: float, default_min: float = -math.inf, limit: float = math.inf
) -> GaussMarkovProcess:
    """mean, time_constant (s), noise (units/√s), optional min/max/initial; values times `scale`.

    limit bounds |mean|, |min|, |max|, |initial| and noise in file units.
    """
    reject_unknown(fields, _GM_KEYS)

    def opt(key: str, default: float | None) -> float | None:
        return fields.number(key, minimum=-limit, maximum=limit) * scale if fields.has(key) else default

    minimum = opt("min", default_min)
    maximum = opt("max", math.inf)
    if fields.has("min") and fields.has("max") and not minimum < maximum:
        raise fields.error("max", f"must be > min, got [{minimum / scale:g}, {maximum / scale:g}]")
    return _wrap(fields, "initial" if fields.has("initial") else "mean", lambda: GaussMarkovProcess(
        mean=fields.number("mean", minimum=-limit, maximum=limit) * scale,
        time_constant=fields.number("time_constant", positive=True, maximum=MAX_TIME_CONSTANT),
        noise=fields.number("noise", minimum=0.0, maximum=limit) * scale,
        minimum=minimum,
        maximum=maximum,
        initial=opt("initial", None),
    ))


def _disturbance(fields: Fields) -> DisturbanceWrench:
    reject_unknown(fields, {"frame", "force", "torque"})
    frame = fields.text("frame", choices=("ned", "body"))
    force = _signals(fields, "force")
    torque = _signals(fields, "torque")
    return DisturbanceWrench(frame, force, torque)


def _signals(fields: Fields, key: str) -> tuple[Signal, Signal, Signal]:
    items = fields.items(key, [0.0, 0.0, 0.0])
    if len(items) != 3:
        raise fields.error(key, f"must have 3 components, got {len(items)}")
    signals = [_signal(item, fields.source, f"{fields.name(key)}[{i}]") for i, item in enumerate(items)]
    return signals[0], signals[1], signals[2]


def _signal(value: Any, source: str, name: str) -> Signal:
    """A number (constant), a {bias, amplitude, frequency_hz, phase} mapping, or a list of them (summed)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return Signal(Fields({"bias": value}, source, name).number("bias", minimum=-MAX_WRENCH, maximum=MAX_WRENCH))
    parts = value if isinstance(value, list) else [value]
    if not parts:
        raise ConfigError(source, name, "must be a number, a sinusoid mapping or a non-empty list of them")
    bias, terms = 0.0, []
    for i, part in enumerate(parts):
        item = Fields(part, source, f"{name}[{i}]" if isinstance(value, list) else name)
        reject_unknown(item, _SINUSOID_KEYS)
        bias += item.number("bias", 0.0, minimum=-MAX_WRENCH, maximum=MAX_WRENCH)
        if item.has("amplitude") or item.has("frequency_hz"):
            terms.append(Sinusoid(item.number("amplitude", minimum=-MAX_WRENCH, maximum=MAX_WRENCH),
                                  item.number("frequency_hz", minimum=0.0, maximum=MAX_FREQUENCY),
                                  item.number("phase", 0.0)))
        elif item.has("phase"):
            raise item.error("phase", "needs an amplitude and a frequency_hz")
    return Signal(bias, tuple(terms))


def _variation(fields: Fields) -> ParameterVariation:
    reject_unknown(fields, {"mass_gain", "inertia_gain", "added_mass_gain", "omega", "phase"})
    return _wrap(fields, "omega", lambda: ParameterVariation(
        mass_gain=fields.number("mass_gain", 0.0, minimum=0.0, maximum=MAX_GAIN),
        inertia_gain=fields.number("inertia_gain", 0.0, minimum=0.0, maximum=MAX_GAIN),
        added_mass_gain=fields.number("added_mass_gain", 0.0, minimum=0.0, maximum=MAX_GAIN),
        omega=fields.number("omega", positive=True, maximum=MAX_OMEGA),
        phase=fields.number("phase", 0.0),
    ))


def _mismatch(fields: Fields) -> ModelMismatch:
    reject_unknown(fields, {"factor", "fields"})
    names = fields.items("fields", list(ModelMismatch().fields))
    for i, name in enumerate(names):
        if name not in MISMATCH_FIELDS:
            raise ConfigError(fields.source, f"{fields.name('fields')}[{i}]",
                              f"must be one of {list(MISMATCH_FIELDS)}, got {name!r}")
    return _wrap(fields, "fields", lambda: ModelMismatch(fields.number("factor", positive=True, maximum=MAX_GAIN),
                                                                     tuple(names)))


def _check_sensors(root: Fields, merged: dict[str, Any], params: Any, seabed: float | None) -> None:
    """The merged sensor set must parse as the simulator will parse it; errors name the scenario."""
    SensorSuite(Fields(merged, root.source, "sensors"), 0, params.rho, params.gravity, params.geodetic_origin, seabed)

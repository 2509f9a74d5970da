"""Fault injection: the scenario's `faults:` section and the plant-side schedule it defines.

    faults:
      thrusters:
        - {thruster: T3, mode: dead, at: 30.0, reported_after: 0.5}
        - {thruster: T5, mode: stuck, at: 60.0, thrust: 10.0}
      sensor_outages:
        - {sensor: dvl, start: 40.0, end: 100.0}

Thruster faults (Fossen thruster vehicles only; fins and propeller of a fin-and-propeller vehicle cannot
fail here): from `at` (s of sim time) a `dead` thruster delivers 0 N and a `stuck` one its
`thrust` (N, within the thruster's limits) or, without `thrust`, the value it was delivering up
to `at` (the last physics step before it; at t = 0 the first command) — whatever it is
commanded. `reported_after` (s, >= 0) is when the autopilot's thruster node is told
(at + reported_after); without it the autopilot is never told.

Sensor outages: during [start, end) the sensor (imu, dvl, dvl_water, pressure, usbl, gps; one configured on
the vehicle after the scenario's overrides) publishes nothing: a sample measured or due for
delivery in the window is dropped. Its noise is still drawn, so outside the window the samples
are bit-identical to a run without the outage. Windows of one sensor must not overlap.

All times are compared in integer nanoseconds (round(t·1e9)), like the simulator's clock, so a
fault lands on the same physics step on every machine. Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import ValidationInfo, model_validator

from auv_common.schema import FieldError, Number, Section, Text, number, validate
from auv_common.stamps import NS_PER_S

THRUSTER_MODES = ("dead", "stuck")
SENSORS = ("imu", "dvl", "dvl_water", "pressure", "usbl", "gps")


def seconds_to_ns(t: float) -> int:
    return round(t * NS_PER_S)


@dataclass(frozen=True)
class ThrusterFault:
    """One thruster's failure: `dead` (0 N) or `stuck` (thrust N, None = held at `at`) from `at` s."""

    thruster: str
    mode: str
    at: float
    thrust: float | None = None
    reported_after: float | None = None

    @property
    def at_ns(self) -> int:
        return seconds_to_ns(self.at)

    @property
    def reported_ns(self) -> int | None:
        """Sim time (ns) from which the autopilot knows, or None if it is never told."""
        return None if self.reported_after is None else seconds_to_ns(self.at + self.reported_after)


@dataclass(frozen=True)
class SensorOutage:
    """No samples from `sensor` during [start, end) s."""

    sensor: str
    start: float
    end: float

    def contains(self, t_ns: int) -> bool:
        return seconds_to_ns(self.start) <= t_ns < seconds_to_ns(self.end)


@dataclass(frozen=True)
class FaultSchedule:
    """The validated `faults:` section (empty: no faults)."""

    thrusters: tuple[ThrusterFault, ...] = ()
    sensor_outages: tuple[SensorOutage, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.thrusters or self.sensor_outages)

    def outages(self, sensor: str) -> tuple[SensorOutage, ...]:
        return tuple(o for o in self.sensor_outages if o.sensor == sensor)

    def in_outage(self, sensor: str, t_ns: int) -> bool:
        return any(o.contains(t_ns) for o in self.sensor_outages if o.sensor == sensor)

    def reports(self) -> list[tuple[int, str]]:
        """(sim time ns, thruster) at which the autopilot is told, in time order (then name)."""
        return sorted((f.reported_ns, f.thruster) for f in self.thrusters if f.reported_ns is not None)


class PlantThrusterFaults:
    """Applies the thruster faults to the plant's actuator vector on the physics grid (stateful:
    a `stuck` fault without `thrust` keeps the value the plant got on the physics step before)."""

    def __init__(self, schedule: FaultSchedule, actuator_names: Sequence[str]) -> None:
        index = {name: i for i, name in enumerate(actuator_names)}
        unknown = [f.thruster for f in schedule.thrusters if f.thruster not in index]
        if unknown:
            raise ValueError(f"thruster faults name unknown actuators {unknown}, known: {list(actuator_names)}")
        self.faults = [(index[f.thruster], f) for f in schedule.thrusters]
        self.stuck: dict[int, float] = {}  # actuator index -> held value, once struck
        self.last: np.ndarray | None = None  # what the previous physics step applied

    def __bool__(self) -> bool:
        return bool(self.faults)

    def apply(self, t_ns: int, actuators: np.ndarray) -> np.ndarray:
        """What the plant really gets at physics time t_ns for the commanded vector `actuators`."""
        if not self.faults:
            return actuators
        out = np.array(actuators, dtype=float)
        before = out if self.last is None else self.last
        for i, fault in self.faults:
            if t_ns < fault.at_ns:
                continue
            if fault.mode == "dead":
                out[i] = 0.0
            else:
                if i not in self.stuck:
                    self.stuck[i] = float(before[i]) if fault.thrust is None else float(fault.thrust)
                out[i] = self.stuck[i]
        self.last = out
        return out

    def active(self, t_ns: int) -> list[str]:
        """Names of the thrusters failed at t_ns, e.g. ['T3:dead']."""
        return [f"{f.thruster}:{f.mode}" for _i, f in self.faults if t_ns >= f.at_ns]


# ------------------------------------------------------------------------------ schema


class ThrusterFaultModel(Section):
    """One entry of faults.thrusters."""

    thruster: Text
    mode: Literal[THRUSTER_MODES]
    at: number(ge=0.0)
    thrust: Number | None = None  # stuck only; within the thruster's limits (checked against the vehicle)
    reported_after: number(ge=0.0) | None = None

    @model_validator(mode="after")
    def _thrust_only_when_stuck(self) -> ThrusterFaultModel:
        if self.thrust is not None and self.mode != "stuck":
            raise FieldError(("thrust",), f"only a stuck thruster takes a thrust (mode is {self.mode!r})")
        return self


class SensorOutageModel(Section):
    """One entry of faults.sensor_outages: no samples during [start, end) s."""

    sensor: Literal[SENSORS]
    start: number(ge=0.0)
    end: number(ge=0.0)

    @model_validator(mode="after")
    def _ordered(self) -> SensorOutageModel:
        if not self.start < self.end:
            raise FieldError(("end",), f"must be > start {self.start:g}, got {self.end:g}")
        return self


class FaultsModel(Section):
    """The scenario's `faults:` section; vehicle-dependent checks are in check_against()."""

    thrusters: list[ThrusterFaultModel] = []
    sensor_outages: list[SensorOutageModel] = []

    @model_validator(mode="after")
    def _one_fault_per_thruster_and_disjoint_windows(self) -> FaultsModel:
        for i, fault in enumerate(self.thrusters):
            if any(f.thruster == fault.thruster for f in self.thrusters[:i]):
                raise FieldError(("thrusters", i, "thruster"),
                                 f"{fault.thruster!r} already has a fault (one per thruster)")
        for i, outage in enumerate(self.sensor_outages):
            for earlier in self.sensor_outages[:i]:
                if earlier.sensor == outage.sensor and outage.start < earlier.end and earlier.start < outage.end:
                    raise FieldError(
                        ("sensor_outages", i, "start"),
                        f"{outage.sensor} window [{outage.start:g}, {outage.end:g}) overlaps "
                        f"[{earlier.start:g}, {earlier.end:g})",
                    )
        return self

    def check_against(self, vehicle: Any, sensors: Mapping[str, Any]) -> None:
        """Thruster names and stuck thrusts against the vehicle, outages against the merged sensor suite.

        vehicle: VehicleParams (with .thrusters) or a fin-and-propeller vehicle (no thrusters: thruster faults
        are refused). Raises FieldError with the location below `faults`.
        """
        thrusters = {t.name: t for t in getattr(vehicle, "thrusters", ()) or ()}
        for i, fault in enumerate(self.thrusters):
            if not thrusters:
                raise FieldError(("thrusters", i, "thruster"), f"vehicle {getattr(vehicle, 'name', '?')!r} has no "
                                 "thrusters (fin and propeller faults are not supported)")
            if fault.thruster not in thrusters:
                raise FieldError(("thrusters", i, "thruster"),
                                 f"unknown thruster {fault.thruster!r}, the vehicle has {list(thrusters)}")
            spec = thrusters[fault.thruster]
            if fault.thrust is not None and not spec.min_thrust <= fault.thrust <= spec.max_thrust:
                raise FieldError(("thrusters", i, "thrust"), f"must be within the thruster's limits "
                                 f"[{spec.min_thrust:g}, {spec.max_thrust:g}] N, got {fault.thrust:g}")
        for i, outage in enumerate(self.sensor_outages):
            if sensors.get(outage.sensor) is None:
                raise FieldError(("sensor_outages", i, "sensor"),
                                 f"{outage.sensor!r} is not in the vehicle's sensor suite {sorted(sensors)}")

    def build(self) -> FaultSchedule:
        return FaultSchedule(
            tuple(ThrusterFault(f.thruster, f.mode, f.at, f.thrust, f.reported_after) for f in self.thrusters),
            tuple(SensorOutage(o.sensor, o.start, o.end) for o in self.sensor_outages),
        )


def parse_faults(data: Any, vehicle: Any, sensors: Mapping[str, Any], source: str = "<faults>") -> FaultSchedule:
    """A `faults:` mapping against the vehicle and the merged sensor suite; any defect raises
    ConfigError(source, 'faults.<field>', ...)."""
    return validate(_FaultsSection, {"faults": data}, source, {"vehicle": vehicle, "sensors": sensors}).faults.build()


class _FaultsSection(Section):
    faults: FaultsModel

    @model_validator(mode="after")
    def _against_the_vehicle(self, info: ValidationInfo) -> _FaultsSection:
        try:
            self.faults.check_against(info.context["vehicle"], info.context["sensors"])
        except FieldError as exc:
            raise FieldError(("faults", *exc.loc), exc.problem) from None
        return self

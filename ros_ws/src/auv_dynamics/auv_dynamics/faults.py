"""Fault injection: the scenario's `faults:` section and the plant-side schedule it defines.

    faults:
      thrusters:
        - {thruster: T3, mode: dead, at: 30.0, reported_after: 0.5}
        - {thruster: T5, mode: stuck, at: 60.0, thrust: 10.0}
      sensor_outages:
        - {sensor: dvl, start: 40.0, end: 100.0}

Thruster faults (Fossen thruster vehicles only; fins and propeller of a torpedo vehicle cannot
fail here): from `at` (s of sim time) a `dead` thruster delivers 0 N and a `stuck` one its
`thrust` (N, within the thruster's limits) or, without `thrust`, the value it was delivering up
to `at` (the last physics step before it; at t = 0 the first command) — whatever it is
commanded. `reported_after` (s, >= 0) is when the autopilot's thruster node is told
(at + reported_after); without it the autopilot is never told.

Sensor outages: during [start, end) the sensor (imu, dvl, pressure, usbl, gps; one configured on
the vehicle after the scenario's overrides) publishes nothing: a sample measured or due for
delivery in the window is dropped. Its noise is still drawn, so outside the window the samples
are bit-identical to a run without the outage. Windows of one sensor must not overlap.

All times are compared in integer nanoseconds (round(t·1e9)), like the simulator's clock, so a
fault lands on the same physics step on every machine. Pure module: no rclpy.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_common.config import ConfigError, Fields, reject_unknown
from auv_common.stamps import NS_PER_S

THRUSTER_MODES = ("dead", "stuck")
SENSORS = ("imu", "dvl", "pressure", "usbl", "gps")
_FAULTS_KEYS = {"thrusters", "sensor_outages"}
_THRUSTER_KEYS = {"thruster", "mode", "at", "thrust", "reported_after"}
_OUTAGE_KEYS = {"sensor", "start", "end"}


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


# ------------------------------------------------------------------------------ parsing


def parse_faults(fields: Fields, vehicle: Any, sensors: Mapping[str, Any]) -> FaultSchedule:
    """The `faults:` section against the vehicle (thruster names, limits) and the merged sensor suite.

    vehicle: VehicleParams (with .thrusters) or a torpedo vehicle (no thrusters: thruster faults
    are refused). Any defect raises ConfigError naming the file and the dotted field.
    """
    reject_unknown(fields, _FAULTS_KEYS)
    thrusters = {t.name: t for t in getattr(vehicle, "thrusters", ()) or ()}
    faults: list[ThrusterFault] = []
    for item in _entries(fields, "thrusters"):
        if not thrusters:
            raise item.error("thruster", f"vehicle {getattr(vehicle, 'name', '?')!r} has no thrusters "
                                         "(fin and propeller faults are not supported)")
        faults.append(_thruster_fault(item, thrusters))
        if any(f.thruster == faults[-1].thruster for f in faults[:-1]):
            raise item.error("thruster", f"{faults[-1].thruster!r} already has a fault (one per thruster)")
    outages = [_outage(item, sensors) for item in _entries(fields, "sensor_outages")]
    _check_overlaps(fields, outages)
    return FaultSchedule(tuple(faults), tuple(outages))


def _entries(fields: Fields, key: str) -> Iterable[Fields]:
    items = fields.items(key, [])
    return [Fields(item, fields.source, f"{fields.name(key)}[{i}]") for i, item in enumerate(items)]


def _thruster_fault(item: Fields, thrusters: Mapping[str, Any]) -> ThrusterFault:
    reject_unknown(item, _THRUSTER_KEYS)
    name = item.text("thruster")
    if name not in thrusters:
        raise item.error("thruster", f"unknown thruster {name!r}, the vehicle has {list(thrusters)}")
    mode = item.text("mode", choices=THRUSTER_MODES)
    at = item.number("at", minimum=0.0)
    thrust = None
    if item.has("thrust"):
        if mode != "stuck":
            raise item.error("thrust", f"only a stuck thruster takes a thrust (mode is {mode!r})")
        spec = thrusters[name]
        thrust = item.number("thrust", minimum=spec.min_thrust, maximum=spec.max_thrust)
    reported = item.number("reported_after", minimum=0.0) if item.has("reported_after") else None
    if reported is not None and not math.isfinite(at + reported):
        raise item.error("reported_after", "at + reported_after must be finite")
    return ThrusterFault(name, mode, at, thrust, reported)


def _outage(item: Fields, sensors: Mapping[str, Any]) -> SensorOutage:
    reject_unknown(item, _OUTAGE_KEYS)
    sensor = item.text("sensor", choices=SENSORS)
    if sensor not in sensors or sensors[sensor] is None:
        raise item.error("sensor", f"{sensor!r} is not in the vehicle's sensor suite {sorted(sensors)}")
    start = item.number("start", minimum=0.0)
    end = item.number("end", minimum=0.0)
    if not start < end:
        raise item.error("end", f"must be > start {start:g}, got {end:g}")
    return SensorOutage(sensor, start, end)


def _check_overlaps(fields: Fields, outages: list[SensorOutage]) -> None:
    for i, outage in enumerate(outages):
        for earlier in outages[:i]:
            if earlier.sensor == outage.sensor and outage.start < earlier.end and earlier.start < outage.end:
                raise ConfigError(
                    fields.source, f"{fields.name('sensor_outages')}[{i}].start",
                    f"{outage.sensor} window [{outage.start:g}, {outage.end:g}) overlaps "
                    f"[{earlier.start:g}, {earlier.end:g})",
                )


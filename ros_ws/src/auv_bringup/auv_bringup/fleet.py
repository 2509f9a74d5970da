"""Fleet files: several vehicles in one graph (pure data, read strictly; no rclpy).

A fleet file lists the vehicles that fly at once, each in its own ROS namespace:

    name: ibubble_jhurov                  # optional
    description: ...                      # optional
    vehicles:
      - namespace: auv1                   # a valid ROS namespace, unique in the file
        scenario: default                 # a scenario (name or path) ...
      - namespace: auv2
        vehicle: jhurov                   # ... or a vehicle and a mission (names or paths)
        mission: jhurov_square
        initial_pose: [-20.0, 0.0, 0.0, 1.5707963267948966]   # optional: map ENU x, y (m), depth (m), yaw ENU

With a scenario, `vehicle` / `mission` override the scenario's (as --vehicle / --mission do).
Relative paths are taken against the fleet file's folder. Unknown keys, duplicate namespaces,
invalid ROS names and missing fields raise ConfigError naming the file and the field.
The simulator derives each vehicle's noise seed from (seed, namespace) with `vehicle_seed`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pydantic import model_validator

from auv_common import topics
from auv_common.config import ConfigError, file_reference, named_file, packaged_config_dir, read_mapping
from auv_common.limits import Coordinate, depth_problem
from auv_common.schema import FieldError, Section, Text, validate, vector
from auv_common.seeds import vehicle_seed

FLEET_DIR = packaged_config_dir(__file__, "auv_bringup", "fleets")
MAX_VEHICLES = 16


@dataclass(frozen=True)
class FleetEntry:
    """One vehicle of a fleet: its namespace and what it flies (names or absolute paths)."""

    namespace: str
    scenario: str | None = None
    vehicle: str | None = None
    mission: str | None = None
    initial_pose: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Fleet:
    name: str
    source: str
    vehicles: tuple[FleetEntry, ...]

    @property
    def namespaces(self) -> tuple[str, ...]:
        return tuple(v.namespace for v in self.vehicles)


class FleetEntryModel(Section):
    """One entry of `vehicles`: a namespace and a scenario, or a vehicle and a mission."""

    namespace: Text
    scenario: Text | None = None
    vehicle: Text | None = None
    mission: Text | None = None
    initial_pose: vector(Coordinate, length=4) | None = None  # x, y, depth, yaw (map ENU)

    @model_validator(mode="after")
    def _what_it_flies(self) -> FleetEntryModel:
        try:
            topics.check_namespace(self.namespace)
        except ValueError as exc:
            raise FieldError(("namespace",), str(exc)) from None
        if self.initial_pose is not None and depth_problem(self.initial_pose[2]):
            raise FieldError(("initial_pose",), depth_problem(self.initial_pose[2]))
        if self.scenario is None:
            for key in ("vehicle", "mission"):
                if getattr(self, key) is None:
                    raise FieldError((key,), "is missing (give a scenario, or a vehicle and a mission)")
        return self


class FleetModel(Section):
    """The fleet file (config/fleets/<name>.yaml): several vehicles in one graph."""

    name: Text | None = None
    description: str | None = None
    vehicles: list[FleetEntryModel]

    @model_validator(mode="after")
    def _unique_namespaces(self) -> FleetModel:
        if not 1 <= len(self.vehicles) <= MAX_VEHICLES:
            raise FieldError(("vehicles",), f"must list 1 to {MAX_VEHICLES} vehicles, got {len(self.vehicles)}")
        seen: dict[str, int] = {}
        for i, entry in enumerate(self.vehicles):
            namespace = topics.check_namespace(entry.namespace)
            if namespace in seen:
                raise FieldError(("vehicles", i, "namespace"),
                                 f"'{namespace}' is already used by vehicles[{seen[namespace]}]")
            seen[namespace] = i
        return self


def fleet_file(name_or_path: str | Path) -> Path:
    """An existing path as is, or the packaged config/fleets/<name>.yaml of a bare name."""
    return named_file(name_or_path, FLEET_DIR, "fleet")


def load_fleet(name_or_path: str | Path) -> Fleet:
    """Read and validate a fleet file; any defect raises ConfigError naming the file and the field."""
    data, source = read_mapping(fleet_file(name_or_path))
    model = validate(FleetModel, data, source)
    base = Path(source).resolve().parent
    entries = tuple(
        FleetEntry(topics.check_namespace(e.namespace),
                   *(file_reference(v, base) for v in (e.scenario, e.vehicle, e.mission)),
                   None if e.initial_pose is None else tuple(float(x) for x in e.initial_pose))
        for e in model.vehicles
    )
    return Fleet(name=model.name or Path(source).stem, source=source, vehicles=entries)


__all__ = ["ConfigError", "Fleet", "FleetEntry", "fleet_file", "load_fleet", "vehicle_seed"]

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

import hashlib
from dataclasses import dataclass
from pathlib import Path

from auv_common import topics
from auv_common.config import ConfigError, Fields, load_yaml, named_file, packaged_config_dir, reject_unknown

FLEET_DIR = packaged_config_dir(__file__, "auv_dynamics", "fleets")
_TOP_KEYS = {"name", "description", "vehicles"}
_ENTRY_KEYS = {"namespace", "scenario", "vehicle", "mission", "initial_pose"}
MAX_VEHICLES = 16
SEED_MODULUS = 2**32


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


def fleet_file(name_or_path: str | Path) -> Path:
    """An existing path as is, or the packaged config/fleets/<name>.yaml of a bare name."""
    return named_file(name_or_path, FLEET_DIR, "fleet")


def _reference(entry: Fields, key: str, base: Path) -> str | None:
    """A packaged name as is, a path made absolute against the fleet file's folder."""
    if not entry.has(key):
        return None
    text = entry.text(key)
    if "/" in text or text.endswith((".yaml", ".yml")):
        path = Path(text).expanduser()
        return str(path if path.is_absolute() else base / path)
    return text


def load_fleet(name_or_path: str | Path) -> Fleet:
    """Read and validate a fleet file; any defect raises ConfigError naming the file and the field."""
    root, source = load_yaml(fleet_file(name_or_path))
    reject_unknown(root, _TOP_KEYS)
    base = Path(source).resolve().parent
    name = root.text("name", Path(source).stem)
    if root.has("description"):
        root.text("description")
    items = root.items("vehicles")
    if not 1 <= len(items) <= MAX_VEHICLES:
        raise root.error("vehicles", f"must list 1 to {MAX_VEHICLES} vehicles, got {len(items)}")
    entries: list[FleetEntry] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(items):
        entry = Fields(item, source, f"vehicles[{i}]")
        reject_unknown(entry, _ENTRY_KEYS)
        raw_ns = entry.text("namespace")
        try:
            namespace = topics.check_namespace(raw_ns)
        except ValueError as exc:
            raise entry.error("namespace", str(exc)) from None
        if namespace in seen:
            raise entry.error("namespace", f"'{namespace}' is already used by vehicles[{seen[namespace]}]")
        seen[namespace] = i
        scenario, vehicle, mission = (_reference(entry, k, base) for k in ("scenario", "vehicle", "mission"))
        if scenario is None:
            for key, value in (("vehicle", vehicle), ("mission", mission)):
                if value is None:
                    raise entry.error(key, "is missing (give a scenario, or a vehicle and a mission)")
        pose = None
        if entry.has("initial_pose"):
            v = entry.vector("initial_pose", 4)
            if not 0.0 <= v[2] <= 11_000.0:
                raise entry.error("initial_pose", f"depth must be in [0, 11000] m, got {v[2]:g}")
            pose = tuple(float(x) for x in v)
        entries.append(FleetEntry(namespace, scenario, vehicle, mission, pose))
    return Fleet(name=name, source=source, vehicles=tuple(entries))


def vehicle_seed(seed: int, namespace: str) -> int:
    """The noise seed of one vehicle of a fleet, derived deterministically from (seed, namespace).

    Distinct namespaces get independent streams; the same (seed, namespace) always the same seed.
    """
    digest = hashlib.sha256(f"{int(seed)}/{topics.check_namespace(namespace)}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % SEED_MODULUS


__all__ = ["ConfigError", "Fleet", "FleetEntry", "fleet_file", "load_fleet", "vehicle_seed"]

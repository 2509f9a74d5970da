"""Where a sensor sits on the vehicle: lever arm and mounting rotation, from the vehicle file.

Shared by the simulator's sensor models (which measure at the sensor) and the estimator (which
must undo the same geometry), so both read the one description. Fields of a sensor section:

    lever_arm: [x, y, z]        m, FRD body axes, from the body origin to the sensor (default 0)
    mounting_rpy: [r, p, y]     deg, ZYX rotation sensor frame -> body FRD (default 0)

A DVL reports the velocity of its own head in its own axes: C^T (nu1 + omega x r); a USBL fixes the
transponder, at p + R r in NED. Other sensors ignore these fields.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from auv_common.rotations import rotation_matrix_from_euler

GEOMETRY_FIELDS = ("lever_arm", "mounting_rpy")
MAX_LEVER_ARM = 100.0  # m: a lever arm longer than this is a unit error


@dataclass(frozen=True)
class SensorGeometry:
    """lever_arm (m, FRD) and rotation (3 x 3, sensor axes -> body FRD)."""

    lever_arm: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    @property
    def is_identity(self) -> bool:
        return not self.lever_arm.any() and bool((self.rotation == np.eye(3)).all())


def _triple(section: Mapping, key: str, limit: float, where: str) -> np.ndarray:
    value = section.get(key, [0.0, 0.0, 0.0])
    try:
        v = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{where}.{key}: must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.isfinite(v).all() or np.abs(v).max() > limit:
        raise ValueError(f"{where}.{key}: must be 3 finite numbers within ±{limit:g}, got {value!r}")
    return v


def sensor_geometry(sensors: Mapping | None, name: str) -> SensorGeometry:
    """Geometry of sensor `name` in a vehicle's `sensors:` mapping (identity if absent); ValueError names the field."""
    section = sensors.get(name) if isinstance(sensors, Mapping) else None
    if not isinstance(section, Mapping):
        return SensorGeometry()
    where = f"sensors.{name}"
    arm = _triple(section, "lever_arm", MAX_LEVER_ARM, where)
    rpy = _triple(section, "mounting_rpy", 360.0, where)
    rotation = rotation_matrix_from_euler(*(math.radians(a) for a in rpy)) if rpy.any() else np.eye(3)
    return SensorGeometry(lever_arm=arm, rotation=rotation)

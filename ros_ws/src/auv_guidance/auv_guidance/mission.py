"""Mission files: a strict reader from the public `map`-frame YAML to NED way-points.

The file speaks ROS (REP-103 `map`, ENU: x = east, y = north) so that a mission can be drawn
over RViz; the cores fly NED, so the conversion happens here, once. A malformed mission must stop
start-up with the file and the field named (`waypoints[2].depth: must be >= 0`), never surface
as a dive to a negative depth or a NaN heading half-way through a run.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from auv_common.config import named_file, packaged_config_dir, read_mapping
from auv_common.schema import FieldError, Number, Section, Text, magnitude, number, validate

MISSIONS_DIR = packaged_config_dir(__file__, "auv_guidance", "missions")
FRAMES = ("map",)
# acceptance: capture circle + passing; predicted_cross_track: los.py's kinematic rule (any vehicle);
# target_distance and leading_track: Chism's rules (chism_switching.py), the second for SDV laws only.
SWITCHING_MODES = ("acceptance", "predicted_cross_track", "target_distance", "leading_track")
END_ACTIONS = ("hold",)
MAX_SPEED = 2.0  # m/s: well above any hovering AUV's cruise; a larger value is a typo, not a plan
DUPLICATE_TOLERANCE = 1e-6  # m
MAX_EXTENT = 1e6  # m: way-point x, y from the map origin
MAX_DEPTH = 11_000.0  # m: the deepest ocean
MAX_DISTANCE = 1e3  # m: acceptance radius, depth acceptance, lookahead, slow-down distance
MAX_TIME = 1e3  # s: leading-track monitor time
MAX_WAYPOINTS = 10_000

@dataclass(frozen=True)
class Waypoint:
    """A way-point in NED (north, east in m; depth positive down in m) and the speed to it (m/s)."""

    north: float
    east: float
    depth: float
    speed: float

    @property
    def position_ned(self) -> np.ndarray:
        return np.array([self.north, self.east, self.depth])


@dataclass(frozen=True)
class Mission:
    """A validated mission.

    acceptance_radius: horizontal capture radius (m). depth_acceptance: vertical tolerance (m) for
    arrival at the final way-point and at vertical (station) legs. lookahead: LOS Δ (m).
    switching: "acceptance" (capture circle + passing), "predicted_cross_track" (adds los.py's
    predicted next-leg cross-track rule), "target_distance" (Chism's DAWAY <= target_distance) or
    "leading_track" (Chism's monitored next-leg rudder, for vehicles flown by an sdv_* law).
    slow_down_distance: surge ramps down within this horizontal distance of the final way-point.
    monitor_rate_time: T_r (s) of the predicted-cross-track rule (see los.py).
    target_distance: d (m) of the target_distance mode (required there).
    monitor_law, monitor_params: the leading_track monitor's law (an sdv_* name) and its parameters,
    which must be the controller's (chism_switching.py).
    """

    name: str
    waypoints: tuple[Waypoint, ...]
    acceptance_radius: float
    lookahead: float
    switching: str = "acceptance"
    end_action: str = "hold"
    depth_acceptance: float = 0.5
    slow_down_distance: float = 2.0
    monitor_rate_time: float = 1.0
    target_distance: float | None = None
    monitor_law: str = "sdv_dec"
    monitor_params: Mapping[str, float] = field(default_factory=dict)


def mission_file(name_or_path: str | Path) -> Path:
    """Path of a mission: a bare name resolves to the package's config/missions/<name>.yaml."""
    return named_file(name_or_path, MISSIONS_DIR, "mission")


class WaypointModel(Section):
    """One way-point in map ENU: x east, y north (m), depth positive down (m), speed to it (m/s)."""

    x: magnitude(MAX_EXTENT)
    y: magnitude(MAX_EXTENT)
    depth: number(ge=0.0, le=MAX_DEPTH)  # negative = above the surface
    speed: number(gt=0.0, le=MAX_SPEED)


class MissionModel(Section):
    """The mission file (config/missions/<name>.yaml); see Mission for the meaning of each field."""

    name: Text | None = None
    frame: Literal[FRAMES] = "map"
    acceptance_radius: number(gt=0.0, le=MAX_DISTANCE)
    lookahead: number(gt=0.0, le=MAX_DISTANCE)
    switching: Literal[SWITCHING_MODES] = "acceptance"
    end_action: Literal[END_ACTIONS] = "hold"
    depth_acceptance: number(gt=0.0, le=MAX_DISTANCE) = 0.5
    slow_down_distance: number(ge=0.0, le=MAX_DISTANCE) = 2.0
    monitor_rate_time: number(ge=0.0, le=MAX_TIME) = 1.0
    target_distance: number(gt=0.0, le=MAX_DISTANCE) | None = None
    monitor_law: Text = "sdv_dec"
    monitor_params: dict[str, Number] = Field(default_factory=dict)
    waypoints: Annotated[list[WaypointModel], Field(min_length=1, max_length=MAX_WAYPOINTS)]

    @model_validator(mode="after")
    def _no_repeated_waypoint(self) -> MissionModel:
        for i, (a, b) in enumerate(itertools.pairwise(self.waypoints), start=1):
            if all(math.isclose(u, v, rel_tol=0.0, abs_tol=DUPLICATE_TOLERANCE)
                   for u, v in ((a.x, b.x), (a.y, b.y), (a.depth, b.depth))):
                raise FieldError(("waypoints", i), f"duplicates waypoints[{i - 1}] (same x, y, depth)")
        return self

    @model_validator(mode="after")
    def _mode_parameters(self) -> MissionModel:
        if self.switching == "target_distance" and self.target_distance is None:
            raise FieldError(("target_distance",), "is required by switching 'target_distance' (Chism's DAWAY <= d, m)")
        return self

    def build(self, stem: str) -> Mission:
        """The NED Mission of the cores (ENU x = east, y = north -> NED north = y, east = x)."""
        return Mission(
            name=self.name or stem,
            waypoints=tuple(Waypoint(north=w.y, east=w.x, depth=w.depth, speed=w.speed) for w in self.waypoints),
            **self.model_dump(exclude={"name", "frame", "waypoints"}),
        )


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file; every problem raises ConfigError naming file and field.

    Ranges: x, y within +-1e6 m; depth 0..11000 m; speed (0, 2] m/s; acceptance radius, depth
    acceptance and lookahead (0, 1e3] m; slow-down distance [0, 1e3] m; monitor time [0, 1e3] s;
    1..10000 way-points.
    """
    data, source = read_mapping(path)
    return validate(MissionModel, data, source).build(Path(source).stem)

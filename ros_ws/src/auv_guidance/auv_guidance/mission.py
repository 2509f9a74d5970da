"""Mission files: a strict reader from the public `map`-frame YAML to NED way-points.

The file speaks ROS (REP-103 `map`, ENU: x = east, y = north) so that a mission can be drawn
over RViz; the cores fly NED, so the conversion happens here, once. A malformed mission must stop
start-up with the file and the field named (`waypoints[2].depth: must be >= 0`), never surface
as a dive to a negative depth or a NaN heading half-way through a run.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from auv_common.config import named_file, packaged_config_dir, read_mapping
from auv_common.frames import yaw_enu_to_ned
from auv_common.limits import MAX_DEPTH, Coordinate, Depth
from auv_common.schema import FieldError, Number, Section, Text, magnitude, number, validate
from auv_guidance.heading_laws import HEADING_LAWS, VERTICAL_MODES, GuidanceConfig
from auv_guidance.supervision import ACTIONS, LEVELS, MonitorConfig, SupervisionConfig
from auv_guidance.switching import SWITCHING_RULES

MISSIONS_DIR = packaged_config_dir(__file__, "auv_guidance", "missions")
FRAMES = ("map",)
# acceptance, capture_line, slip_radius: switching_rule.py; predicted_cross_track: the kinematic rule (any
# vehicle, predicted_cross_track.py); target_distance and leading_track: Chism's rules (leading_track.py), the
# second for SDV laws only. Every name registered in switching.py when this module is imported.
SWITCHING_MODES = tuple(SWITCHING_RULES)  # auv_guidance/switching.py
END_ACTIONS = ("hold",)
MAX_SPEED = 2.0  # m/s: well above any hovering AUV's cruise; a larger value is a typo, not a plan
DUPLICATE_TOLERANCE = 1e-6  # m
MAX_DISTANCE = 1e3  # m: acceptance radius, depth acceptance, lookahead, slow-down distance
MAX_TIME = 1e3  # s: leading-track monitor time
MAX_WAYPOINTS = 10_000


@dataclass(frozen=True)
class Waypoint:
    """A way-point in NED (north, east in m; depth positive down in m) and the speed to it (m/s).

    station: the leg to it is a station step (the reference is the way-point itself from the leg's
    start, no glide or homing), as a station-keeping set-point is given. yaw: the NED heading (rad)
    held on that station and at the final hold; None keeps the tracker's own choice.
    """

    north: float
    east: float
    depth: float
    speed: float
    station: bool = False
    yaw: float | None = None

    @property
    def position_ned(self) -> np.ndarray:
        return np.array([self.north, self.east, self.depth])


@dataclass(frozen=True)
class Mission:
    """A validated mission.

    acceptance_radius: horizontal capture radius (m). depth_acceptance: vertical tolerance (m) for
    arrival at the final way-point and at vertical (station) legs. lookahead: LOS Δ (m).
    switching: "acceptance" (capture circle + passing), "predicted_cross_track" (adds the predicted
    next-leg cross-track rule, predicted_cross_track.py), "target_distance" (Chism's DAWAY <=
    target_distance) or "leading_track" (Chism's monitored next-leg rudder, for vehicles flown by an sdv_* law).
    slow_down_distance: surge ramps down within this horizontal distance of the final way-point.
    monitor_rate_time: T_r (s) of the predicted-cross-track rule (predicted_cross_track.py).
    target_distance: d (m) of the target_distance mode (required there).
    monitor_law, monitor_params: the leading_track monitor's law (an sdv_* name) and its parameters,
    which must be the controller's (leading_track.py).
    slip_radius: MOOS-IvP slip radius (m) of switching "slip_radius" (switching.py).
    guidance: heading law, lookahead scaling and vertical mode (heading_laws.py).
    supervision: monitors and their actions (supervision.py).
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
    slip_radius: float = 0.0
    guidance: GuidanceConfig = GuidanceConfig()
    supervision: SupervisionConfig = SupervisionConfig()


def mission_file(name_or_path: str | Path) -> Path:
    """Path of a mission: a bare name resolves to the package's config/missions/<name>.yaml."""
    return named_file(name_or_path, MISSIONS_DIR, "mission")


class WaypointModel(Section):
    """One way-point in map ENU: x east, y north (m), depth positive down (m), speed to it (m/s).

    station: true flies the leg to it as a step to a held set-point (station keeping, Song & Arshad
    2016); yaw (rad, map ENU, REP-103) is the heading held there, given only with station.
    """

    x: Coordinate
    y: Coordinate
    depth: Depth  # negative = above the surface
    speed: number(gt=0.0, le=MAX_SPEED)
    station: bool = False
    yaw: magnitude(2.0 * math.pi) | None = None

    @model_validator(mode="after")
    def _yaw_needs_station(self) -> WaypointModel:
        if self.yaw is not None and not self.station:
            raise FieldError(("yaw",), "is held only at a station way-point: give station: true with it")
        return self

    def build(self) -> Waypoint:
        """The NED way-point (ENU x = east, y = north, yaw from east counter-clockwise -> NED)."""
        yaw = None if self.yaw is None else yaw_enu_to_ned(self.yaw)
        return Waypoint(north=self.y, east=self.x, depth=self.depth, speed=self.speed, station=self.station, yaw=yaw)


class GuidanceModel(Section):
    """`guidance:` heading law (los | ilos | alos), lookahead scaling, vertical mode (glide | pitch).

    Angles in degrees. Defaults: plain LOS with the fixed `lookahead`, depth glide.
    """

    law: Literal[HEADING_LAWS] = "los"
    lookahead_time: number(ge=0.0, le=MAX_TIME) = 0.0  # s: Δ = clamp(T·U, lookahead, lookahead_max)
    lookahead_max: number(gt=0.0, le=MAX_DISTANCE) = MAX_DISTANCE
    integral_gain: number(ge=0.0, le=10.0) = 0.1  # ILOS κ
    adaptation_gain: number(ge=0.0, le=10.0) = 0.01  # ALOS γ, rad/s per m
    max_compensation_deg: number(gt=0.0, lt=90.0) = 45.0  # anti-windup projection bound
    corridor: number(gt=0.0, le=MAX_DISTANCE) = 5.0  # m: integrators freeze beyond it
    vertical: Literal[VERTICAL_MODES] = "glide"
    vertical_lookahead: number(gt=0.0, le=MAX_DISTANCE) = 5.0  # m, Δ_v of the pitch reference
    max_pitch_deg: number(gt=0.0, lt=90.0) = 30.0

    def build(self) -> GuidanceConfig:
        return GuidanceConfig(
            law=self.law, lookahead_time=self.lookahead_time, lookahead_max=self.lookahead_max,
            integral_gain=self.integral_gain, adaptation_gain=self.adaptation_gain,
            max_compensation=math.radians(self.max_compensation_deg), corridor=self.corridor,
            vertical=self.vertical, vertical_lookahead=self.vertical_lookahead,
            max_pitch=math.radians(self.max_pitch_deg),
        )


class MonitorModel(Section):
    """Common to every monitor: persistence time (s), action on a trip and its level."""

    time: number(ge=0.0, le=MAX_TIME) = 0.0
    action: Literal[ACTIONS] = "warn"
    level: Literal[LEVELS] = "WARN"

    def build(self) -> MonitorConfig:
        return MonitorConfig(**self.model_dump())


class CrossTrackMonitorModel(MonitorModel):
    limit: number(gt=0.0, le=MAX_DISTANCE)


class ProgressMonitorModel(MonitorModel):
    time: number(gt=0.0, le=MAX_TIME)
    min_progress: number(gt=0.0, le=MAX_DISTANCE)


class DepthMonitorModel(MonitorModel):
    min_depth: Depth | None = None
    max_depth: number(gt=0.0, le=MAX_DEPTH) | None = None

    @model_validator(mode="after")
    def _bounds(self) -> DepthMonitorModel:
        if self.min_depth is None and self.max_depth is None:
            raise FieldError(("max_depth",), "is missing (give min_depth, max_depth or both)")
        if self.min_depth is not None and self.max_depth is not None and not self.min_depth < self.max_depth:
            raise FieldError(("max_depth",), f"must be > min_depth {self.min_depth:g}, got {self.max_depth:g}")
        return self


class EstimatorMonitorModel(MonitorModel):
    max_position_std: number(gt=0.0, le=MAX_DISTANCE) | None = None
    sensor_timeout: number(gt=0.0, le=MAX_TIME) | None = None
    sensors: list[Text] = []

    @model_validator(mode="after")
    def _something(self) -> EstimatorMonitorModel:
        if self.max_position_std is None and self.sensor_timeout is None:
            raise FieldError(("max_position_std",), "is missing (give max_position_std, sensor_timeout or both)")
        if self.sensor_timeout is not None and not self.sensors:
            raise FieldError(("sensors",), "must name at least one sensor when sensor_timeout is set")
        return self

    def build(self) -> MonitorConfig:
        return MonitorConfig(**{**self.model_dump(), "sensors": tuple(self.sensors)})


class SupervisionModel(Section):
    """`supervision:` the monitors (each optional) and the ascent of the "surface" action."""

    surface_rate: number(gt=0.0, le=5.0) = 0.2  # m/s
    surface_depth: Depth = 0.3  # m
    cross_track: CrossTrackMonitorModel | None = None
    progress: ProgressMonitorModel | None = None
    depth: DepthMonitorModel | None = None
    estimator: EstimatorMonitorModel | None = None
    saturation: MonitorModel | None = None

    def build(self) -> SupervisionConfig:
        names = ("cross_track", "progress", "depth", "estimator", "saturation")
        monitors = {n: getattr(self, n).build() for n in names if getattr(self, n) is not None}
        return SupervisionConfig(monitors=monitors, surface_rate=self.surface_rate, surface_depth=self.surface_depth)


class MissionModel(Section):
    """The mission file (config/missions/<name>.yaml); see Mission for the meaning of each field."""

    name: Text | None = None
    description: str | None = None  # one line for `auv list missions`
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
    slip_radius: number(ge=0.0, le=MAX_DISTANCE) = 0.0
    guidance: GuidanceModel = GuidanceModel()
    supervision: SupervisionModel = SupervisionModel()
    waypoints: Annotated[list[WaypointModel], Field(min_length=1, max_length=MAX_WAYPOINTS)]

    @model_validator(mode="after")
    def _no_repeated_waypoint(self) -> MissionModel:
        for i, (a, b) in enumerate(itertools.pairwise(self.waypoints), start=1):
            if all(math.isclose(u, v, rel_tol=0.0, abs_tol=DUPLICATE_TOLERANCE)
                   for u, v in ((a.x, b.x), (a.y, b.y), (a.depth, b.depth))):
                raise FieldError(("waypoints", i), f"duplicates waypoints[{i - 1}] (same x, y, depth)")
        if self.switching == "slip_radius" and not self.slip_radius > self.acceptance_radius:
            raise FieldError(("slip_radius",), f"must be > acceptance_radius {self.acceptance_radius:g} m with "
                             f"switching slip_radius, got {self.slip_radius:g}")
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
            waypoints=tuple(w.build() for w in self.waypoints),
            guidance=self.guidance.build(),
            supervision=self.supervision.build(),
            **self.model_dump(exclude={"name", "description", "frame", "waypoints", "guidance", "supervision"}),
        )


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file; every problem raises ConfigError naming file and field.

    Ranges: x, y within +-1e6 m; depth 0..11000 m; speed (0, 2] m/s; acceptance radius, depth
    acceptance and lookahead (0, 1e3] m; slow-down distance [0, 1e3] m; monitor time [0, 1e3] s;
    1..10000 way-points.
    """
    data, source = read_mapping(path)
    return validate(MissionModel, data, source).build(Path(source).stem)


def replacement_mission(base: Mission, points_enu: list[tuple[float, float, float]], speed: float,
                        source: str = "mission/replace", frame: str = "map") -> Mission:
    """The mission a nav_msgs/Path replacement asks for, validated like a file (ConfigError naming the field).

    points_enu: the poses' positions in map ENU (x east, y north, z up: depth = −z), speed (m/s) for
    every way-point; everything else (radii, switching, guidance, supervision) stays the base mission's.
    """
    data = {
        "frame": frame or "map",
        "acceptance_radius": base.acceptance_radius,
        "lookahead": base.lookahead,
        "waypoints": [{"x": float(x), "y": float(y), "depth": -float(z) if z != 0.0 else 0.0, "speed": float(speed)}
                      for x, y, z in points_enu],
    }
    checked = validate(MissionModel, data, source)
    waypoints = tuple(Waypoint(north=w.y, east=w.x, depth=w.depth, speed=w.speed) for w in checked.waypoints)
    return dataclasses.replace(base, name=f"{base.name} (replaced)", waypoints=waypoints)

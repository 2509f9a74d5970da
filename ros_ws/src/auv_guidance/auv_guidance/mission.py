"""Mission files: a strict reader from the public `map`-frame YAML to NED way-points.

The file speaks ROS (REP-103 `map`, ENU: x = east, y = north) so that a mission can be drawn
over RViz; the cores fly NED, so the conversion happens here, once. A malformed mission must stop
start-up with the file and the field named (`waypoints[2].depth: must be >= 0`), never surface
as a dive to a negative depth or a NaN heading half-way through a run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auv_common.config import ConfigError, Fields, load_yaml, named_file, packaged_config_dir

MISSIONS_DIR = packaged_config_dir(__file__, "auv_guidance", "missions")
FRAMES = ("map",)
SWITCHING_MODES = ("acceptance", "leading_track")
END_ACTIONS = ("hold",)
MAX_SPEED = 2.0  # m/s: well above any hovering AUV's cruise; a larger value is a typo, not a plan
DUPLICATE_TOLERANCE = 1e-6  # m
MAX_EXTENT = 1e6  # m: way-point x, y from the map origin
MAX_DEPTH = 11_000.0  # m: the deepest ocean
MAX_DISTANCE = 1e3  # m: acceptance radius, depth acceptance, lookahead, slow-down distance
MAX_TIME = 1e3  # s: leading-track monitor time
MAX_WAYPOINTS = 10_000

_TOP_KEYS = {
    "name",
    "frame",
    "acceptance_radius",
    "depth_acceptance",
    "lookahead",
    "switching",
    "end_action",
    "slow_down_distance",
    "monitor_rate_time",
    "waypoints",
}
_WAYPOINT_KEYS = ("x", "y", "depth", "speed")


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
    switching: "acceptance" (capture circle + passing) or "leading_track" (adds the monitor).
    slow_down_distance: surge ramps down within this horizontal distance of the final way-point.
    monitor_rate_time: T_r (s) of the leading-track monitor (see los.py).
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


def mission_file(name_or_path: str | Path) -> Path:
    """Path of a mission: a bare name resolves to the package's config/missions/<name>.yaml."""
    return named_file(name_or_path, MISSIONS_DIR, "mission")


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file; every problem raises ConfigError naming file and field.

    Ranges: x, y within +-1e6 m; depth 0..11000 m; speed (0, 2] m/s; acceptance radius, depth
    acceptance and lookahead (0, 1e3] m; slow-down distance [0, 1e3] m; monitor time [0, 1e3] s;
    1..10000 way-points.
    """
    root, source = load_yaml(path)
    for key in root.data:
        if key not in _TOP_KEYS:
            raise root.error(str(key), f"unknown field (known: {sorted(_TOP_KEYS)})")
    root.text("frame", "map", choices=FRAMES)
    name = root.text("name", Path(source).stem)
    waypoints = _waypoints(root, source)
    return Mission(
        name=name,
        waypoints=waypoints,
        acceptance_radius=root.number("acceptance_radius", positive=True, maximum=MAX_DISTANCE),
        lookahead=root.number("lookahead", positive=True, maximum=MAX_DISTANCE),
        switching=root.text("switching", "acceptance", choices=SWITCHING_MODES),
        end_action=root.text("end_action", "hold", choices=END_ACTIONS),
        depth_acceptance=root.number("depth_acceptance", 0.5, positive=True, maximum=MAX_DISTANCE),
        slow_down_distance=root.number("slow_down_distance", 2.0, minimum=0.0, maximum=MAX_DISTANCE),
        monitor_rate_time=root.number("monitor_rate_time", 1.0, minimum=0.0, maximum=MAX_TIME),
    )


def _waypoints(root: Fields, source: str) -> tuple[Waypoint, ...]:
    items = root.items("waypoints")
    if not items:
        raise root.error("waypoints", "needs at least 1 way-point, got 0")
    if len(items) > MAX_WAYPOINTS:
        raise root.error("waypoints", f"at most {MAX_WAYPOINTS} way-points, got {len(items)}")
    result: list[Waypoint] = []
    for i, item in enumerate(items):
        field = f"waypoints[{i}]"
        wp = Fields(item, source, field)
        for key in wp.data:
            if key not in _WAYPOINT_KEYS:
                raise wp.error(str(key), f"unknown field (known: {list(_WAYPOINT_KEYS)})")
        x = wp.number("x", minimum=-MAX_EXTENT, maximum=MAX_EXTENT)
        y = wp.number("y", minimum=-MAX_EXTENT, maximum=MAX_EXTENT)
        depth = wp.number("depth", minimum=0.0, maximum=MAX_DEPTH)  # negative = above the surface
        speed = wp.number("speed", positive=True, maximum=MAX_SPEED)
        waypoint = Waypoint(north=y, east=x, depth=depth, speed=speed)
        if result and _same_place(result[-1], waypoint):
            raise ConfigError(source, field, f"duplicates waypoints[{i - 1}] (same x, y, depth)")
        result.append(waypoint)
    return tuple(result)


def _same_place(a: Waypoint, b: Waypoint) -> bool:
    return all(
        math.isclose(u, v, rel_tol=0.0, abs_tol=DUPLICATE_TOLERANCE)
        for u, v in ((a.north, b.north), (a.east, b.east), (a.depth, b.depth))
    )

"""Mission supervision: monitors with limits from the mission file, each trip with an action, pure.

Monitors (after LSTS DUNE's path-controller monitors and ArduSub's failsafes), each optional:

  * cross_track: |e| > limit for longer than `time` (DUNE: 25 m / 20 s on its AUVs);
  * progress: the distance still to go on the leg (3-D distance on a vertical leg) has not shrunk by
    `min_progress` metres within `time` seconds (DUNE's along-track check, one strike);
  * depth: the estimated depth outside [min_depth, max_depth] for longer than `time`;
  * estimator: the position standard deviation √max(P_NN, P_EE) of the estimate's covariance above
    `max_position_std` for longer than `time`; and `sensor_timeout`: a sensor named in `sensors` whose
    accepted-measurement counter (`<sensor>_accepted` in the estimator's /diagnostics) has not moved
    for longer than sensor_timeout seconds;
  * saturation: at least one thruster saturated continuously for longer than `time`.

A monitor trips when its condition has held for its time; it then re-arms only after the condition
clears, so one excursion is one trip. Every trip carries its configured action ("warn", "hold":
hold station, "surface": abort with a controlled ascent, "skip": go to the next way-point) and
level ("WARN" or "ERROR"; an ERROR trip makes the run fail). Monitors only watch while the mission
flies legs (not while paused, holding, surfacing or completed). Deterministic: time is the step
stamp; no wall clock.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

ACTIONS = ("warn", "hold", "surface", "skip")
LEVELS = ("WARN", "ERROR")
MONITORS = ("cross_track", "progress", "depth", "estimator", "saturation")


@dataclass(frozen=True)
class MonitorConfig:
    """One monitor's limits (those that do not apply stay None), persistence time, action and level."""

    time: float = 0.0
    action: str = "warn"
    level: str = "WARN"
    limit: float | None = None  # cross_track (m)
    min_progress: float | None = None  # progress (m)
    min_depth: float | None = None  # depth (m)
    max_depth: float | None = None
    max_position_std: float | None = None  # estimator (m)
    sensor_timeout: float | None = None  # estimator (s)
    sensors: tuple[str, ...] = ()


@dataclass(frozen=True)
class SupervisionConfig:
    """The mission's `supervision` section: the monitors it configures and the ascent rate of "surface"."""

    monitors: Mapping[str, MonitorConfig] = field(default_factory=dict)
    surface_rate: float = 0.2  # m/s
    surface_depth: float = 0.3  # m: the ascent is done at this depth


@dataclass(frozen=True)
class MonitorInputs:
    """What the monitors look at in one step (None = not known this step)."""

    cross_track: float
    to_go: float
    leg_index: int
    depth: float
    position_std: float | None = None
    sensor_counts: Mapping[str, int] | None = None  # the estimator's accepted counters (latest report)
    saturated: bool | None = None


@dataclass(frozen=True)
class Trip:
    t: float
    monitor: str
    level: str
    action: str
    message: str


class _Persistence:
    """Condition held continuously since `since`; `tripped` latches until the condition clears."""

    def __init__(self) -> None:
        self.since: float | None = None
        self.tripped = False

    def update(self, t: float, condition: bool, hold_time: float) -> bool:
        """True once, when the condition has held for hold_time."""
        if not condition:
            self.since, self.tripped = None, False
            return False
        if self.since is None:
            self.since = t
        if not self.tripped and t - self.since >= hold_time - 1e-9:
            self.tripped = True
            return True
        return False


class Supervisor:
    """Runs the configured monitors; `update` returns this step's new trips."""

    def __init__(self, config: SupervisionConfig) -> None:
        unknown = set(config.monitors) - set(MONITORS)
        if unknown:
            raise ValueError(f"unknown monitors {sorted(unknown)}, known: {list(MONITORS)}")
        self.config = config
        self._persist = {name: _Persistence() for name in (*MONITORS, "sensor_timeout")}
        self._progress_best: tuple[int, float, float] | None = None  # (leg, best to-go, when)
        self._sensor_seen: dict[str, tuple[int, float]] = {}  # sensor -> (count, when it last moved)
        self.trips: list[Trip] = []

    def suspend(self) -> None:
        """Not flying legs (paused, holding, surfacing): forget partial conditions and progress baselines."""
        for p in self._persist.values():
            p.since = None
        self._progress_best = None

    def update(self, t: float, x: MonitorInputs) -> list[Trip]:
        found: list[Trip] = []
        m = self.config.monitors

        def check(name: str, key: str, condition: bool, cfg: MonitorConfig, message: str) -> None:
            hold = 0.0 if key in ("progress", "sensor_timeout") else cfg.time  # those two time themselves
            if self._persist[key].update(t, condition, hold):
                found.append(Trip(t, name, cfg.level, cfg.action, message))

        if "cross_track" in m and m["cross_track"].limit is not None:
            cfg = m["cross_track"]
            check("cross_track", "cross_track", abs(x.cross_track) > cfg.limit, cfg,
                  f"|cross-track| {abs(x.cross_track):.2f} m > {cfg.limit:g} m for {cfg.time:g} s")
        if "progress" in m and m["progress"].min_progress is not None:
            cfg = m["progress"]
            stalled = self._stalled(t, x, cfg)
            check("progress", "progress", stalled, cfg,
                  f"less than {cfg.min_progress:g} m of progress on leg {x.leg_index} in {cfg.time:g} s")
        if "depth" in m:
            cfg = m["depth"]
            low = cfg.min_depth if cfg.min_depth is not None else -math.inf
            high = cfg.max_depth if cfg.max_depth is not None else math.inf
            check("depth", "depth", not low <= x.depth <= high, cfg,
                  f"depth {x.depth:.2f} m outside [{low:g}, {high:g}] m")
        if "estimator" in m:
            cfg = m["estimator"]
            if cfg.max_position_std is not None and x.position_std is not None:
                check("estimator", "estimator", x.position_std > cfg.max_position_std, cfg,
                      f"position std {x.position_std:.2f} m > {cfg.max_position_std:g} m")
            if cfg.sensor_timeout is not None and x.sensor_counts is not None:
                silent = self._silent_sensors(t, x.sensor_counts, cfg)
                check("estimator", "sensor_timeout", bool(silent), cfg,
                      f"no {', '.join(silent)} measurement fused for {cfg.sensor_timeout:g} s")
        if "saturation" in m and x.saturated is not None:
            cfg = m["saturation"]
            check("saturation", "saturation", x.saturated, cfg, f"thrusters saturated for {cfg.time:g} s")
        self.trips.extend(found)
        return found

    def _stalled(self, t: float, x: MonitorInputs, cfg: MonitorConfig) -> bool:
        best = self._progress_best
        if best is None or best[0] != x.leg_index or x.to_go < best[1] - cfg.min_progress:
            self._progress_best = (x.leg_index, x.to_go, t)
            return False
        return t - best[2] >= cfg.time - 1e-9

    def _silent_sensors(self, t: float, counts: Mapping[str, int], cfg: MonitorConfig) -> list[str]:
        silent = []
        for sensor in cfg.sensors:
            count = counts.get(sensor)
            if count is None:
                continue
            seen = self._sensor_seen.get(sensor)
            if seen is None or count != seen[0]:
                self._sensor_seen[sensor] = (count, t)
            elif t - seen[1] > cfg.sensor_timeout:
                silent.append(sensor)
        return silent

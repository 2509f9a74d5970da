"""The estimator's free-running driver: samples fused as they arrive, the estimate published on its own clock.

Lockstep, the estimator knows when a step is complete; free-running it only has a reorder window
(`reorder.ReorderBuffer`). The filter (the unchanged `ConstantVelocityEkf` core) is fed the buffer's releases one
by one, so it fuses in (stamp, topic rank) order exactly as the lockstep does.

Prediction policy (why the output is a forecast on a copy): the real filter must never be
predicted past a sample it may still fuse, or that sample would be fused into the past (the
`ConstantVelocityEkf` treats an older stamp as "now"). So the real filter moves forward only by fusing released
samples; the published state for tick t is the real filter copied and predicted to t (exact under
the model; the copy is thrown away, so a tick never changes what the filter does with later
samples). Hence the real filter is a function of the fused sequence alone, whatever the tick
times: fed the lockstep's order it is bit for bit the lockstep's filter. The forecast normally
spans the window (0.05 s, two or three RK4 sub-steps); if the stream goes quiet for longer than
`max_forecast_ns` (an outage), the real filter is predicted to the buffer's `safe_ns` (the
watermark below which every sample is refused as late, capped by the oldest held sample) and no
further, which keeps each tick's cost bounded. A quiet stream still drains on the clock
(`release_due(now)`). A sample the buffer refuses as late is never fused.

Clocks: `now_ns` must be in the stamps' time base (sim time, or wall time when the stamps are);
a tick whose clock is behind the fused samples publishes nothing and says why.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from auv_common.nav_types import NavState
from auv_common.stamps import NS_PER_S
from auv_common.topics import SENSOR_KEYS
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf
from auv_estimation.reorder import DEFAULT_MAX_HELD, DEFAULT_WINDOW_NS, Released, ReorderBuffer

DEFAULT_MAX_FORECAST_NS = 500_000_000  # 0.5 s: ten IMU periods of silence before the real filter is advanced


def non_finite_fields(sample: object) -> list[str]:
    """Names of the non-finite numeric fields of a sample dataclass (a NaN never reaches the buffer)."""
    bad = []
    for f in dataclasses.fields(sample):  # type: ignore[arg-type]
        value = getattr(sample, f.name)
        if isinstance(value, bool):
            continue
        if isinstance(value, float | int | np.floating | np.integer):
            if not math.isfinite(float(value)):
                bad.append(f.name)
        elif isinstance(value, np.ndarray) and value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
            bad.append(f.name)
    return bad


@dataclass(frozen=True)
class Estimate:
    """What to publish at one tick: the state forecast to `stamp_ns` from the samples fused so far."""

    stamp_ns: int
    state: NavState
    pose_covariance_ned: np.ndarray
    twist_covariance_body: np.ndarray | None  # None until the filter is initialised (as the lockstep node)
    initialised: bool
    fused_until_ns: int | None  # the real filter's time: the newest instant its fused data covers
    forecast_s: float  # stamp - fused_until: how far the published state is a prediction
    current_covariance_ned: np.ndarray | None = None  # 2 x 2 over [c_N, c_E] when the filter estimates the current


class FreeRunningEstimator:
    """Reorder buffer + ConstantVelocityEkf: `offer` each sample as it arrives, `tick(now)` at the publish rate."""

    def __init__(self, ekf: ConstantVelocityEkf, topics: tuple[str, ...] = SENSOR_KEYS,
                 window_ns: int = DEFAULT_WINDOW_NS, max_held: int = DEFAULT_MAX_HELD,
                 future_tolerance_ns: int | None = None,
                 max_forecast_ns: int = DEFAULT_MAX_FORECAST_NS) -> None:
        if isinstance(max_forecast_ns, bool) or not isinstance(max_forecast_ns, int) or max_forecast_ns < 0:
            raise ValueError(f"max_forecast_ns must be an integer >= 0, got {max_forecast_ns!r}")
        self.ekf = ekf
        self.max_forecast_ns = max_forecast_ns
        self.buffer = ReorderBuffer(topics, window_ns, max_held, future_tolerance_ns)
        self.fused = 0
        self.refused_at_fusion = 0  # a released sample behind the filter's time: cannot happen via this class
        self.filter_ns: int | None = None  # the real filter's time, integer ns (its float time is this / 1e9)

    def offer(self, topic: str, stamp_ns: int, sample: object, now_ns: int | None = None) -> str:
        """'' when held or fused, else why the sample was refused. `sample.t` must equal stamp_ns / 1e9."""
        bad = non_finite_fields(sample)
        problem = f"non-finite {', '.join(bad[:3])}" if bad else ""
        reason, released = self.buffer.offer(topic, stamp_ns, sample, now_ns, problem)
        self._fuse(released)
        return reason

    def tick(self, now_ns: int) -> tuple[Estimate | None, str]:
        """(estimate stamped now_ns, '') or (None, why not)."""
        self._fuse(self.buffer.release_due(now_ns))
        safe = self.buffer.safe_ns
        quiet = self.filter_ns is not None and now_ns - self.filter_ns > self.max_forecast_ns
        if quiet and safe is not None and safe > self.filter_ns:  # type: ignore[operator]
            self.ekf.predict_to(safe / NS_PER_S)
            self.filter_ns = safe
        if self.filter_ns is not None and now_ns < self.filter_ns:
            return None, (f"clock {now_ns / NS_PER_S:.3f} s is behind the fused samples "
                          f"({self.filter_ns / NS_PER_S:.3f} s): clock and stamps disagree")
        return self._forecast(now_ns), ""

    def flush(self, now_ns: int | None = None) -> Estimate | None:
        """Fuse everything held (end of a stream); the estimate at now_ns (default: the filter's time)."""
        self._fuse(self.buffer.flush())
        if now_ns is None:
            now_ns = self.filter_ns
        if now_ns is None or (self.filter_ns is not None and now_ns < self.filter_ns):
            return None
        return self._forecast(now_ns)

    # ------------------------------------------------------------------ internals
    def _fuse(self, released: list[Released]) -> None:
        for item in released:
            if self.filter_ns is not None and item.stamp_ns < self.filter_ns:
                self.refused_at_fusion += 1  # defensive: never fuse into the past
                continue
            self.ekf.process([item.sample])
            self.filter_ns = item.stamp_ns
            self.fused += 1

    def _forecast(self, now_ns: int) -> Estimate:
        f = copy.deepcopy(self.ekf)
        f.predict_to(now_ns / NS_PER_S)
        fused_until = self.filter_ns
        return Estimate(
            stamp_ns=now_ns,
            state=f.nav_state(),
            pose_covariance_ned=f.pose_covariance_ned(),
            twist_covariance_body=f.twist_covariance_body() if f.initialised else None,
            initialised=f.initialised,
            fused_until_ns=fused_until,
            forecast_s=0.0 if fused_until is None else (now_ns - fused_until) / NS_PER_S,
            current_covariance_ned=f.current_covariance_ned(),
        )


JITTER_MARGIN_NS = 50_000_000  # 0.05 s on top of the largest sensor delay: DDS and scheduling jitter


def default_reorder_window_ns(sensors: object, margin_ns: int = JITTER_MARGIN_NS) -> int:
    """The reorder window a vehicle needs: its largest sensor `delay` (vehicle file, s; the USBL's) + margin.

    `sensors` is the vehicle's `sensors` mapping ({name: {rate, noise, delay, ...}}); anything else
    (a vehicle without one) counts as no delay.
    """
    delays = [0.0]
    if isinstance(sensors, dict):
        for cfg in sensors.values():
            delay = cfg.get("delay", 0.0) if isinstance(cfg, dict) else 0.0
            if isinstance(delay, int | float) and not isinstance(delay, bool) and math.isfinite(delay):
                delays.append(max(float(delay), 0.0))
    return round(max(delays) * NS_PER_S) + margin_ns


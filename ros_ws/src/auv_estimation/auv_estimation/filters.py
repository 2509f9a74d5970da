"""The navigation filter interface (as robot_localization's FilterBase) and the registry the configuration picks from.

`ekf.process_model` names the filter: "ins" -> InsEkf (strapdown, error-state, bias states; the
default), "constant_velocity" -> the 12-state kinematic ConstantVelocityEkf. Every filter answers every call of
`NavigationFilter`; what a filter cannot do is an explicit answer, not a missing method (the
constant-velocity filter refuses `set_pose`, has no current states and tracks no sensor timeouts),
so the estimator node calls the interface and never probes the object. A factory takes the
EkfConfig. Adding a filter is one file plus one registry line here (docs/swappable-parts.md); the
`ekf.process_model` parameter's choices are this registry's names.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import ClassVar, Protocol

import numpy as np

from auv_common.nav_types import NavState
from auv_common.registry import Registry
from auv_estimation.constant_velocity_ekf import ConstantVelocityEkf
from auv_estimation.ekf_config import EkfConfig
from auv_estimation.ins_ekf import InsEkf


class NavigationFilter(Protocol):
    """What the estimator node (and the offline re-estimator, the free-running buffer) asks of a filter."""

    config: EkfConfig
    can_estimate_current: ClassVar[bool]  # has water-current states when the configuration asks for them
    has_current: bool  # estimates the horizontal water current (then current_ned is not None)

    @property
    def time(self) -> float | None: ...

    @property
    def initialised(self) -> bool: ...

    def statistics(self) -> dict[str, int]: ...

    def process(self, samples: Iterable[object]) -> list: ...

    def predict_to(self, t: float) -> bool: ...

    def nav_state(self) -> NavState: ...

    def pose_covariance_ned(self) -> np.ndarray: ...

    def twist_covariance_body(self) -> np.ndarray: ...

    def reset(self) -> None:
        """Back to the start (the `~/reset` service)."""
        ...

    def set_pose(self, t: float, position_ned: np.ndarray, quaternion: np.ndarray, cov6: np.ndarray) -> bool:
        """Impose a pose (the `set_pose` topic); False: refused."""
        ...

    def health(self, t: float) -> list[tuple[int, str, float]]:
        """(level 1 WARN / 2 ERROR, sensor, silence s) for each sensor silent past its timeout at t."""
        ...

    def take_events(self) -> list[str]:
        """Events (lock-out re-initialisations) since the last call, as /diagnostics messages."""
        ...

    def current_ned(self) -> np.ndarray | None: ...

    def current_covariance_ned(self) -> np.ndarray | None: ...


FilterFactory = Callable[[EkfConfig], NavigationFilter]
NAVIGATION_FILTERS: Registry[FilterFactory] = Registry("process model", {
    "ins": InsEkf,
    "constant_velocity": ConstantVelocityEkf,
})


def make_filter(config: EkfConfig) -> NavigationFilter:
    """The filter registered as config.process_model, built on `config`."""
    return NAVIGATION_FILTERS.create(config.process_model, config)

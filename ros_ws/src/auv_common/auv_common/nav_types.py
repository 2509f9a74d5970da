"""Plain data passed between the pure cores (NED/FRD, SI units).

The nodes build these from ROS messages through `frames`; cores never see ENU/FLU.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _zeros(n: int):
    return field(default_factory=lambda: np.zeros(n))


@dataclass
class NavState:
    """Vehicle state as estimated or simulated.

    position_ned: [N, E, D] in m. quaternion: body FRD -> NED, [w, x, y, z].
    velocity_body: [u, v, w, p, q, r] in FRD (m/s, rad/s).
    current_ned: the water current over ground [N, E, D] (m/s) where the estimator estimates it (a
    water-track DVL), else None: guidance feeds it forward (crab angle), control may too.
    """

    position_ned: np.ndarray = _zeros(3)
    quaternion: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    velocity_body: np.ndarray = _zeros(6)
    current_ned: np.ndarray | None = None


@dataclass
class Reference:
    """What guidance asks the controller for, NED/FRD.

    position_ned: desired position [N, E, D]. yaw: desired heading (rad, NED, 0 = north).
    velocity_body: feed-forward [u, v, w] in FRD. yaw_rate: feed-forward r (rad/s).
    course: NED course (rad) of the leg being followed, whose line passes through position_ned;
    None when the planner follows no leg (station, homing, hold). Cross-track laws (the SDV's
    sliding-mode steering) need it; heading laws (pid) ignore it.
    """

    position_ned: np.ndarray = _zeros(3)
    yaw: float = 0.0
    velocity_body: np.ndarray = _zeros(3)
    yaw_rate: float = 0.0
    course: float | None = None

"""The graph's physical bounds, one place for every file, option and operator input that names a place,
a depth or a current (scenario and mission files, bringup's options, the estimator's set_pose)."""

from __future__ import annotations

MAX_EXTENT = 1e6  # m: x, y of a start pose, a way-point or a pose from the map origin
MAX_DEPTH = 11_000.0  # m: the deepest ocean
MAX_CURRENT = 10.0  # m/s: a current's speed (any component, or a constant current's magnitude)

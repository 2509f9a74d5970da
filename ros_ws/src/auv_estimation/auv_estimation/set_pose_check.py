"""An operator's `set_pose` checked like a file before the filter sees any of it (pure, no rclpy).

A PoseWithCovarianceStamped imposes a pose and its uncertainty on the estimate; a zero quaternion or
a zero covariance applied as given wrecks the filter for the rest of the run. So the whole message is
checked first and refused with the field named, never applied half: a finite message, the map frame,
a unit quaternion, a symmetric positive-definite covariance and a position inside the graph's bounds
(the mission file's: |x|, |y| <= MAX_EXTENT, 0 <= depth <= MAX_DEPTH, depth = -z in map ENU).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_common.limits import depth_problem, extent_problem

QUATERNION_TOLERANCE = 1e-3  # | |q| - 1 | allowed: a hand-typed or float32-rounded unit quaternion
SYMMETRY_TOLERANCE = 1e-9  # relative to the largest covariance entry


def set_pose_problem(frame_id: str, position: Sequence[float], quaternion_xyzw: Sequence[float],
                     covariance: Sequence[float], map_frame: str) -> str:
    """'' if the pose may be applied, else '<field>: <why>' (fields named as in the message)."""
    values = {"pose.pose.position": position, "pose.pose.orientation": quaternion_xyzw, "pose.covariance": covariance}
    for name, value in values.items():
        if not all(math.isfinite(float(v)) for v in value):
            return f"{name}: not finite ({', '.join(f'{float(v):g}' for v in value if not math.isfinite(float(v)))})"
    if frame_id != map_frame:
        return f"header.frame_id: must be '{map_frame}', got {frame_id!r}"
    norm = math.sqrt(sum(float(v) ** 2 for v in quaternion_xyzw))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        return (f"pose.pose.orientation: not a unit quaternion (|q| = {norm:.6g}, "
                f"must be 1 within {QUATERNION_TOLERANCE:g})")
    x, y, z = (float(v) for v in position)
    for axis, v in (("x", x), ("y", y)):
        if extent_problem(v):
            return f"pose.pose.position.{axis}: {extent_problem(v)}"
    if depth_problem(-z):
        return f"pose.pose.position.z: {depth_problem(-z)} (depth = -z)"
    if len(covariance) != 36:
        return f"pose.covariance: {len(covariance)} entries, must be 36 (6x6 row-major)"
    cov = np.asarray(covariance, dtype=float).reshape(6, 6)
    scale = max(float(np.max(np.abs(cov))), 1e-300)
    asymmetry = float(np.max(np.abs(cov - cov.T)))
    if asymmetry > SYMMETRY_TOLERANCE * scale:
        return f"pose.covariance: not symmetric (largest |C - C^T| entry {asymmetry:g})"
    try:
        np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        smallest = float(np.linalg.eigvalsh(cov).min())
        return f"pose.covariance: not positive definite (smallest eigenvalue {smallest:g})"
    return ""

"""The graph's physical bounds, one place for every file, option and operator input that names a place,
a depth, a current or the simulation's rates (scenario, mission and fleet files, bringup's options, the
nodes' parameters, the estimator's set_pose): the numbers, the schema types that carry them, and the
checks with their messages, so every input says the same thing about the same bound."""

from __future__ import annotations

import math
from collections.abc import Sequence

from auv_common.schema import magnitude, number

MAX_EXTENT = 1e6  # m: x, y of a start pose, a way-point or a pose from the map origin
MAX_DEPTH = 11_000.0  # m: the deepest ocean
MAX_CURRENT = 10.0  # m/s: a current's speed (any component, or a constant current's magnitude)

# schema types of description files (auv_common.schema): a map coordinate x or y, a depth below the surface
Coordinate = magnitude(MAX_EXTENT)
Depth = number(ge=0.0, le=MAX_DEPTH)


def depth_problem(depth: float) -> str | None:
    """Why a depth (m, down) is no place in the water, or None."""
    if not (math.isfinite(depth) and 0.0 <= depth <= MAX_DEPTH):
        return f"depth {depth:g} m must be in [0, {MAX_DEPTH:g}] m"
    return None


def extent_problem(value: float) -> str | None:
    """Why a map coordinate x or y (m) is too far from the origin, or None."""
    if not (math.isfinite(value) and abs(value) <= MAX_EXTENT):
        return f"{value:g} m is outside +-{MAX_EXTENT:g} m of the map origin"
    return None


def current_problem(velocity: Sequence[float]) -> str | None:
    """Why a constant current [vx, vy, vz] (m/s) is refused (each component and the speed <= MAX_CURRENT), or None."""
    needs = f"needs VX VY VZ, finite, each within +-{MAX_CURRENT:g} m/s, got {list(velocity)}"
    if any(isinstance(v, bool) or not isinstance(v, int | float) for v in velocity):
        return needs
    values = [float(v) for v in velocity]
    if len(values) != 3 or not all(math.isfinite(v) and abs(v) <= MAX_CURRENT for v in values):
        return needs
    speed = math.hypot(*values)
    if speed > MAX_CURRENT:
        return f"speed {speed:g} m/s exceeds {MAX_CURRENT:g} m/s"
    return None


def physics_substeps(control_rate: float, physics_rate: float) -> int:
    """Physics steps per control step: the physics rate must be a whole multiple of the control rate
    (lockstep stamps fall on both grids). ValueError '<physics> Hz is not a whole multiple of the control
    rate <control> Hz' otherwise; callers name the option or field."""
    substeps = round(physics_rate / control_rate)
    if substeps < 1 or abs(substeps * control_rate - physics_rate) > 1e-6 * physics_rate:
        raise ValueError(f"{physics_rate:g} Hz is not a whole multiple of the control rate {control_rate:g} Hz")
    return substeps

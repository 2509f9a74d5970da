"""What every control law offers the controller node, and how its parameters are read.

A law is a small object with a name, a reset and one pure step: navigation state plus
guidance reference in, body wrench out (FRD, [X, Y, Z, K, M, N]). It is built as
`Law(params, vehicle=None)` from its parameters and the loaded vehicle description. The node owns the clock,
the topics and the parameter server; the law never sees ROS, so it runs the same in a test.

A law may also offer `initialize(state, ref, last_wrench)`, the bumpless start of a live swap: its
memory (integrators, filter states, delayed samples, network weights) is seeded so that its next
wrench equals `last_wrench`. `initialize_law` calls it, or `reset` for a law without one.

Parameters are flat, dotted names (`surge.kp`, `limits.force_x_max`) because that is what
rclpy hands over for a nested YAML block; nested dicts are flattened here too.

Per-vehicle defaults: a law tuned per vehicle has a class attribute VEHICLE_DEFAULTS, a table
{vehicle name: {parameter: value}} (data in the law's module). Its parameters are then the
documented defaults (ParamSpec, unchanged), overlaid by the vehicle's row, overlaid by what is given;
the controller node declares `<law>.<key>` with those vehicle defaults (laws.vehicle_default_params).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np

from auv_common.nav_types import NavState, Reference

__all__ = [
    "ControlLaw",
    "InvalidControlParamsError",
    "UnknownControlLaw",
    "flatten_params",
    "initialize_law",
    "resolve_params",
    "vehicle_defaults",
]


class UnknownControlLaw(ValueError):  # noqa: N818 (name is the controller node's API)
    """The requested law is not registered; the message lists the known ones."""


class InvalidControlParamsError(ValueError):
    """A law parameter is unknown, not a number, or out of range; the message names it."""


@runtime_checkable
class ControlLaw(Protocol):
    """A swappable controller: state + reference -> body wrench FRD [X, Y, Z, K, M, N]."""

    name: str
    summary: str  # one line for `auv list laws` and the README's table

    def reset(self) -> None:
        """Forget integrators and filters (on start, after a pause, on a law switch)."""
        ...

    def compute(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        """Wrench (6,) to hold over the next dt seconds."""
        ...


def initialize_law(law: ControlLaw, state: NavState, ref: Reference, last_wrench: np.ndarray) -> bool:
    """Bumpless start of `law` from the current state, reference and last wrench sent; False if the
    law has no `initialize` (it is only reset, and its first wrench may jump)."""
    initialize = getattr(law, "initialize", None)
    if initialize is None:
        law.reset()
        return False
    initialize(state, ref, np.asarray(last_wrench, dtype=float))
    return True


def vehicle_defaults(table: Mapping[str, Mapping[str, float]], vehicle: Any) -> dict[str, float]:
    """The row of a law's per-vehicle table (VEHICLE_DEFAULTS) for `vehicle` (by its description's
    `name`); {} for a vehicle without a row (the law's documented defaults apply)."""
    return dict(table.get(str(getattr(vehicle, "name", "")), {}))


def flatten_params(params: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """{'surge': {'kp': 1}} -> {'surge.kp': 1}; flat keys pass through unchanged."""
    flat: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping):
            flat.update(flatten_params(value, name))
        else:
            flat[name] = value
    return flat


def resolve_params(law: str, defaults: Mapping[str, float], params: Mapping[str, Any] | None) -> dict[str, float]:
    """Defaults overridden by params; unknown names and non-finite values are refused.

    Refusing unknown names catches typos (`surge.kpp`) that would otherwise silently run the
    default gain.
    """
    merged = dict(defaults)
    for key, value in flatten_params(params or {}).items():
        if key not in defaults:
            raise InvalidControlParamsError(
                f"control law '{law}': unknown parameter '{key}', known: {sorted(defaults)}"
            )
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise InvalidControlParamsError(
                f"control law '{law}': parameter '{key}' must be a finite number, got {value!r}"
            )
        merged[key] = float(value)
    return merged

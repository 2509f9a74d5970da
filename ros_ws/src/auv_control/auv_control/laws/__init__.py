"""Registry of swappable control laws: the controller node picks one by name.

A law that needs a fast loop says so with a class attribute `min_control_rate` (Hz; absent: any
rate) and `min_control_rate_reason`; bringup and the controller node refuse it below that rate
(control_rate_problem).

Add a law by writing a class that satisfies `ControlLaw` (name, reset, compute) with
`default_params()` and `parameter_specs()` static methods (the second gives each parameter its
range, see auv_common.parameters.ParamSpec), and registering it in CONTROL_LAWS (an
auv_common.registry.Registry, the pattern every swappable part follows). The constructor is
`Law(params, vehicle=None)`: `vehicle` is the loaded vehicle description (auv_common.vehicle:
VehicleParams for thruster vehicles, NpsAuv2Params for the fin-and-propeller SDV), so model-based
laws and laws that compute gains at start-up get the model from the same file the simulator flies;
a law that cannot fly the given vehicle raises ValueError naming why.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_common.parameters import ParamSpec
from auv_common.registry import Registry
from auv_control.laws.base import (
    ControlLaw,
    InvalidControlParamsError,
    UnknownControlLaw,
    flatten_params,
    initialize_law,
    resolve_params,
    vehicle_defaults,
)
from auv_control.laws.cascade_pid import CascadePidLaw
from auv_control.laws.cross_track_sliding_mode import CROSS_TRACK_LAWS
from auv_control.laws.heading_sliding_mode import HeadingSlidingModeLaw
from auv_control.laws.nn_backstepping import NnBacksteppingLaw
from auv_control.laws.robust_filter import RobustFilterLaw
from auv_control.laws.roc import RocLaw
from auv_control.laws.tdc import TdcLaw

__all__ = [
    "CONTROL_LAWS",
    "CascadePidLaw",
    "ControlLaw",
    "InvalidControlParamsError",
    "UnknownControlLaw",
    "default_params",
    "flatten_params",
    "initialize_law",
    "control_rate_problem",
    "make_control_law",
    "min_control_rate",
    "parameter_specs",
    "resolve_params",
    "vehicle_default_params",
]

CONTROL_LAWS: Registry[type] = Registry("control law", {
    "pid": CascadePidLaw,
    "tdc": TdcLaw,  # Roy et al. 2013 time-delay control
    "roc": RocLaw,  # Roy et al. 2013 robust outer-loop control
    "robust_filter": RobustFilterLaw,  # Song & Arshad 2016
    "nn_backstepping": NnBacksteppingLaw,  # Xu et al. 2020
    **CROSS_TRACK_LAWS,  # Chism's six SDV steering laws, sdv_<variant> (laws/cross_track_sliding_mode.py)
    "sdv_heading": HeadingSlidingModeLaw,  # SDV heading sliding mode: flies the planner's LOS/ILOS/ALOS ψ_d
}, error=UnknownControlLaw)


def _law_class(name: str) -> type:
    return CONTROL_LAWS.get_factory(name)


def min_control_rate(name: str) -> float:
    """The lowest control rate (Hz) a law is stable at: its `min_control_rate`, 0 if it needs none."""
    return float(getattr(_law_class(name), "min_control_rate", 0.0))


def control_rate_problem(name: str, control_rate: float) -> str | None:
    """Why law `name` cannot run at control_rate (Hz), or None when it can."""
    need = min_control_rate(name)
    if control_rate >= need:
        return None
    reason = getattr(_law_class(name), "min_control_rate_reason", "")
    return (f"control law '{name}' needs a control rate >= {need:g} Hz{f' ({reason})' if reason else ''}, "
            f"got {control_rate:g} Hz")


def make_control_law(name: str, params: Mapping[str, Any] | None = None, vehicle: Any = None) -> ControlLaw:
    """The law registered as `name`, built from (flat or nested) params over its defaults, for `vehicle`.

    `vehicle` is the loaded description (None: a law that needs none, e.g. `pid`, still builds).
    """
    return _law_class(name)(params, vehicle=vehicle)


def default_params(name: str) -> dict[str, float]:
    """Flat default parameters of a law (what the node declares as `<name>.<key>`)."""
    return _law_class(name).default_params()


def vehicle_default_params(name: str, vehicle: Any) -> dict[str, float]:
    """Flat defaults of a law for `vehicle`: the documented ones overlaid by its VEHICLE_DEFAULTS row."""
    table = getattr(_law_class(name), "VEHICLE_DEFAULTS", {})
    return default_params(name) | vehicle_defaults(table, vehicle)


def parameter_specs(name: str) -> list[ParamSpec]:
    """Specs of a law's parameters as the controller node declares them: `<name>.<key>`, with ranges."""
    import dataclasses

    return [dataclasses.replace(spec, name=f"{name}.{spec.name}") for spec in _law_class(name).parameter_specs()]

"""Parts one package provides and another finds by name, through entry points (as ros2cli finds its verbs).

Guidance's leading-track rule must evaluate "the next leg's full steering law" (Chism, Appendix B), yet
guidance must not import control. Control registers a predictor under STEERING_PREDICTORS in its
setup.py; guidance looks it up by name at start-up. An installed distribution is the registry.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any, Protocol

from auv_common.nav_types import NavState, Reference

STEERING_PREDICTORS = "auv.steering_predictors"  # entry-point group: name -> SteeringPredictor factory


class SteeringPredictor(Protocol):
    """What a steering law would command, evaluated off-line for a leg the vehicle is not flying yet."""

    def rudder(self, state: NavState, active: Reference, upcoming: Reference) -> float:
        """The clamped rudder (rad) the law would command on `upcoming`, with what it knows on `active`."""
        ...

    def follow(self, state: NavState, active: Reference, new_leg: bool, dt: float,
               rudder: float | None = None) -> None:
        """Advance whatever the law estimates along the way (a current observer) on the active leg.

        rudder: the rudder (rad) the vehicle held over the step that ended at the previous call (the
        actuation's command, one step old in lockstep); None when the caller does not know it.
        """
        ...


PredictorFactory = Callable[[str, Mapping[str, Any], Any], SteeringPredictor]  # (law, params, vehicle)


class PluginNotFound(LookupError):  # noqa: N818 - reads as the condition it reports
    pass


def load_plugin(group: str, name: str) -> Any:
    """The object registered as `name` in entry-point group `group`; PluginNotFound naming what is installed."""
    found = {ep.name: ep for ep in entry_points(group=group)}
    if name not in found:
        raise PluginNotFound(f"no '{name}' in entry-point group '{group}' (installed: {sorted(found)}); "
                             "is the providing package installed (scripts/setup_env.sh)?")
    return found[name].load()

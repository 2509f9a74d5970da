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

    def held(self, rudder: float | None) -> None:
        """The rudder (rad) the vehicle held since the last `follow` (None: not known): advance the
        law's estimates (a current observer) over that step, before this step's `rudder` is asked."""
        ...

    def follow(self, state: NavState, active: Reference, new_leg: bool, dt: float) -> None:
        """This step's state on the active leg (a new leg restarts the estimates); the step is taken by
        the next `held`, when the rudder held over it is known."""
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

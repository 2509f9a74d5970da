"""Parameter specs (pure data) of the thruster and controller nodes; see auv_dynamics.parameters."""

from __future__ import annotations

from auv_control.laws import CONTROL_LAWS, parameter_specs
from auv_dynamics.parameters import ParamSpec, common_parameters

ALLOCATORS = ("pseudo_inverse", "constrained")  # the thruster node's choices (same list as thruster_node.py)

THRUSTER_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicle", "ibubble", "Vehicle description: packaged name or YAML path.", read_only=True),
    ParamSpec("scenario", "", "Resolved scenario YAML of the run (bringup's config/scenario.yaml).", read_only=True),
    *common_parameters(),
    ParamSpec("allocator", "constrained", "Thrust allocation method.", choices=tuple(ALLOCATORS), read_only=True),
    ParamSpec("dof_weights", [1.0] * 6, "Weight of each DOF's wrench error [X, Y, Z, K, M, N] (constrained).",
              minimum=0.0, maximum=1e6, length=6, read_only=True),
    ParamSpec("priority_first", [2, 3, 4, 5], "DOF indices (0 X .. 5 N, FRD) kept first when thrust saturates.",
              type="integer_array", minimum=0, maximum=5, read_only=True),
    ParamSpec("watchdog_timeout", 0.5, "Sim seconds without a valid wrench before all thrust goes to zero.",
              minimum=0.0, maximum=60.0, exclusive_minimum=True),
    ParamSpec("failed_thrusters", [], "Names of thrusters that deliver no thrust (fault injection).",
              type="string_array", pattern=r"[A-Za-z0-9_]+"),
)


def controller_parameters() -> tuple[ParamSpec, ...]:
    """The controller's own parameters plus `<law>.<key>` of every registered law, with ranges."""
    laws = [spec for law in CONTROL_LAWS for spec in parameter_specs(law)]
    return (
        *common_parameters(),
        ParamSpec("controller", "pid", "Control law to run; a change re-creates the law.", choices=tuple(CONTROL_LAWS)),
        *laws,
    )


CONTROLLER_PARAMETERS: tuple[ParamSpec, ...] = controller_parameters()

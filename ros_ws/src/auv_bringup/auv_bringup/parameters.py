"""Every node's parameter table in one place: the graph is the one piece that knows all five packages."""

from __future__ import annotations

from auv_common.parameters import ParamSpec, spec_table


def graph_parameter_specs() -> dict[str, dict[str, ParamSpec]]:
    """{node name: {parameter: spec}} of the five nodes."""
    from auv_control.parameters import CONTROLLER_PARAMETERS, THRUSTER_PARAMETERS
    from auv_dynamics.parameters import SIMULATOR_PARAMETERS
    from auv_estimation.parameters import ESTIMATOR_PARAMETERS
    from auv_guidance.parameters import PLANNER_PARAMETERS

    return {
        "simulator": spec_table(SIMULATOR_PARAMETERS),
        "thrusters": spec_table(THRUSTER_PARAMETERS),
        "estimator": spec_table(ESTIMATOR_PARAMETERS),
        "planner": spec_table(PLANNER_PARAMETERS),
        "controller": spec_table(CONTROLLER_PARAMETERS),
    }

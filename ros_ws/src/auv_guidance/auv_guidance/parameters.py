"""Parameter specs (pure data) of the planner node; see auv_common.parameters."""

from __future__ import annotations

from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters

PLANNER_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("mission", "default_survey", "Mission file: packaged name or YAML path.", read_only=True),
    ParamSpec("vehicle", "", "Vehicle description (packaged name or YAML path) for the leading_track monitor's "
              "law; '' = none (every other switching mode).", read_only=True),
    *common_parameters(),
    *frame_parameters(),
    *free_running_parameters(),
)

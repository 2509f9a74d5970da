"""Parameter specs (pure data) of the planner node; see auv_common.parameters."""

from __future__ import annotations

from collections.abc import Iterable

from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters
from auv_common.timed_entries import parse_timed_entries, timed_entries_parameter, timed_entry_pattern

COMMAND_NAMES = ("pause", "resume", "abort")  # the same as executive.COMMANDS
COMMAND_PATTERN = timed_entry_pattern("(" + "|".join(COMMAND_NAMES) + ")")

PLANNER_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("mission", "default_survey", "Mission file: packaged name or YAML path.", read_only=True),
    ParamSpec("vehicle", "", "Vehicle description (packaged name or YAML path) for the leading_track monitor's "
              "law; '' = none (every other switching mode).", read_only=True),
    *common_parameters(),
    *frame_parameters(),
    *free_running_parameters(),
    ParamSpec("command_schedule", [], "Mission commands at sim times, entries 'command@seconds' (pause, resume, "
              "abort; e.g. pause@40): applied at the first step stamped >= seconds, so a lockstep run with them "
              "stays reproducible. Bringup sets it from the scenario's `commands`.",
              type="string_array", pattern=COMMAND_PATTERN, read_only=True),
    ParamSpec("current_input", False, "Join the estimator's water current (`current`, stamped as the estimate) "
              "each step and feed it forward in the heading law: bringup sets it when the estimator estimates the "
              "current (a water-track DVL).", read_only=True),
    ParamSpec("replacement_speed", 0.5, "Speed (m/s) of every way-point of a mission replaced through "
              "mission/replace (nav_msgs/Path carries no speed).", minimum=0.0, maximum=2.0, exclusive_minimum=True),
)


def parse_command_schedule(entries: Iterable[str]) -> list[tuple[int, str]]:
    """['pause@40', ...] -> [(sim time ns, command)] in time order; ValueError naming a bad entry."""
    return parse_timed_entries(entries, "command_schedule", lambda name: name in COMMAND_NAMES,
                               f"'command@seconds' with command one of {list(COMMAND_NAMES)}")


def command_schedule_parameter(commands: Iterable[tuple[int, str]]) -> list[str]:
    """Inverse of parse_command_schedule: [(t_ns, command)] -> ['command@seconds']."""
    return timed_entries_parameter(commands)

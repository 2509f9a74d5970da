"""Parameter specs (pure data) of the planner node; see auv_common.parameters."""

from __future__ import annotations

from collections.abc import Iterable

from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters
from auv_common.stamps import ns_from_text, ns_to_text

COMMAND_NAMES = ("pause", "resume", "abort")  # the same as executive.COMMANDS
COMMAND_PATTERN = r"(pause|resume|abort)@[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?"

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
    ParamSpec("replacement_speed", 0.5, "Speed (m/s) of every way-point of a mission replaced through "
              "mission/replace (nav_msgs/Path carries no speed).", minimum=0.0, maximum=2.0, exclusive_minimum=True),
)


def parse_command_schedule(entries: Iterable[str]) -> list[tuple[int, str]]:
    """['pause@40', ...] -> [(sim time ns, command)] in time order; ValueError naming a bad entry."""
    out = []
    for entry in entries:
        name, sep, when = str(entry).partition("@")
        if not sep or name not in COMMAND_NAMES:
            raise ValueError(f"parameter 'command_schedule': entry {entry!r} is not 'command@seconds' "
                             f"with command one of {list(COMMAND_NAMES)}")
        try:
            t_ns = ns_from_text(when)
        except ValueError as exc:
            raise ValueError(f"parameter 'command_schedule': entry {entry!r}: {exc}") from None
        if t_ns < 0:
            raise ValueError(f"parameter 'command_schedule': entry {entry!r}: the time must be >= 0 s")
        out.append((t_ns, name))
    return sorted(out)


def command_schedule_parameter(commands: Iterable[tuple[int, str]]) -> list[str]:
    """Inverse of parse_command_schedule: [(t_ns, command)] -> ['command@seconds']."""
    return [f"{name}@{ns_to_text(t_ns)}" for t_ns, name in sorted(commands)]

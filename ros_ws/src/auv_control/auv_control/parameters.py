"""Parameter specs (pure data) of the thruster and controller nodes; see auv_common.parameters."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable

from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters
from auv_common.timed_entries import (
    LAW_SCHEDULE_PATTERN,
    parse_timed_entries,
    timed_entries_parameter,
    timed_entry_pattern,
)
from auv_control.allocators import ALLOCATORS
from auv_control.laws import CONTROL_LAWS, parameter_specs, vehicle_default_params

THRUSTER_NAME_PATTERN = r"[A-Za-z0-9_]+"
FAILURE_REPORT_PATTERN = timed_entry_pattern(THRUSTER_NAME_PATTERN)

THRUSTER_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicle", "ibubble", "Vehicle description: packaged name or YAML path.", read_only=True),
    *common_parameters(),
    *frame_parameters(),
    ParamSpec("allocator", "constrained", "Thrust allocation method.", choices=ALLOCATORS.names(), read_only=True),
    ParamSpec("dof_weights", [1.0] * 6, "Weight of each DOF's wrench error [X, Y, Z, K, M, N] (constrained).",
              minimum=0.0, maximum=1e6, length=6, read_only=True),
    ParamSpec("priority_first", [2, 3, 4, 5], "DOF indices (0 X .. 5 N, FRD) kept first when thrust saturates.",
              type="integer_array", minimum=0, maximum=5, read_only=True),
    ParamSpec("watchdog_timeout", 0.5, "Sim seconds without a valid wrench before all thrust goes to zero.",
              minimum=0.0, maximum=60.0, exclusive_minimum=True),
    ParamSpec("failed_thrusters", [], "Names of thrusters that deliver no thrust (fault injection).",
              type="string_array", pattern=r"[A-Za-z0-9_]+"),
    ParamSpec("failure_reports", [], "Thruster failures the node is told of during the run, entries 'name@seconds' "
              "(e.g. T3@30.5): from the first wrench stamped >= seconds the thruster joins failed_thrusters. "
              "Bringup computes them from the scenario's faults.thrusters[].at + reported_after.",
              type="string_array", pattern=FAILURE_REPORT_PATTERN, read_only=True),
    *free_running_parameters(),
)


def parse_failure_reports(entries: Iterable[str]) -> list[tuple[int, str]]:
    """['T3@30.5', ...] -> [(sim time ns, thruster)] in time order (then name); ValueError naming a bad entry."""
    return parse_timed_entries(entries, "failure_reports", lambda name: re.fullmatch(THRUSTER_NAME_PATTERN, name)
                               is not None, "'name@seconds'")


def failure_reports_parameter(reports: Iterable[tuple[int, str]]) -> list[str]:
    """Inverse of parse_failure_reports: [(t_ns, name)] -> ['name@seconds'] (exact decimal seconds)."""
    return timed_entries_parameter(reports)




def parse_law_schedule(entries: Iterable[str]) -> list[tuple[int, str]]:
    """['roc@30', 'robust_filter@60'] -> [(sim time ns, law)] in time order; ValueError naming a bad entry."""
    return parse_timed_entries(entries, "law_schedule", lambda name: name in CONTROL_LAWS,
                               f"'law@seconds' with a law from {sorted(CONTROL_LAWS)}")


def law_schedule_parameter(schedule: Iterable[tuple[int, str]]) -> list[str]:
    """Inverse of parse_law_schedule: [(t_ns, law)] -> ['law@seconds'] (exact decimal seconds)."""
    return timed_entries_parameter(schedule)


def controller_parameters(vehicle: object = None) -> tuple[ParamSpec, ...]:
    """The controller's own parameters plus `<law>.<key>` of every registered law, with ranges.

    vehicle: the loaded description; each law parameter then defaults to that vehicle's tuned value
    (the law's VEHICLE_DEFAULTS row; laws/base.py). None: the documented defaults.
    """
    laws = [spec for law in CONTROL_LAWS for spec in parameter_specs(law)]
    if vehicle is not None:
        tuned = {f"{law}.{k}": v for law in CONTROL_LAWS for k, v in vehicle_default_params(law, vehicle).items()}
        laws = [dataclasses.replace(spec, default=float(tuned[spec.name])) if spec.name in tuned
                and tuned[spec.name] != spec.default else spec for spec in laws]
    return (
        ParamSpec("vehicle", "ibubble", "Vehicle description given to the control law: packaged name or YAML path.",
                  read_only=True),
        *common_parameters(),
        *frame_parameters(),
        ParamSpec("controller", "pid", "Control law to run; a change re-creates the law (bumpless, on the next step).",
                  choices=CONTROL_LAWS.names()),
        ParamSpec("law_schedule", [], "Law swaps at sim times, entries 'law@seconds' (e.g. roc@30): from the first "
                  "step stamped >= seconds that law runs, seeded bumplessly. Bringup fills it from the scenario's "
                  "control.law_schedule.", type="string_array", pattern=LAW_SCHEDULE_PATTERN, read_only=True),
        ParamSpec("current_input", False, "Join the estimator's water current (`current`, stamped as the estimate) "
                  "each step and give it to the law in the state (NavState.current_ned): the SDV laws then use "
                  "velocities through the water and the current laws its v_c in place of their own (observer, "
                  "known current). Bringup sets it when the estimator estimates the current (a water-track DVL).",
                  read_only=True),
        *laws,
        *free_running_parameters(),
        ParamSpec("free_running.max_age", None, "Free-running: oldest estimate or reference the law may fly on, s; "
                  "older -> zero wrench and ERROR (unset: 3 control periods).", type="double", minimum=0.0,
                  maximum=60.0, exclusive_minimum=True, read_only=True),
    )


CONTROLLER_PARAMETERS: tuple[ParamSpec, ...] = controller_parameters()

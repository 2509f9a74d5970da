"""ROS parameter specifications as pure data, and a strict checker for ROS params YAML files.

Each node's package lists what the node declares as a table of `ParamSpec` (name, default,
description, range, choices, read-only). The same table serves three readers:

* bringup checks every `--params-file` before any node starts (unknown node, unknown key,
  wrong type, out of range: one line naming the file and the dotted field);
* `auv_common.ros.parameters.declare_from_specs` declares the parameters with descriptors (range, read-only,
  description) so `ros2 param describe` shows them;
* `auv_common.ros.parameters.check_against_specs` refuses a bad live change in a set-parameters callback.

This module imports no rclpy, so the tables load in any test and in bringup before ROS starts.
Each node's table lives in its package (the simulator's in auv_dynamics.parameters).
"""

from __future__ import annotations

import array
import math
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auv_common.config import ConfigError, integer_digits, load_yaml

# ROS parameter types (rcl_interfaces/ParameterType names, lower case).
SCALAR_TYPES = ("bool", "integer", "double", "string")
ARRAY_TYPES = ("bool_array", "integer_array", "double_array", "string_array")
ROS_TYPES = SCALAR_TYPES + ARRAY_TYPES
MAX_ARRAY = 1024  # entries of any array parameter
WILDCARDS = ("/**", "/*")  # rcl node-name wildcards that reach every node at the root namespace


def _scalar_type(value: Any) -> str | None:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "double"
    if isinstance(value, str):
        return "string"
    return None


@dataclass(frozen=True)
class ParamSpec:
    """One declared parameter.

    The ROS type follows the default (bool, int -> integer, float -> double, str, and lists of
    them); `type` must be given when the default cannot tell (an empty list, or None = declared
    without a value, the core's own default applies). minimum/maximum bound a number or every
    entry of a numeric array (inclusive; `exclusive_minimum` makes the lower bound strict);
    choices bound a string (or every entry of a string array); pattern is a full-match regular
    expression for strings; length fixes an array's length. read_only: cannot change live.
    unit: the value's unit where the description does not state it plainly (scripts/export_params.py
    shows it in the generated params files and docs/parameters.md).
    """

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False
    type: str | None = None
    exclusive_minimum: bool = False
    length: int | None = None
    pattern: str | None = None
    unit: str | None = None

    def __post_init__(self) -> None:
        if self.ros_type not in ROS_TYPES:
            raise ValueError(f"parameter spec '{self.name}': cannot tell the ROS type of default {self.default!r}")
        if self.default is not None and self.check(self.default) is not None:
            raise ValueError(f"parameter spec '{self.name}': default {self.default!r}: {self.check(self.default)}")

    @property
    def ros_type(self) -> str:
        if self.type is not None:
            return self.type
        if isinstance(self.default, list | tuple):
            kinds = {_scalar_type(v) for v in self.default}
            if len(kinds) == 1 and None not in kinds:
                return f"{kinds.pop()}_array"
            return "unknown"
        return _scalar_type(self.default) or "unknown"

    @property
    def element_type(self) -> str:
        return self.ros_type.removesuffix("_array")

    @property
    def is_array(self) -> bool:
        return self.ros_type.endswith("_array")

    def check(self, value: Any) -> str | None:
        """Why value is refused for this parameter, or None when it is acceptable.

        Integers are accepted where a double is declared (YAML `100` for `100.0`); a double must be
        finite. Arrays: a list (or array.array, as rclpy hands them over) of the element type.
        """
        if self.is_array:
            if isinstance(value, array.array):
                value = value.tolist()
            if not isinstance(value, list | tuple):
                return f"must be a list of {self.element_type} values, got {value!r}"
            if len(value) > MAX_ARRAY:
                return f"must have at most {MAX_ARRAY} entries, got {len(value)}"
            if self.length is not None and len(value) != self.length:
                return f"must have {self.length} entries, got {len(value)}"
            for i, item in enumerate(value):
                problem = self._check_scalar(item)
                if problem:
                    return f"entry [{i}] {problem}"
            return None
        return self._check_scalar(value)

    def _check_scalar(self, value: Any) -> str | None:
        kind = self.element_type
        if kind == "bool":
            return None if isinstance(value, bool) else f"must be true or false, got {value!r}"
        if kind == "string":
            if not isinstance(value, str):
                return f"must be a string, got {value!r}"
            if self.choices is not None and value not in self.choices:
                return f"must be one of {list(self.choices)}, got {value!r}"
            if self.pattern is not None and not re.fullmatch(self.pattern, value):
                return f"must match {self.pattern!r}, got {value!r}"
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"must be {'an integer' if kind == 'integer' else 'a number'}, got {value!r}"
        if kind == "integer" and not isinstance(value, int):
            return f"must be an integer, got {value!r}"
        if kind == "integer" and not -(2**63) <= value < 2**63:
            return f"must fit a 64-bit ROS integer, got an integer of {integer_digits(value)} digits"
        if isinstance(value, int) and abs(value) > sys.float_info.max:
            return f"must be a number in the float range, got an integer of {integer_digits(value)} digits"
        if not math.isfinite(value):
            return f"must be finite, got {value!r}"
        low_bad = self.minimum is not None and (
            value <= self.minimum if self.exclusive_minimum else value < self.minimum
        )
        if low_bad or (self.maximum is not None and value > self.maximum):
            return f"must be in {self.range_text()}, got {value:g}"
        return None

    def range_text(self) -> str:
        low = "-inf" if self.minimum is None else f"{self.minimum:g}"
        high = "inf" if self.maximum is None else f"{self.maximum:g}"
        opening = "(" if self.exclusive_minimum or self.minimum is None else "["
        closing = "]" if self.maximum is not None else ")"
        return f"{opening}{low}, {high}{closing}"

    def coerce(self, value: Any) -> Any:
        """A checked value in the declared type (ints become floats for doubles; tuples become lists)."""
        if isinstance(value, array.array):
            value = value.tolist()
        if self.element_type == "double":
            return [float(v) for v in value] if self.is_array else float(value)
        return list(value) if self.is_array else value


def spec_table(specs: Iterable[ParamSpec]) -> dict[str, ParamSpec]:
    """name -> spec; a duplicate name is a programming error."""
    table: dict[str, ParamSpec] = {}
    for spec in specs:
        if spec.name in table:
            raise ValueError(f"parameter '{spec.name}' is specified twice")
        table[spec.name] = spec
    return table


def common_parameters() -> list[ParamSpec]:
    """What every node declares: sim time, the control rate and the lockstep set-up."""
    return [
        ParamSpec("use_sim_time", False, "Follow /clock instead of the wall clock (rclpy declares it itself). "
                  "Read-only once the node runs: a clock switch mid-run would mix wall and sim stamps.",
                  read_only=True),
        ParamSpec("control_rate", 10.0, "Lockstep control rate, Hz.", minimum=0.0, maximum=1000.0,
                  exclusive_minimum=True, read_only=True),
        ParamSpec("lockstep.expected_subscribers", [], "Subscribers each lockstep topic needs before the start, "
                  "entries 'topic=count'.", type="string_array", pattern=r"/[A-Za-z0-9_/]+=[0-9]+", read_only=True),
        ParamSpec("lockstep.graph_nodes", [], "Full names of the graph's nodes: lockstep inputs are taken only "
                  "from their publishers (empty: from any publisher).", type="string_array",
                  pattern=r"/[A-Za-z0-9_/]+", read_only=True),
        ParamSpec("lockstep.invalid_grace", 1.0, "Seconds an invalid lockstep input is tolerated before the node "
                  "reports a stall.", minimum=0.0, maximum=60.0, exclusive_minimum=True),
    ]


def frame_parameters() -> list[ParamSpec]:
    """The frame ids a node stamps its messages with (REP-105 names by default)."""
    return [
        ParamSpec("frames.map", "map", "Frame id of the world frame (ENU) in the messages this node stamps.",
                  pattern=r"[A-Za-z_][A-Za-z0-9_/]*", read_only=True),
        ParamSpec("frames.base_link", "base_link", "Frame id of the body frame (FLU) in the messages this node "
                  "stamps.", pattern=r"[A-Za-z_][A-Za-z0-9_/]*", read_only=True),
    ]


def _flatten(data: Mapping, prefix: str, source: str, path: str) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in data.items():
        if not isinstance(key, str) or not key:
            raise ConfigError(source, f"{path}.{key}" if path else str(key), "parameter names must be strings")
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, Mapping):
            flat.update(_flatten(value, name, source, path))
        else:
            flat[name] = value
    return flat


def _known_text(name: str, specs: Mapping[str, ParamSpec]) -> str:
    """The known names that share the unknown one's parent (pid.surge.*), else all of them."""
    parent = name.rsplit(".", 1)[0] + "." if "." in name else ""
    near = sorted(n for n in specs if parent and n.startswith(parent))
    return ", ".join(near or sorted(specs))


def node_targets(key: Any, nodes: Sequence[str]) -> list[str] | None:
    """The nodes a params-file top-level key reaches, or None if it names no node.

    A node name (`controller`), its full name in any namespace (`/controller`, `/auv/controller`),
    `/**/controller`, or a wildcard (/**, /*) for every node.
    """
    if not isinstance(key, str):
        return None
    if key in WILDCARDS:
        return list(nodes)
    name = key.removeprefix("/**/")
    if name.startswith("/"):
        name = name.rsplit("/", 1)[1]
    return [name] if name in nodes else None


def check_params_data(
    data: Any, specs_by_node: Mapping[str, Mapping[str, ParamSpec]], source: str
) -> dict[str, dict[str, Any]]:
    """Validate a parsed ROS params file; returns {node: {name: value (coerced)}} with wildcards expanded.

    Accepted top-level keys: a node name (optionally /name or /**/name) or the wildcards /** and /*.
    Under each, only `ros__parameters`, a mapping (nested mappings are dotted names). A wildcard's
    keys must be parameters of every node it reaches, valid for each. Anything else raises a
    ConfigError naming the file and the dotted field.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(source, "<file>", f"must be a YAML mapping, got {type(data).__name__}")
    nodes = list(specs_by_node)
    values: dict[str, dict[str, Any]] = {}
    for key, section in data.items():
        targets = node_targets(key, nodes)
        if targets is None:
            raise ConfigError(source, str(key), f"unknown node (known: {', '.join(nodes)}; or the wildcard /**)")
        if not isinstance(section, Mapping) or set(section) != {"ros__parameters"}:
            got = sorted(map(str, section)) if isinstance(section, Mapping) else type(section).__name__
            raise ConfigError(source, str(key), f"must hold exactly one key, ros__parameters, got {got}")
        params = section["ros__parameters"]
        base = f"{key}.ros__parameters"
        if params is None:
            continue
        if not isinstance(params, Mapping):
            raise ConfigError(source, base, f"must be a mapping, got {type(params).__name__}")
        for name, value in _flatten(params, "", source, base).items():
            field = f"{base}.{name}"
            missing = [n for n in targets if name not in specs_by_node[n]]
            if missing and len(targets) == 1:
                specs = specs_by_node[targets[0]]
                raise ConfigError(source, field, f"unknown parameter (known: {_known_text(name, specs)})")
            if missing:
                raise ConfigError(source, field, f"not a parameter of every node {key} reaches "
                                                 f"(missing in: {', '.join(missing)})")
            for node in targets:
                spec = specs_by_node[node][name]
                problem = spec.check(value)
                if problem:
                    where = "" if len(targets) == 1 else f" (for node {node})"
                    raise ConfigError(source, field, f"{problem}{where}")
                values.setdefault(node, {})[name] = spec.coerce(value)
    return values


def load_params_file(
    path: str | Path, specs_by_node: Mapping[str, Mapping[str, ParamSpec]]
) -> dict[str, dict[str, Any]]:
    """Read (size-limited, strict YAML) and validate one ROS params file; see check_params_data."""
    fields, source = load_yaml(path)
    return check_params_data(fields.data, specs_by_node, source)


def free_running_parameters() -> list[ParamSpec]:
    """The mode switch every node declares (README "Free-running mode"); bringup sets it for the whole graph."""
    return [
        ParamSpec("free_running", False, "Free-running mode: act on each message as it arrives and on timers "
                  "(no step manifest, no lockstep wait); false = lockstep (reproducible).", read_only=True),
    ]

"""Strict readers for YAML robot descriptions: every error names the file and the field.

Vehicle, mission and scenario files are data, not code. A malformed file must stop start-up
with a message a user can act on ("ibubble.yaml: field 'rigid_body.mass': must be > 0, got -3"),
never a KeyError or a NaN that surfaces minutes into a run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

_MISSING = object()


class ConfigError(ValueError):
    """A robot-description file is malformed; the message names the file and the field."""

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source = source
        self.field = field
        self.problem = problem
        super().__init__(f"{source}: field '{field}': {problem}")


class Fields:
    """A view on one mapping of a YAML file that knows its dotted path, for error messages."""

    def __init__(self, data: Any, source: str, path: str = "") -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(source, path or "<root>", f"must be a mapping, got {type(data).__name__}")
        self.data = data
        self.source = source
        self.path = path

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, problem: str) -> ConfigError:
        return ConfigError(self.source, self.name(key), problem)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "is missing")
            return default
        return self.data[key]

    def section(self, key: str, default: Any = _MISSING) -> Fields:
        value = self.raw(key, default)
        return Fields(value, self.source, self.name(key))

    def number(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
    ) -> float:
        value = self.raw(key, default)
        return check_number(value, self.source, self.name(key), minimum, maximum, positive)

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum}, got {value}")
        return value

    def text(self, key: str, default: Any = _MISSING, choices: Sequence[str] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            raise self.error(key, f"must be a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"must be one of {sorted(choices)}, got {value!r}")
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def vector(self, key: str, length: int | None = None, default: Any = _MISSING) -> np.ndarray:
        value = self.raw(key, default)
        return check_vector(value, self.source, self.name(key), length)

    def items(self, key: str, default: Any = _MISSING) -> list[Any]:
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise self.error(key, f"must be a list, got {type(value).__name__}")
        return value


def check_number(
    value: Any,
    source: str,
    field: str,
    minimum: float | None = None,
    maximum: float | None = None,
    positive: bool = False,
) -> float:
    """A finite float within bounds, or a ConfigError naming the field."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(source, field, f"must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(source, field, f"must be finite, got {value!r}")
    if positive and number <= 0.0:
        raise ConfigError(source, field, f"must be > 0, got {number:g}")
    if minimum is not None and number < minimum:
        raise ConfigError(source, field, f"must be >= {minimum:g}, got {number:g}")
    if maximum is not None and number > maximum:
        raise ConfigError(source, field, f"must be <= {maximum:g}, got {number:g}")
    return number


def check_vector(value: Any, source: str, field: str, length: int | None = None) -> np.ndarray:
    """A list of finite numbers (of a given length), as a float array."""
    if not isinstance(value, list | tuple):
        raise ConfigError(source, field, f"must be a list of numbers, got {value!r}")
    if length is not None and len(value) != length:
        raise ConfigError(source, field, f"must have {length} entries, got {len(value)}")
    return np.array(
        [check_number(v, source, f"{field}[{i}]") for i, v in enumerate(value)], dtype=float
    )


def load_yaml(path: str | Path) -> tuple[Fields, str]:
    """Read a YAML file into a Fields view; unreadable or non-mapping files raise ConfigError."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(source, "<file>", f"cannot be read: {exc.strerror}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", f"is not valid YAML: {exc}") from exc
    return Fields(data, source), source


def packaged_config_dir(module_file: str, package: str, kind: str) -> Path:
    """config/<kind> of a package: beside its sources (source tree, pip -e) or in its colcon share dir."""
    source = Path(module_file).resolve().parent.parent / "config" / kind
    if source.is_dir():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(package)) / "config" / kind
    except (ImportError, LookupError):
        return source


def named_file(name_or_path: str | Path, directory: Path, kind: str) -> Path:
    """A path as given (anything with a '/' or a .yaml suffix), or directory/<name>.yaml for a bare name.

    An unknown bare name raises a ConfigError that lists the packaged ones.
    """
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or "/" in text or text.endswith((".yaml", ".yml")):
        return Path(text).expanduser()
    path = directory / f"{text}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in directory.glob("*.yaml"))
        raise ConfigError(text, f"<{kind}>", f"no {kind} '{text}' in {directory}; known: {known}")
    return path

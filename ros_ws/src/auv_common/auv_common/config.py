"""Strict readers for YAML robot descriptions: every error names the file and the field.

Vehicle, mission and scenario files are data, not code. A malformed file must stop start-up
with a message a user can act on ("ibubble.yaml: field 'rigid_body.mass': must be > 0, got -3"),
never a KeyError or a NaN that surfaces minutes into a run.
"""

from __future__ import annotations

import math
import re
import stat
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

_MISSING = object()
MAX_FILE_BYTES = 1 << 20  # 1 MiB: the largest packaged file is ~10 kB; anything bigger is not a description
MAX_MAGNITUDE = 1e12  # no field of any description is this large; 1e308 is a typo or an attack, not a value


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
    if abs(number) > MAX_MAGNITUDE:
        raise ConfigError(source, field, f"magnitude must be <= {MAX_MAGNITUDE:g}, got {number:g}")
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


_YAML_FLOAT = r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)$"


class _HugeInteger:
    """An integer literal too long for Python to read (over its 4300-digit limit): refused by parse_yaml."""

    def __init__(self, text: str) -> None:
        self.digits = len(text)

    def __repr__(self) -> str:
        return f"<an integer of {self.digits} digits>"


class _StrictLoader(yaml.SafeLoader):
    """safe_load that refuses aliases and duplicate keys and reads 1e3 as a number (as ROS does)."""

    def construct_yaml_int(self, node):  # noqa: ANN001, ANN201 - PyYAML's signature
        try:
            return super().construct_yaml_int(node)
        except ValueError:  # "Exceeds the limit (4300 digits)": refused with its field by parse_yaml
            return _HugeInteger(str(node.value))

    def compose_node(self, parent, index):  # noqa: ANN001, ANN201 - PyYAML's signature
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError(None, None, "aliases (*name) are not accepted", event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):  # noqa: ANN001, ANN201
        seen: set = set()
        for key_node, _value in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, list | dict):
                raise yaml.MarkedYAMLError(None, None, "mapping keys must be scalars", key_node.start_mark)
            if key in seen:
                raise yaml.MarkedYAMLError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(_YAML_FLOAT), list("-+0123456789."))
_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _StrictLoader.construct_mapping)
_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)


def integer_digits(value: int) -> int:
    """How many decimal digits an integer has (estimated from its bits past Python's 4300-digit str limit)."""
    bits = abs(value).bit_length()
    return len(str(abs(value))) if bits < 14000 else int(bits * 0.30103) + 1


def _out_of_range_number(data: Any, path: str = "") -> tuple[str, str] | None:
    """(dotted field, problem) of the first number no field can hold: an integer too long to read or
    beyond the float range (every numeric field is used as a double or a 64-bit ROS integer), else None."""
    stack = [(data, path)]
    while stack:
        value, where = stack.pop()
        if isinstance(value, _HugeInteger) or (
                isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1.7976931348623157e308):
            digits = value.digits if isinstance(value, _HugeInteger) else integer_digits(value)
            return where or "<root>", f"an integer of {digits} digits is outside the range of any number field"
        if isinstance(value, Mapping):
            for key, item in value.items():
                if isinstance(key, _HugeInteger | int) and not isinstance(key, bool) and _out_of_range_number(key):
                    return where or "<root>", f"a key {key!r} is an integer outside any range"
                stack.append((item, f"{where}.{key}" if where else str(key)))
        elif isinstance(value, list):
            stack.extend((item, f"{where}[{i}]") for i, item in enumerate(value))
    return None


def read_text_file(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most max_bytes, or ConfigError(<file>).

    The size is checked before reading (and the read is capped), so a huge or endless file
    (/dev/zero) costs nothing; binary or non-UTF-8 content is refused with the offending offset.
    """
    source = str(path)
    try:
        info = Path(path).stat()
    except OSError as exc:
        raise ConfigError(source, "<file>", f"cannot be read: {exc.strerror}") from exc
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(source, "<file>", "is not a regular file")
    if info.st_size > max_bytes:
        raise ConfigError(source, "<file>", f"is {info.st_size} bytes, larger than the {max_bytes}-byte limit")
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise ConfigError(source, "<file>", f"cannot be read: {exc.strerror}") from exc
    if len(data) > max_bytes:
        raise ConfigError(source, "<file>", f"is larger than the {max_bytes}-byte limit")
    nul = data.find(b"\0")
    if nul >= 0:
        raise ConfigError(source, "<file>", f"is binary (NUL byte at offset {nul}), not YAML text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(source, "<file>", f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
                          ) from None


def parse_yaml(text: str, source: str) -> Any:
    """YAML text to data with the strict loader; every failure is a one-line ConfigError(<file>)."""
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(exc.problem or exc.context or "syntax error").split())
        raise ConfigError(source, "<file>", f"is not valid YAML: {problem}{where}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", f"is not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ConfigError(source, "<file>", "is not valid YAML: nested too deeply") from None
    huge = _out_of_range_number(data)
    if huge is not None:
        raise ConfigError(source, *huge)
    return data


def read_mapping(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> tuple[Mapping[str, Any], str]:
    """Read a YAML mapping (raw data, for a schema to validate) and its source name; else ConfigError(<file>).

    Refused before any parsing: files that are not regular files, larger than max_bytes (1 MiB),
    binary (a NUL byte) or not UTF-8. Refused by the parser: invalid YAML, aliases, duplicate
    keys, nesting beyond Python's recursion limit, and a top level that is not a mapping.
    """
    source = str(path)
    data = parse_yaml(read_text_file(path, max_bytes), source)
    if not isinstance(data, Mapping):
        raise ConfigError(source, "<file>", f"must be a YAML mapping, got {type(data).__name__}")
    return data, source


def load_yaml(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> tuple[Fields, str]:
    """read_mapping as a Fields view (ROS parameter files, the bringup's scenario peek)."""
    data, source = read_mapping(path, max_bytes)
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


def is_path_reference(text: str) -> bool:
    """Whether a description's name is a path (a '/' or a .yaml suffix) rather than a packaged name."""
    return "/" in text or text.endswith((".yaml", ".yml"))


def file_reference(text: str | None, base: Path) -> str | None:
    """How a file names another (a scenario its vehicle and mission, a fleet or campaign its scenarios): a
    packaged name stays a name, a path is made absolute (and normal) against `base`, the naming file's folder."""
    if text is None or not is_path_reference(text):
        return text
    return str((Path(base) / Path(text).expanduser()).resolve())


def named_file(name_or_path: str | Path, directory: Path, kind: str) -> Path:
    """The one name-or-path resolver of every description (vehicle, mission, scenario).

    A path as given (a Path, or anything with a '/' or a .yaml suffix; a missing file is reported by
    the loader, naming it), or directory/<name>.yaml for a bare name. An unknown bare name raises a
    ConfigError that lists the packaged ones.
    """
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or is_path_reference(text):
        return Path(text).expanduser()
    path = directory / f"{text}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in directory.glob("*.yaml"))
        raise ConfigError(text, f"<{kind}>", f"no {kind} '{text}' in {directory}; known: {known}")
    return path

"""The one finiteness check of the graph, for rclpy messages and rosbags-decoded messages alike.

Fields are walked generically (rclpy: `get_fields_and_field_types`, rosbags: dataclass fields), so
the live nodes and the offline re-estimation refuse exactly the same messages.
"""

from __future__ import annotations

import array
import dataclasses
import math

import numpy as np

_FIELDS: dict[type, tuple[str, ...]] = {}


def _field_names(cls: type) -> tuple[str, ...]:
    """The message fields of a class (empty for anything that is not a message). Computed once per class."""
    names = _FIELDS.get(cls)
    if names is None:
        getter = getattr(cls, "get_fields_and_field_types", None)
        if callable(getter):
            names = tuple(getter())
        elif dataclasses.is_dataclass(cls):
            names = tuple(f.name for f in dataclasses.fields(cls))
        else:
            names = ()
        _FIELDS[cls] = names
    return names


def _float_array(value: object) -> bool:
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "f"
    return isinstance(value, array.array) and value.typecode in "fd"


def non_finite_fields(msg: object, prefix: str = "") -> list[str]:
    """Dotted names of every float field of a message that is NaN or infinite (recursively)."""
    bad: list[str] = []
    for name in _field_names(type(msg)):
        value = getattr(msg, name)
        if isinstance(value, float):
            if not math.isfinite(value):
                bad.append(f"{prefix}{name}")
        elif _float_array(value):
            if len(value) and not np.all(np.isfinite(value)):
                bad.extend(f"{prefix}{name}[{i}]" for i, v in enumerate(value) if not math.isfinite(v))
        elif isinstance(value, list | tuple):
            for i, item in enumerate(value):
                if isinstance(item, float):
                    if not math.isfinite(item):
                        bad.append(f"{prefix}{name}[{i}]")
                elif _field_names(type(item)):
                    bad.extend(non_finite_fields(item, f"{prefix}{name}[{i}]."))
        elif _field_names(type(value)):
            bad.extend(non_finite_fields(value, f"{prefix}{name}."))
    return bad


def is_finite(msg: object) -> bool:
    """True when no float field of the message is NaN or infinite."""
    return not non_finite_fields(msg)


def non_finite_problem(msg: object) -> str:
    """'' for a finite message, else the refusal reason the lockstep counts ('non-finite a, b, c')."""
    bad = non_finite_fields(msg)
    return f"non-finite {', '.join(bad[:3])}" if bad else ""

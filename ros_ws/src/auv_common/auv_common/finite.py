"""The one finiteness check of the graph, for rclpy messages and rosbags-decoded messages alike.

Fields are walked generically (rclpy: `get_fields_and_field_types`, rosbags: dataclass fields), so
the live nodes and the offline re-estimation refuse exactly the same messages.

Every lockstep input is checked, so the check is on every hop's path: a message class is walked
once into a plan (the dotted paths of its float fields, read by one generated function; its float
arrays; its sequences, checked item by item), and a message the plan finds finite costs a few
microseconds (a sum of the floats and a dot product of each float array: non-finite in, non-finite
out; only when that says non-finite, which a finite but huge message can also give, are the values
looked at one by one). Only a message with a non-finite field is walked field by field, to name them.
"""

from __future__ import annotations

import array
import dataclasses
import math
from collections.abc import Callable
from operator import attrgetter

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


_CHECKS: dict[type, Callable[[object], bool]] = {}


def _plan(msg: object, prefix: str, floats: list[str], arrays: list[str], sequences: list[str]) -> None:
    """The dotted paths of the float fields, float arrays and sequences of `msg`'s class (nested messages
    walked through; a field's kind is fixed by its class, so one instance tells it)."""
    for name in _field_names(type(msg)):
        value = getattr(msg, name)
        path = f"{prefix}{name}"
        if isinstance(value, int | float):  # an int-valued instance of a float field is checked all the same
            floats.append(path)
        elif isinstance(value, np.ndarray | array.array):
            arrays.append(path)
        elif isinstance(value, list | tuple):
            sequences.append(path)
        elif _field_names(type(value)):
            _plan(value, f"{path}.", floats, arrays, sequences)


def _getter(paths: list[str]) -> Callable[[object], tuple]:
    """One function reading the dotted `paths` of a message into a tuple, each nested message read once
    (rclpy fields are properties: a shared prefix read once per message instead of once per path)."""
    lines, names = ["def get(m):"], {"": "m"}
    for path in paths:
        parts = path.split(".")
        for depth in range(1, len(parts)):
            prefix = ".".join(parts[:depth])
            if prefix not in names:
                names[prefix] = f"v{len(names)}"
                lines.append(f"    {names[prefix]} = {names['.'.join(parts[:depth - 1])]}.{parts[depth - 1]}")
    leaves = [f"{names['.'.join(p.split('.')[:-1])]}.{p.split('.')[-1]}" for p in paths]
    lines.append(f"    return ({', '.join(leaves)},)")
    env: dict = {}
    exec("\n".join(lines), env)  # noqa: S102 - generated from the class's own field names
    return env["get"]


def _check_for(msg: object) -> Callable[[object], bool]:
    """The class's finiteness check (True: every float field finite), planned on its first message."""
    cls = type(msg)
    check = _CHECKS.get(cls)
    if check is not None:
        return check
    floats: list[str] = []
    arrays: list[str] = []
    sequences: list[str] = []
    _plan(msg, "", floats, arrays, sequences)
    get_floats = _getter(floats) if floats else None
    get_arrays = [attrgetter(p) for p in arrays]
    get_sequences = [attrgetter(p) for p in sequences]
    isfinite = math.isfinite

    def check(m: object) -> bool:
        if get_floats is not None:
            values = get_floats(m)
            if not isfinite(sum(values)) and not all(map(isfinite, values)):  # a sum overflows only when huge
                return False
        for get in get_arrays:
            values = get(m)
            if isinstance(values, np.ndarray):
                if values.dtype.kind == "f" and values.ndim == 1:
                    # NaN or inf in, NaN or inf out; a finite array whose squares overflow is checked exactly
                    if not isfinite(values.dot(values)) and not np.isfinite(values).all():
                        return False
                elif values.dtype.kind in "fc" and values.size and not np.isfinite(values).all():
                    return False
            elif isinstance(values, array.array):
                if values.typecode in "fd" and not all(map(isfinite, values)):
                    return False
            elif not _check_any(values):
                return False
        for get in get_sequences:
            for item in get(m):
                if isinstance(item, float):
                    if not isfinite(item):
                        return False
                elif _field_names(type(item)) and not _check_for(item)(item):
                    return False
        return True

    _CHECKS[cls] = check
    return check


def _check_any(value: object) -> bool:
    """A field whose kind differs from the planned one's (a hand-made message): the generic walk decides."""
    if isinstance(value, float):
        return math.isfinite(value)
    if _float_array(value):
        return bool(np.all(np.isfinite(value)))
    if isinstance(value, list | tuple):
        return all(_check_any(item) for item in value)
    return not _field_names(type(value)) or not non_finite_fields(value)


def non_finite_fields(msg: object, prefix: str = "") -> list[str]:
    """Dotted names of every float field of a message that is NaN or infinite (recursively)."""
    if _field_names(type(msg)) and _check_for(msg)(msg):
        return []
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

"""Default-valued rclpy messages made without their constructors: `new(Odometry)` equals `Odometry()`.

An rclpy message's constructor calls every nested message's constructor, each taking its keyword
arguments through `kwargs.get` and setting each field through its property; an Odometry costs
about 10 us before a single value is set, and the graph builds a few dozen messages per step. The
function generated here per class makes the same object tree directly (`object.__new__`, every slot
set to a copy of what the class's own constructor gives: a fresh numpy array, array.array or list,
a nested message made the same way, `_check_fields` as the constructor sets it), so a node that
builds a message by `new(cls)` and then sets its fields gets an object equal, field by field and in
representation, to one it built with `cls()` (tests/test_cdr_reader.py).
"""

from __future__ import annotations

import array
from collections.abc import Callable

import numpy as np

_MAKERS: dict[type, Callable[[], object]] = {}


class _Generator:
    def __init__(self) -> None:
        self.env: dict[str, object] = {"new_": object.__new__}
        self.lines: list[str] = []
        self._names = 0

    def constant(self, value: object) -> str:
        self._names += 1
        name = f"K{self._names}"
        self.env[name] = value
        return name

    def local(self) -> str:
        self._names += 1
        return f"v{self._names}"

    def value(self, default: object) -> str:
        """An expression giving a fresh copy of a field's default value."""
        if hasattr(type(default), "get_fields_and_field_types"):
            return self.message(default)
        if isinstance(default, np.ndarray):
            return f"{self.constant(default)}.copy()"
        if isinstance(default, array.array):
            return f"{self.constant(default)}[:]"
        if isinstance(default, list):
            if all(not hasattr(type(item), "get_fields_and_field_types") for item in default):
                return f"{self.constant(default)}[:]"
            return "[" + ", ".join(self.value(item) for item in default) + "]"
        if isinstance(default, bool | int | float | str | bytes):
            return self.constant(default)
        raise TypeError(f"field default of type {type(default).__name__}")

    def message(self, default: object) -> str:
        """Lines making a copy of the message `default` in a local; returns the local's name."""
        cls = type(default)
        local = self.local()
        self.lines.append(f"{local} = new_({self.constant(cls)})")
        self.lines.append(f"{local}._check_fields = {default._check_fields!r}")
        for slot in cls.__slots__:
            if slot != "_check_fields":
                self.lines.append(f"{local}.{slot} = {self.value(getattr(default, slot))}")
        return local


def maker_for(cls: type) -> Callable[[], object]:
    """The generated `() -> message` of an rclpy message class, equal to `cls()`."""
    maker = _MAKERS.get(cls)
    if maker is None:
        gen = _Generator()
        top = gen.message(cls())
        source = "def make():\n" + "".join(f"    {line}\n" for line in gen.lines) + f"    return {top}\n"
        exec(compile(source, f"<message maker {cls.__module__}.{cls.__name__}>", "exec"), gen.env)  # noqa: S102
        maker = _MAKERS[cls] = gen.env["make"]
    return maker


def new(cls: type) -> object:
    """A default-valued message of class `cls` (what `cls()` gives), made without its constructors."""
    maker = _MAKERS.get(cls)
    return (maker or maker_for(cls))()

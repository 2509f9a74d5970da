"""rclpy message objects read from CDR bytes by Python code generated once per message type.

A DDS subscription's typed take (rclpy's `take_message`) builds the Python message in C by calling
the class's constructor for the message and every nested message, then setting each field through
its property: about 35 us for an Odometry, on every hop of a lockstep step. The graph's nodes
instead take the CDR bytes (a raw take) and read them here: for each message class one generated
function unpacks each run of fixed-size fields with one precompiled `struct.Struct` (one per
alignment phase of the run's start, as `auv_common.ros.cdr_writer` packs them) and fills the slots
of objects made without their constructor (`object.__new__`, every slot set, `_check_fields` as the
class's constructor would set it). Fixed numeric arrays become numpy arrays, numeric sequences
`array.array`s of the class's own type codes, the rest lists: the values and types rclpy's
deserialisation gives (tests compare them field by field and with `==` on random messages).

`reader_for` gives None for a type with a field it does not cover (wstring, char); `read` falls back to
rclpy's deserialisation for those, for a big-endian payload and for bytes the generated code cannot
read (a truncated or malformed foreign message), so an error is rclpy's own.
"""

from __future__ import annotations

import array
import struct
import sys
from collections.abc import Callable

import numpy as np

from auv_common.ros.cdr_writer import (
    PRIMITIVES,
    CodeGenerator,
    UnsupportedFieldError,
    _is_string,
    _parse,
    compiled_for,
    message_type,
    run_structs,
)

HEADER = 4  # the encapsulation header before the payload (alignment counts from its end)


def check_fields_default(cls: type) -> bool:
    """What the class's constructor sets `_check_fields` to (ROS_PYTHON_CHECK_FIELDS, read at import)."""
    return getattr(sys.modules[cls.__module__], "ros_python_check_fields", "") == "1"


class _Generator(CodeGenerator):
    """Generates the reader functions of one message class and of every class nested in it."""

    def __init__(self) -> None:
        super().__init__({"new": object.__new__, "np": np, "array": array.array, "from_le": int.from_bytes})

    def function_for(self, cls: type) -> str:
        """The name of the generated `r(buf, pos) -> (message, pos)` of a message class."""
        name = self.done.get(cls)
        if name is not None:
            return name
        name = self.done[cls] = self.name(f"r_{cls.__name__}_")
        body = _Body(self)
        local = body.message("m", cls)
        body.flush()
        self.sources.append(f"def {name}(buf, pos):\n" + "".join(f"    {line}\n" for line in body.lines)
                            + f"    return {local}, pos\n")
        return name


class _Body:
    """Lines of one generated reader; fixed fields gathered into runs unpacked at once."""

    def __init__(self, gen: _Generator) -> None:
        self.gen = gen
        self.lines: list[str] = []
        self.run: list[tuple[str, int]] = []
        self.targets: list[str] = []

    def flush(self) -> None:
        if not self.run:
            return
        structs = self.gen.constant("R", run_structs(self.run, "unpack_from"))
        values = self.gen.name("u")
        self.lines += [f"up, n = {structs}[pos & 7]", f"{values} = up(buf, pos + {HEADER})", "pos += n"]
        self.lines += [f"{target} = {values}[{i}]" for i, target in enumerate(self.targets) if target]
        self.run, self.targets = [], []

    def pad(self, align: int) -> None:
        if align > 1:
            self.lines.append(f"pos += -pos & {align - 1}")

    def message(self, local: str, cls: type) -> str:
        """Lines making an instance of `cls` in `local` and reading its fields; returns `local`."""
        cls_name = self.gen.constant("C", cls)
        slots = [s for s in cls.__slots__ if s != "_check_fields"]
        fields = cls.get_fields_and_field_types()
        if [f"_{f}" for f in fields] != slots:
            raise UnsupportedFieldError(f"{cls.__name__}: slots {cls.__slots__} are not its fields")
        self.lines += [f"{local} = new({cls_name})", f"{local}._check_fields = {check_fields_default(cls)}"]
        if not fields:  # an empty message is one uint8
            self.run.append(("B", 1))
            self.targets.append("")
            return local
        default = cls()
        for field, field_type in fields.items():
            self.field(f"{local}._{field}", field_type, getattr(default, field))
        return local

    def string_lines(self, target: str) -> list[str]:
        return ["pos += -pos & 3", f"n = from_le(buf[pos + {HEADER}:pos + {HEADER + 4}], 'little')",
                f"{target} = buf[pos + {HEADER + 4}:pos + {HEADER + 3} + n].decode()", "pos += 4 + n"]

    def field(self, target: str, field_type: str, default: object) -> None:
        kind, element, count = _parse(field_type)
        if element in ("wstring", "char", "long double") or element.startswith("wstring<"):
            raise UnsupportedFieldError(f"field type {field_type!r}")
        primitive = PRIMITIVES.get(element)
        if kind == "one":
            if primitive is not None:
                code, size, _ = primitive
                self.run.append((code, size))
                self.targets.append(target)
            elif _is_string(element):
                self.flush()
                self.lines += self.string_lines(target)
            else:
                nested = self.gen.name("v")
                self.message(nested, message_type(element))
                self.lines.append(f"{target} = {nested}")
            return
        self.flush()
        if kind == "sequence":
            self.pad(4)
            length = self.gen.name("k")
            self.lines += [f"{length} = from_le(buf[pos + {HEADER}:pos + {HEADER + 4}], 'little')", "pos += 4"]
        else:
            length = str(count)
        if primitive is not None and isinstance(default, np.ndarray | array.array):
            code, size, dtype = primitive
            if size > 1:
                if kind == "sequence":
                    self.lines += [f"if {length}:", f"    pos += -pos & {size - 1}"]
                else:
                    self.pad(size)
            if isinstance(default, np.ndarray):
                native = self.gen.constant("D", default.dtype)
                self.lines += [f"{target} = np.frombuffer(buf, {native}, {length}, pos + {HEADER}).copy()"]
            else:
                typecode = self.gen.constant("T", default.typecode)
                self.lines += [f"{target} = array({typecode}, buf[pos + {HEADER}:pos + {HEADER} + {length} * {size}])"]
                if default.itemsize != size:
                    raise UnsupportedFieldError(f"{field_type}: array item size {default.itemsize} is not {size}")
            self.lines += [f"pos += {length} * {size}"]
            return
        if not isinstance(default, list):
            raise UnsupportedFieldError(f"{field_type}: default {type(default).__name__}")
        items = self.gen.name("l")
        self.lines += [f"{items} = []"]
        if primitive is not None:  # bool / octet: one byte each
            code = primitive[0]
            unpack = self.gen.constant("B", _bytes_unpacker(code))
            self.lines += [f"{items} = {unpack}(buf[pos + {HEADER}:pos + {HEADER} + {length}])", f"pos += {length}"]
        elif _is_string(element):
            item = self.gen.name("t")
            self.lines += [f"for _ in range({length}):"]
            self.lines += [f"    {line}" for line in self.string_lines(item)]
            self.lines += [f"    {items}.append({item})"]
        else:
            function = self.gen.function_for(message_type(element))
            item = self.gen.name("e")
            self.lines += [f"for _ in range({length}):", f"    {item}, pos = {function}(buf, pos)",
                           f"    {items}.append({item})"]
        self.lines += [f"{target} = {items}"]


def _bytes_unpacker(code: str) -> Callable[[bytes], list]:
    """bool ('?') or octet ('c') elements of a byte string, as rclpy gives them."""
    if code == "?":
        return lambda data: [b != 0 for b in data]
    return lambda data: [bytes((b,)) for b in data]


_READERS: dict[type, Callable[[bytes], object] | None] = {}


def reader_for(cls: type) -> Callable[[bytes], object] | None:
    """The generated reader of an rclpy message class: little-endian CDR bytes -> message (None: not covered)."""
    return compiled_for(_READERS, cls, _Generator, lambda top: f"\ndef run(buf):\n    return {top}(buf, 0)[0]\n",
                        "cdr reader")


def read(data: bytes, cls: type) -> object:
    """The message of CDR `data` (with its encapsulation header), as rclpy's deserialisation gives it."""
    reader = _READERS.get(cls, False)
    if reader is False:
        reader = reader_for(cls)
    if reader is not None and len(data) >= HEADER and data[1] == 1:
        try:
            return reader(data)
        except (struct.error, ValueError, IndexError, UnicodeDecodeError):
            pass  # malformed: rclpy's deserialisation says why
    from rclpy.serialization import deserialize_message

    return deserialize_message(data, cls)

"""Canonical CDR bytes of an rclpy message, written by Python code generated once per message type.

The recorder stores every message in canonical CDR (little endian, padding zeroed, no trailing
bytes: `auv_common.cdr_canonical`). On the in-process bus a raw subscriber (the recorder) used to
get `rclpy.serialization.serialize_message(msg)` and then walk the bytes again to zero the
padding: about 20 messages a step, each paying rclpy's conversion of the whole Python object into
C structures and the walk. This module writes the canonical bytes directly: for each message class
it generates one function from the class's own field table (`get_fields_and_field_types`), which
reads the fields and packs each run of fixed-size fields with one precompiled `struct.Struct`
(one per alignment phase of the run's start, so padding is known without a walk), numeric arrays
with `tobytes()`. Nothing about a particular type is written by hand, so any standard message the
graph publishes gets a writer, and tests compare it byte for byte with
`canonical_cdr(serialize_message(msg))` on random field values of every recorded type.

A type with a field the writer does not cover (wstring) gets `None` from `writer_for`; callers
then fall back to rclpy's serializer and the walk.
"""

from __future__ import annotations

import array
import importlib
import struct
import sys
from collections.abc import Callable

import numpy as np

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian, no options
_ZEROS = tuple(bytes(n) for n in range(8))
# rosidl primitive name -> (struct code, size, numpy dtype of its arrays)
PRIMITIVES = {
    "boolean": ("?", 1, None), "octet": ("c", 1, None), "char": ("B", 1, None),
    "uint8": ("B", 1, "<u1"), "int8": ("b", 1, "<i1"),
    "uint16": ("H", 2, "<u2"), "int16": ("h", 2, "<i2"),
    "uint32": ("I", 4, "<u4"), "int32": ("i", 4, "<i4"), "float": ("f", 4, "<f4"),
    "uint64": ("Q", 8, "<u8"), "int64": ("q", 8, "<i8"), "double": ("d", 8, "<f8"),
}
_LITTLE = sys.byteorder == "little"


class UnsupportedFieldError(ValueError):
    """A field type the generated writer does not cover (wstring, long double)."""


def message_type(name: str) -> type:
    """'geometry_msgs/Pose' or 'geometry_msgs/msg/Pose' -> the rclpy class."""
    parts = name.split("/")
    return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[-1])


def _parse(field_type: str) -> tuple[str, str, int | None]:
    """rosidl field type -> (kind, element type, count): kind 'one', 'array' (fixed count) or 'sequence'."""
    if field_type.startswith("sequence<"):
        inner = field_type[len("sequence<"):-1].split(",")[0].strip()
        return "sequence", inner, None
    if field_type.endswith("]") and "[" in field_type:
        inner, _, count = field_type[:-1].rpartition("[")
        return "array", inner, int(count)
    return "one", field_type, None


def _is_string(element: str) -> bool:
    return element == "string" or element.startswith("string<")


def numeric_bytes(value: object, dtype: str, count: int | None) -> bytes:
    """The little-endian bytes of a numeric array field (numpy array, array.array or a sequence)."""
    kind = np.dtype(dtype)
    same_array = isinstance(value, np.ndarray) and value.dtype == kind
    same_buffer = (_LITTLE and isinstance(value, array.array) and value.itemsize == kind.itemsize
                   and value.typecode in _TYPECODES[dtype])
    data = value.tobytes() if same_array or same_buffer else np.asarray(value, dtype=dtype).tobytes()
    if count is not None and len(data) != count * kind.itemsize:
        raise ValueError(f"array of {len(data) // kind.itemsize} elements where {count} are required")
    return data


_TYPECODES = {"<u1": "B", "<i1": "b", "<u2": "H", "<i2": "h", "<u4": "IL", "<i4": "il", "<f4": "f",
              "<u8": "QL", "<i8": "ql", "<f8": "d"}


def run_structs(items: list[tuple[str, int]], method: str) -> tuple:
    """For a run of fixed fields [(code, align)], one (Struct.<method>, size) per start phase 0..7: the
    run's padding depends only on where it starts modulo 8 (method: 'pack' here, 'unpack_from' for
    the reader)."""
    out = []
    for phase in range(8):
        fmt, offset = "<", phase
        for code, align in items:
            gap = -offset % align
            fmt += "x" * gap + code
            offset += gap + align
        s = struct.Struct(fmt)
        out.append((getattr(s, method), s.size))
    return tuple(out)


class CodeGenerator:
    """Names, constants and sources of the functions generated for one message class (writer, reader)."""

    def __init__(self, env: dict[str, object]) -> None:
        self.env = dict(env)
        self.sources: list[str] = []
        self.done: dict[type, str] = {}
        self._names = 0

    def name(self, prefix: str) -> str:
        self._names += 1
        return f"{prefix}{self._names}"

    def constant(self, prefix: str, value: object) -> str:
        name = self.name(prefix)
        self.env[name] = value
        return name

    def function_for(self, cls: type) -> str:
        raise NotImplementedError


def compiled_for(cache: dict, cls: type, generator: Callable[[], CodeGenerator], entry: Callable[[str], str],
                 label: str) -> Callable | None:
    """The generated function of `cls`, made once and cached (None: a field the generator cannot cover).
    `entry(top)` is the source of the public function `run` calling the class's top function."""
    if cls in cache:
        return cache[cls]
    gen = generator()
    try:
        top = gen.function_for(cls)
    except UnsupportedFieldError:
        cache[cls] = None
        return None
    source = "\n".join(gen.sources) + entry(top)
    env = dict(gen.env)
    exec(compile(source, f"<{label} {cls.__module__}.{cls.__name__}>", "exec"), env)  # noqa: S102 - our own code
    function = env["run"]
    function.source = source  # for reading what was generated
    cache[cls] = function
    return function


class _Generator(CodeGenerator):
    """Generates the writer functions of one message class and of every class nested in it."""

    def __init__(self) -> None:
        super().__init__({"numeric_bytes": numeric_bytes, "ZEROS": _ZEROS, "ENCAPSULATION": ENCAPSULATION})

    def function_for(self, cls: type) -> str:
        """The name of the generated `w(m, parts, pos) -> pos` of a message class."""
        name = self.done.get(cls)
        if name is not None:
            return name
        name = self.done[cls] = self.name(f"w_{cls.__name__}_")
        body = _Body(self)
        fields = cls.get_fields_and_field_types()
        if not fields:  # an empty message is one uint8
            body.fixed("B", 1, "0")
        for field, field_type in fields.items():
            body.field(f"m.{field}", field_type)
        body.flush()
        self.sources.append(f"def {name}(m, parts, pos):\n" + "".join(f"    {line}\n" for line in body.lines)
                            + "    return pos\n")
        return name


class _Body:
    """The lines of one generated function; fixed fields are gathered into runs packed at once."""

    def __init__(self, gen: _Generator) -> None:
        self.gen = gen
        self.lines: list[str] = []
        self.run: list[tuple[str, int]] = []
        self.args: list[str] = []

    def fixed(self, code: str, align: int, expr: str) -> None:
        self.run.append((code, align))
        self.args.append(expr)

    def flush(self) -> None:
        if not self.run:
            return
        structs = self.gen.constant("R", run_structs(self.run, "pack"))
        self.lines += [f"pk, n = {structs}[pos & 7]", f"parts.append(pk({', '.join(self.args)}))", "pos += n"]
        self.run, self.args = [], []

    def pad(self, align: int) -> None:
        if align > 1:
            self.lines += [f"g = -pos & {align - 1}", "if g:", "    parts.append(ZEROS[g])", "    pos += g"]

    def string(self, expr: str) -> None:
        self.flush()
        self.pad(4)
        self.lines += [f"b = {expr}.encode()", "parts.append((len(b) + 1).to_bytes(4, 'little'))",
                       "parts.append(b)", "parts.append(b'\\x00')", "pos += len(b) + 5"]

    def field(self, expr: str, field_type: str) -> None:
        kind, element, count = _parse(field_type)
        if element in ("wstring", "long double") or element.startswith("wstring<"):
            raise UnsupportedFieldError(f"field type {field_type!r}")
        primitive = PRIMITIVES.get(element)
        if kind == "one":
            if primitive is not None:
                code, size, _ = primitive
                self.fixed(code, size, f"ord({expr})" if element == "char" else expr)
            elif _is_string(element):
                self.string(expr)
            else:
                self.nested(expr, message_type(element))
            return
        if kind == "sequence":
            self.flush()
            self.pad(4)
            local = self.gen.name("s")
            self.lines += [f"{local} = {expr}", f"parts.append(len({local}).to_bytes(4, 'little'))", "pos += 4"]
            expr = local
        if primitive is not None:
            code, size, dtype = primitive
            if dtype is None:  # bool / octet / char: one byte each
                self.flush()
                convert = {"boolean": "bytes(1 if v else 0 for v in {0})", "octet": "b''.join({0})",
                           "char": "bytes(ord(v) if isinstance(v, str) else v for v in {0})"}[element]
                data = self.gen.name("d")
                self.lines += [f"{data} = {convert.format(expr)}"]
                if count is not None:
                    self.lines += [f"if len({data}) != {count}:",
                                   f"    raise ValueError('{expr}: {count} elements required')"]
                self.lines += [f"parts.append({data})", f"pos += len({data})"]
                return
            self.flush()
            data = self.gen.name("d")
            self.lines += [f"{data} = numeric_bytes({expr}, {dtype!r}, {count!r})"]
            if kind == "sequence":  # an empty sequence has no padding after its count
                if size > 1:
                    self.lines += [f"if {data}:"]
                    self.lines += [f"    {line}" for line in self._pad_lines(size)]
            else:
                self.pad(size)
            self.lines += [f"parts.append({data})", f"pos += len({data})"]
            return
        self.flush()
        item = self.gen.name("i")
        if count is not None:
            self.lines += [f"if len({expr}) != {count}:", f"    raise ValueError('{expr}: {count} elements required')"]
        inner = _Body(self.gen)  # the element's fields written inline in the loop (no call per element)
        if _is_string(element):
            inner.string(item)
        else:
            inner.nested(item, message_type(element))
            inner.flush()
        self.lines += [f"for {item} in {expr}:"]
        self.lines += [f"    {line}" for line in inner.lines]

    def _pad_lines(self, align: int) -> list[str]:
        if align <= 1:
            return []
        return [f"g = -pos & {align - 1}", "if g:", "    parts.append(ZEROS[g])", "    pos += g"]

    def nested(self, expr: str, cls: type) -> None:
        """A nested message: its fields inlined (through a local, read once)."""
        fields = cls.get_fields_and_field_types()
        if not fields:
            self.fixed("B", 1, "0")
            return
        local = self.gen.name("v")
        self.lines.append(f"{local} = {expr}")  # read before the open run is packed: no side effects
        for field, field_type in fields.items():
            self.field(f"{local}.{field}", field_type)


_WRITERS: dict[type, Callable[[object], bytes] | None] = {}


def writer_for(cls: type) -> Callable[[object], bytes] | None:
    """The canonical-CDR writer of an rclpy message class (None: a field it cannot write)."""
    return compiled_for(_WRITERS, cls, _Generator, lambda top: (
        f"\ndef run(m):\n    parts = [ENCAPSULATION]\n    {top}(m, parts, 0)\n    return b''.join(parts)\n"),
        "cdr writer")


def canonical_bytes(msg: object) -> bytes:
    """Canonical CDR of any rclpy message: the generated writer, else rclpy's serializer and the walk."""
    writer = _WRITERS.get(type(msg), False)
    if writer is False:
        writer = writer_for(type(msg))
    if writer is not None:
        return writer(msg)
    return _fallback(msg)


def _fallback(msg: object) -> bytes:
    from rclpy.serialization import serialize_message
    from rosbags.typesys import Stores, get_typestore

    from auv_common.cdr_canonical import canonical_cdr, compile_plan

    cls = type(msg)
    name = f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"
    plan = compile_plan(get_typestore(Stores.ROS2_JAZZY), name)
    data = serialize_message(msg)
    return canonical_cdr(plan, data) if plan is not None else data

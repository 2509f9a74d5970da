"""Canonical CDR bytes of a message without decoding it: alignment padding zeroed, trailing bytes cut.

The DDS serializer leaves whatever was in its buffer in the alignment padding (and may pad the
payload's end), so two equal messages can arrive as different bytes. The recorder needs one byte
form per message value for same-seed bags to be identical. Decoding and re-encoding gives that
form but costs about 0.25 ms per message in pure Python; this walks the payload with a plan
compiled once per type (from the `rosbags` type store's field definitions), zeroes each padding
gap and stops at the last field, which gives the same bytes as the `rosbags` round trip (tested
on every byte of every recorded type) at a few microseconds per message.

Types the plan cannot describe (wide strings) return None from `compile_plan`; the caller then
falls back to the round trip.
"""

from __future__ import annotations

from rosbags.typesys.store import Typestore

# Plan operations. Alignment is relative to the first byte after the 4-byte encapsulation header.
FIXED = 0  # (FIXED, align, size): primitives (merged when consecutive and of one alignment)
STRING = 1  # (STRING,): uint32 length (with the terminating NUL), then the bytes
REPEAT = 2  # (REPEAT, count or -1 for a sequence, element plan)
PRIMITIVE_SEQUENCE = 3  # (PRIMITIVE_SEQUENCE, element size, element alignment): uint32 count, then the elements
BOOLS = 4  # (BOOLS, count): bytes written as 0 or 1 (any non-zero byte is true, as a decoder reads it)

PRIMITIVE_SIZES = {
    "bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1,
    "int16": 2, "uint16": 2,
    "int32": 4, "uint32": 4, "float32": 4,
    "int64": 8, "uint64": 8, "float64": 8,
}
HEADER_SIZE = 4
_ZEROS = bytes(8)


class UnsupportedTypeError(ValueError):
    """A field the plan cannot walk (wstring); the caller decodes and re-encodes instead."""


def _fixed(plan: list, align: int, size: int) -> None:
    """Append a primitive run, merged into the previous one when no padding can fall between them."""
    if plan and plan[-1][0] == FIXED and plan[-1][1] >= align and plan[-1][2] % align == 0:
        plan[-1] = (FIXED, plan[-1][1], plan[-1][2] + size)
    else:
        plan.append((FIXED, align, size))


def _element_plan(typestore: Typestore, node: tuple) -> list:
    kind, desc = node
    plan: list = []
    if kind == 1:  # BASE
        name = desc[0]
        if name == "string":
            plan.append((STRING,))
        elif name == "bool":
            plan.append((BOOLS, 1))
        elif name in PRIMITIVE_SIZES:
            size = PRIMITIVE_SIZES[name]
            _fixed(plan, size, size)
        else:
            raise UnsupportedTypeError(f"field type {name!r}")
    elif kind == 2:  # NAME: a nested message, inlined
        plan.extend(_message_plan(typestore, desc))
    elif kind in (3, 4):  # ARRAY (fixed count) / SEQUENCE (uint32 count first)
        element, count = desc
        inner = _element_plan(typestore, element)
        if inner == [(BOOLS, 1)] and kind == 3:
            plan.append((BOOLS, count))
        elif kind == 4:
            if len(inner) == 1 and inner[0][0] == FIXED:
                plan.append((PRIMITIVE_SEQUENCE, inner[0][2], inner[0][1]))
            else:
                plan.append((REPEAT, -1, tuple(inner)))
        elif len(inner) == 1 and inner[0][0] == FIXED:
            _fixed(plan, inner[0][1], inner[0][2] * count)
        else:
            plan.append((REPEAT, count, tuple(inner)))
    else:
        raise UnsupportedTypeError(f"node type {kind!r}")
    return plan


def _message_plan(typestore: Typestore, type_name: str) -> list:
    fields = typestore.fielddefs[type_name][1]
    plan: list = []
    if not fields:  # an empty message is serialised as one uint8
        _fixed(plan, 1, 1)
    for _name, node in fields:
        for op in _element_plan(typestore, node):
            if op[0] == FIXED:
                _fixed(plan, op[1], op[2])
            else:
                plan.append(op)
    return plan


def compile_plan(typestore: Typestore, type_name: str) -> tuple | None:
    """The walk plan of a message type, or None when the type has a field the walk cannot follow."""
    try:
        return tuple(_message_plan(typestore, type_name))
    except UnsupportedTypeError:
        return None


def _pad(buf: bytearray, pos: int, align: int) -> int:
    gap = -(pos - HEADER_SIZE) % align
    if gap:
        buf[pos:pos + gap] = _ZEROS[:gap]
    return pos + gap


def _walk(plan: tuple, buf: bytearray, pos: int, order: str) -> int:
    for op in plan:
        kind = op[0]
        if kind == FIXED:
            pos = _pad(buf, pos, op[1]) + op[2]
        elif kind == STRING:
            pos = _pad(buf, pos, 4)
            pos += 4 + int.from_bytes(buf[pos:pos + 4], order)
        elif kind == BOOLS:
            for i in range(pos, pos + op[1]):
                if buf[i] > 1:
                    buf[i] = 1
            pos += op[1]
        elif kind == PRIMITIVE_SEQUENCE:
            pos = _pad(buf, pos, 4)
            count = int.from_bytes(buf[pos:pos + 4], order)
            pos += 4
            if count:
                pos = _pad(buf, pos, op[2]) + count * op[1]
        else:  # REPEAT
            count, inner = op[1], op[2]
            if count < 0:
                pos = _pad(buf, pos, 4)
                count = int.from_bytes(buf[pos:pos + 4], order)
                pos += 4
            for _ in range(count):
                pos = _walk(inner, buf, pos, order)
        if pos > len(buf):
            raise ValueError(f"CDR payload of {len(buf)} bytes ends inside a field (at byte {pos})")
    return pos


def canonical_cdr(plan: tuple, data: bytes) -> bytes:
    """`data` (CDR with its encapsulation header) with zeroed padding, zero options and no trailing bytes.

    ValueError when the payload is shorter than its own fields say (a truncated or foreign message).
    """
    if len(data) < HEADER_SIZE:
        raise ValueError(f"CDR payload of {len(data)} bytes has no encapsulation header")
    buf = bytearray(data)
    buf[2:4] = b"\x00\x00"
    end = _walk(plan, buf, HEADER_SIZE, "little" if buf[1] & 1 else "big")
    del buf[end:]
    return bytes(buf)

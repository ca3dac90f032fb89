"""Read chosen fields of ROS 2 CDR messages straight from their bytes (no ROS, numpy only).

A ROS 2 message on the wire (and in a rosbag2 bag) is XCDR1: a 4-byte encapsulation header
(``00 01 00 00`` for little-endian CDR), then the fields in declaration order, each primitive
aligned to its size *relative to the payload start* (byte 4), strings as a uint32 length
(the NUL included) followed by the bytes, sequences as a uint32 count followed by the
elements. :data:`SCHEMAS` describes the driver types the pcrc extractors read.

:func:`decode` decodes many messages of one type at once. It walks one message as a
*template* and records where every numeric value sits; every other message of the same length
whose layout bytes (the CDR header, string lengths and contents, sequence counts) equal the
template's has the same layout, so its values are gathered with numpy at the template's offsets, for the whole group
at once (padding and trailing bytes may differ: writers such as Fast CDR leave them unset).
Messages that match no template are walked one by one. A malformed message
(truncated, a length or count past its end, a string without its NUL, an unknown
encapsulation) is reported with its reason, never raised past the caller.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "SCHEMAS",
    "CdrError",
    "Decoded",
    "Group",
    "Schema",
    "decode",
    "read",
    "walk",
]

#: primitive name -> (numpy little-endian dtype, size = alignment)
_PRIMITIVES: dict[str, tuple[str, int]] = {
    "bool": ("u1", 1),
    "byte": ("u1", 1),
    "uint8": ("u1", 1),
    "int8": ("i1", 1),
    "uint16": ("<u2", 2),
    "int16": ("<i2", 2),
    "uint32": ("<u4", 4),
    "int32": ("<i4", 4),
    "float32": ("<f4", 4),
    "uint64": ("<u8", 8),
    "int64": ("<i8", 8),
    "float64": ("<f8", 8),
}

#: A field's type: a primitive name, ``"string"``, a nested struct (field list), a sequence
#: ``("seq", element)`` or a fixed array ``("array", element, n)`` (elements primitive,
#: string, or a struct: element ``i``'s fields are then named ``path[i].field``).
FieldType = str | tuple[Any, ...]
#: A struct: its fields in declaration order.
Schema = tuple[tuple[str, FieldType], ...]

_TIME: Schema = (("sec", "int32"), ("nanosec", "uint32"))
_HEADER: Schema = (("stamp", _TIME), ("frame_id", "string"))
_VEC3: Schema = (("x", "float64"), ("y", "float64"), ("z", "float64"))
_QUAT: Schema = (("x", "float64"), ("y", "float64"), ("z", "float64"), ("w", "float64"))
_POSE: Schema = (("position", _VEC3), ("orientation", _QUAT))
_TWIST: Schema = (("linear", _VEC3), ("angular", _VEC3))

#: The message types pcrc decodes itself (ROS 2 Jazzy definitions; a test checks them
#: against rosbags' type store).
SCHEMAS: dict[str, Schema] = {
    "sensor_msgs/msg/JointState": (
        ("header", _HEADER),
        ("name", ("seq", "string")),
        ("position", ("seq", "float64")),
        ("velocity", ("seq", "float64")),
        ("effort", ("seq", "float64")),
    ),
    "geometry_msgs/msg/PoseStamped": (("header", _HEADER), ("pose", _POSE)),
    "geometry_msgs/msg/WrenchStamped": (
        ("header", _HEADER),
        ("wrench", (("force", _VEC3), ("torque", _VEC3))),
    ),
    "sensor_msgs/msg/Joy": (
        ("header", _HEADER),
        ("axes", ("seq", "float32")),
        ("buttons", ("seq", "int32")),
    ),
    "nav_msgs/msg/Odometry": (
        ("header", _HEADER),
        ("child_frame_id", "string"),
        ("pose", (("pose", _POSE), ("covariance", ("array", "float64", 36)))),
        ("twist", (("twist", _TWIST), ("covariance", ("array", "float64", 36)))),
    ),
    "sensor_msgs/msg/Range": (
        ("header", _HEADER),
        ("radiation_type", "uint8"),
        ("field_of_view", "float32"),
        ("min_range", "float32"),
        ("max_range", "float32"),
        ("range", "float32"),
        ("variance", "float32"),
    ),
    "sensor_msgs/msg/Image": (
        ("header", _HEADER),
        ("height", "uint32"),
        ("width", "uint32"),
        ("encoding", "string"),
        ("is_bigendian", "uint8"),
        ("step", "uint32"),
        ("data", ("seq", "uint8")),
    ),
    # MultiArrayLayout.dim is a sequence of structs: decoded here only when empty (as every
    # pcrc publisher sends it); otherwise the caller falls back to the full decoder.
    "std_msgs/msg/Float64MultiArray": (
        ("layout", (("dim", ("seq", "empty")), ("data_offset", "uint32"))),
        ("data", ("seq", "float64")),
    ),
    "std_msgs/msg/Bool": (("data", "bool"),),
    "diagnostic_msgs/msg/DiagnosticArray": (
        ("header", _HEADER),
        (
            "status",
            (
                "seq",
                (
                    ("level", "byte"),
                    ("name", "string"),
                    ("message", "string"),
                    ("hardware_id", "string"),
                    ("values", ("seq", (("key", "string"), ("value", "string")))),
                ),
            ),
        ),
    ),
}
_LE = b"\x00\x01"  # CDR_LE encapsulation (options bytes follow and are ignored)
_U32 = struct.Struct("<I")


class CdrError(ValueError):
    """A message is not valid CDR for its type; ``reason`` is a short countable label."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


class UnsupportedError(Exception):
    """The message is valid but outside what this reader handles (big-endian, struct
    sequences): the caller uses the full decoder."""


@dataclass
class _Layout:
    """Where the values of one walked message are: numeric leaves as (offset, dtype, count),
    strings and string sequences as their decoded text."""

    end: int
    numbers: dict[str, tuple[int, str, int]] = field(default_factory=dict)
    strings: dict[str, str | tuple[str, ...]] = field(default_factory=dict)
    #: (start, length) of the bytes that fix the layout: the CDR header, string lengths and
    #: contents, sequence counts (not values, nor padding, which writers may leave unset)
    structure: list[tuple[int, int]] = field(default_factory=list)


def _string(buf: bytes, pos: int, end: int, path: str, out: _Layout) -> tuple[str, int]:
    if pos + 4 > end:
        raise CdrError("truncated", f"{path}: string length at byte {pos} past the end {end}")
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    if n == 0:
        raise CdrError("bad_string", f"{path}: string of length 0 (no NUL) at byte {pos - 4}")
    if pos + n > end:
        raise CdrError("truncated", f"{path}: string of {n} bytes at byte {pos} past the end")
    if buf[pos + n - 1] != 0:
        raise CdrError("bad_string", f"{path}: string at byte {pos} is not NUL-terminated")
    try:
        text = bytes(buf[pos : pos + n - 1]).decode("utf-8")
    except UnicodeDecodeError:
        raise CdrError("bad_string", f"{path}: string at byte {pos} is not UTF-8") from None
    out.structure.append((pos - 4, 4 + n))
    return text, pos + n


def _align(pos: int, base: int, size: int) -> int:
    return base + ((pos - base + size - 1) // size) * size


def _walk(
    buf: bytes, pos: int, end: int, base: int, schema: Schema, prefix: str, out: _Layout
) -> int:
    for name, ftype in schema:
        path = f"{prefix}{name}"
        if isinstance(ftype, str):
            if ftype == "string":
                pos = _align(pos, base, 4)
                out.strings[path], pos = _string(buf, pos, end, path, out)
                continue
            dtype, size = _PRIMITIVES[ftype]
            pos = _align(pos, base, size)
            if pos + size > end:
                raise CdrError("truncated", f"{path}: {ftype} at byte {pos} past the end {end}")
            out.numbers[path] = (pos, dtype, 1)
            pos += size
        elif ftype and isinstance(ftype[0], tuple):  # a nested struct
            pos = _walk(buf, pos, end, base, ftype, f"{path}.", out)
        else:
            kind, elem = ftype[0], ftype[1]
            if kind == "seq":
                pos = _align(pos, base, 4)
                if pos + 4 > end:
                    raise CdrError("truncated", f"{path}: sequence count at byte {pos} past end")
                (count,) = _U32.unpack_from(buf, pos)
                out.structure.append((pos, 4))
                pos += 4
            else:
                count = int(ftype[2])
            if elem == "empty":
                if count:
                    raise UnsupportedError(f"{path}: a non-empty sequence of structs")
                continue
            if isinstance(elem, tuple):  # a sequence or array of structs
                if count > end - pos:  # every element takes at least one byte
                    raise CdrError(
                        "truncated", f"{path}: {count} elements at byte {pos} past the end {end}"
                    )
                for i in range(count):
                    pos = _walk(buf, pos, end, base, elem, f"{path}[{i}].", out)
                continue
            if elem == "string":
                texts = []
                for i in range(count):
                    pos = _align(pos, base, 4)
                    text, pos = _string(buf, pos, end, f"{path}[{i}]", out)
                    texts.append(text)
                out.strings[path] = tuple(texts)
                continue
            dtype, size = _PRIMITIVES[str(elem)]
            if count:
                pos = _align(pos, base, size)
            if pos + count * size > end:
                raise CdrError(
                    "truncated", f"{path}: {count} x {elem} at byte {pos} past the end {end}"
                )
            out.numbers[path] = (pos, dtype, count)
            pos += count * size
    return pos


def walk(buf: bytes, start: int, end: int, schema: Schema) -> _Layout:
    """The layout of the message in ``buf[start:end]`` (its encapsulation header included)."""
    if end - start < 4:
        raise CdrError("truncated", f"{end - start} bytes, shorter than the CDR header")
    head = bytes(buf[start : start + 2])
    if head != _LE:
        if head == b"\x00\x00":
            raise UnsupportedError("big-endian CDR")
        raise CdrError("bad_encapsulation", f"encapsulation {head.hex()} is not CDR")
    out = _Layout(end=0, structure=[(start, 2)])
    out.end = _walk(buf, start + 4, end, start + 4, schema, "", out)
    return out


def read(buf: bytes, start: int, end: int, schema: Schema) -> dict[str, Any]:
    """Every field of the one message in ``buf[start:end]`` by its dotted path (``status[0].
    values[3].key``): strings as ``str`` (a tuple for a string sequence), numbers as a tuple
    (one value for a primitive field). For messages whose strings differ from one to the
    next, which :func:`decode` could not group; raises CdrError or UnsupportedError."""
    lay = walk(buf, start, end, schema)
    out: dict[str, Any] = dict(lay.strings)
    for path, (off, dtype, count) in lay.numbers.items():
        out[path] = struct.unpack_from(f"<{count}{_STRUCT[dtype]}", buf, off)
    return out


#: numpy dtype -> struct format character
_STRUCT = {
    "u1": "B",
    "i1": "b",
    "<u2": "H",
    "<i2": "h",
    "<u4": "I",
    "<i4": "i",
    "<f4": "f",
    "<u8": "Q",
    "<i8": "q",
    "<f8": "d",
}


@dataclass
class Group:
    """Messages of one layout: their indices in the input, each numeric field as an array
    with one row per message (``count`` columns), and the strings they share."""

    index: NDArray[np.int64]
    numbers: dict[str, np.ndarray]
    strings: Mapping[str, str | tuple[str, ...]]


@dataclass
class Decoded:
    """The outcome of :func:`decode`: groups of decoded messages, messages the caller must
    decode fully (``fallback``), and rejected ones with their reasons (``errors``)."""

    groups: list[Group]
    fallback: list[int]
    errors: list[tuple[int, str, str]]

    @property
    def count(self) -> int:
        """How many messages were decoded here."""
        return sum(len(g.index) for g in self.groups)


def _gather(data: NDArray[np.uint8], starts: NDArray[np.int64], length: int) -> NDArray[np.uint8]:
    """Rows ``data[s : s + length]`` for every start ``s``."""
    rows: NDArray[np.uint8] = data[starts[:, None] + np.arange(length, dtype=np.int64)]
    return rows


def decode(
    data: bytes,
    starts: Sequence[int] | NDArray[np.int64],
    ends: Sequence[int] | NDArray[np.int64],
    schema: Schema,
    fields: Sequence[str] | None = None,
    *,
    max_templates: int = 16,
) -> Decoded:
    """Decode messages ``data[starts[i]:ends[i]]`` of one type: the numeric ``fields`` (all
    when None; dotted paths such as ``pose.position.x`` or ``position``) and every string.

    Groups come out in the order their templates were found; ``Group.index`` says which
    input each row is."""
    arr = np.frombuffer(data, dtype=np.uint8)
    s = np.asarray(starts, dtype=np.int64)
    e = np.asarray(ends, dtype=np.int64)
    n = len(s)
    lengths = e - s
    todo = np.ones(n, dtype=bool)
    out = Decoded([], [], [])
    templates = 0
    while todo.any():
        i = int(np.flatnonzero(todo)[0])
        todo[i] = False
        try:
            lay = walk(data, int(s[i]), int(e[i]), schema)
        except CdrError as err:
            out.errors.append((i, err.reason, str(err)))
            continue
        except UnsupportedError:
            out.fallback.append(i)
            continue
        if templates >= max_templates:  # too many layouts: this one stands alone
            out.groups.append(_group(arr, np.array([i]), s[i : i + 1], lay, int(s[i]), fields))
            continue
        templates += 1
        length = int(lengths[i])
        cand = np.flatnonzero(todo & (lengths == length))
        members = np.array([i], dtype=np.int64)
        if len(cand):
            base = int(s[i])
            cols = np.concatenate(
                [np.arange(off - base, off - base + size) for off, size in lay.structure]
            )
            same = (arr[s[cand][:, None] + cols] == arr[base + cols]).all(axis=1)
            members = np.concatenate([members, cand[same]])
            todo[cand[same]] = False
        out.groups.append(_group(arr, members, s[members], lay, int(s[i]), fields))
    return out


def _group(
    arr: NDArray[np.uint8],
    members: NDArray[np.int64],
    member_starts: NDArray[np.int64],
    lay: _Layout,
    base: int,
    fields: Sequence[str] | None,
) -> Group:
    numbers: dict[str, np.ndarray] = {}
    for path, (off, dtype, count) in lay.numbers.items():
        if fields is not None and path not in fields:
            continue
        width = count * np.dtype(dtype).itemsize
        rows = _gather(arr, member_starts + (off - base), width)
        numbers[path] = np.ascontiguousarray(rows).view(dtype).reshape(len(members), count)
    return Group(members, numbers, lay.strings)

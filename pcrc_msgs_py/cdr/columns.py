"""Chosen fields of many ROS 2 CDR messages of one type, straight from their bytes (numpy
only): what a replay reads a whole topic at a time.

A ROS 2 message on the wire (and in a rosbag2 bag) is XCDR1: a 4-byte encapsulation header
(``00 01 00 00`` for little-endian CDR), then the fields in declaration order, each primitive
aligned to its size *relative to the payload start* (byte 4), strings as a uint32 length
(the NUL included) followed by the bytes, sequences as a uint32 count followed by the
elements. :data:`~pcrc_msgs_py.cdr.schemas.SCHEMAS` describes the types pcrc reads; the rules
for encapsulations, strings and lengths, and the rejection reasons, are
:mod:`pcrc_msgs_py.cdr.wire`'s, shared with the hop readers.

:func:`decode` decodes many messages of one type at once. It walks one message as a
*template* and records where every numeric value sits; every other message of the same length
whose layout bytes (the CDR header, string lengths and contents, sequence counts) equal the
template's has the same layout, so its values are gathered with numpy at the template's offsets, for the whole group
at once (padding and trailing bytes may differ: writers such as Fast CDR leave them unset).
Messages that match no template are walked one by one. A malformed message is reported with
its reason, never raised past the caller; one in another CDR kind (big-endian, XCDR2) or with a
non-empty struct sequence where the schema allows none is left to the full decoder
(``fallback``).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pcrc_msgs_py.cdr.schemas import PRIMITIVES, Schema
from pcrc_msgs_py.cdr.wire import MessageError, is_other_cdr, read_string

__all__ = [
    "Decoded",
    "Group",
    "Rows",
    "UnsupportedError",
    "decode",
    "read",
    "read_all",
    "walk",
]

_LE = b"\x00\x01"  # CDR_LE encapsulation (options bytes follow and are ignored)
_U32 = struct.Struct("<I")
_PRIMITIVES = PRIMITIVES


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
    text, stop = read_string(buf, pos, end, path)
    out.structure.append((pos, stop - pos))
    return text, stop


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
                raise MessageError("truncated", f"{path}: {ftype} at byte {pos} past the end {end}")
            out.numbers[path] = (pos, dtype, 1)
            pos += size
        elif ftype and isinstance(ftype[0], tuple):  # a nested struct
            pos = _walk(buf, pos, end, base, ftype, f"{path}.", out)
        else:
            kind, elem = ftype[0], ftype[1]
            if kind == "seq":
                pos = _align(pos, base, 4)
                if pos + 4 > end:
                    raise MessageError(
                        "truncated", f"{path}: sequence count at byte {pos} past end"
                    )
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
                    raise MessageError(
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
                raise MessageError(
                    "truncated", f"{path}: {count} x {elem} at byte {pos} past the end {end}"
                )
            out.numbers[path] = (pos, dtype, count)
            pos += count * size
    return pos


def walk(buf: bytes, start: int, end: int, schema: Schema) -> _Layout:
    """The layout of the message in ``buf[start:end]`` (its encapsulation header included)."""
    if end - start < 4:
        raise MessageError("truncated", f"{end - start} bytes, shorter than the CDR header")
    head = bytes(buf[start : start + 2])
    if head != _LE:
        if is_other_cdr(head):
            raise UnsupportedError(f"encapsulation {head.hex()}: not CDR_LE")
        raise MessageError("bad_encapsulation", f"encapsulation {head.hex()} is not CDR")
    out = _Layout(end=0, structure=[(start, 2)])
    out.end = _walk(buf, start + 4, end, start + 4, schema, "", out)
    return out


def read(buf: bytes, start: int, end: int, schema: Schema) -> dict[str, Any]:
    """Every field of the one message in ``buf[start:end]`` by its dotted path (``status[0].
    values[3].key``): strings as ``str`` (a tuple for a string sequence), numbers as a tuple
    (one value for a primitive field). For messages whose strings differ from one to the
    next, which :func:`decode` could not group; raises MessageError or UnsupportedError."""
    lay = walk(buf, start, end, schema)
    out: dict[str, Any] = dict(lay.strings)
    for path, (off, dtype, count) in lay.numbers.items():
        out[path] = struct.unpack_from(f"<{count}{_STRUCT[dtype]}", buf, off)
    return out


@dataclass
class Rows:
    """The outcome of :func:`read_all`: each message's fields as :func:`read` gives them (None
    for a rejected message or one left to the full decoder), the messages the caller must
    decode fully (``fallback``) and the rejected ones with their reasons (``errors``)."""

    values: list[dict[str, Any] | None]
    fallback: list[int]
    errors: list[tuple[int, str, str]]


def read_all(
    data: bytes,
    starts: Sequence[int] | NDArray[np.int64],
    ends: Sequence[int] | NDArray[np.int64],
    schema: Schema,
    fields: Collection[str] | Callable[[str], bool] | None = None,
) -> Rows:
    """:func:`read` for many messages of one type whose strings differ from one message to
    the next (so :func:`decode` cannot group them): the messages are walked in lockstep, one
    field at a time for all of them with numpy, each message at its own offsets; those
    sharing a sequence count walk its elements together. Only the ``fields`` asked for (all
    when None; a collection of paths or a predicate on them) are decoded, but every string is
    checked (length, NUL, UTF-8) as :func:`walk` checks it. A message the lockstep walk
    cannot take is walked alone, which says why (a reason in ``errors``, or ``fallback``)."""
    if fields is None:
        want: Callable[[str], bool] = _everything
    elif callable(fields):
        want = fields
    else:
        want = frozenset(fields).__contains__
    arr = np.frombuffer(data, dtype=np.uint8)
    s = np.asarray(starts, dtype=np.int64)
    e = np.asarray(ends, dtype=np.int64)
    w = _Lockstep(arr, s + 4, e, want)
    ok = e - s >= 4
    head = np.flatnonzero(ok)
    ok[head] = (arr[s[head]] == _LE[0]) & (arr[s[head] + 1] == _LE[1])
    w.bad |= ~ok
    idx = np.flatnonzero(ok)
    w.struct(idx, s[idx] + 4, schema, "")
    values = w.values(data, len(s))
    out = Rows(values, [], [])
    for i in np.flatnonzero(w.bad).tolist():
        values[i] = None
        try:
            values[i] = read(data, int(s[i]), int(e[i]), schema)
        except MessageError as err:
            out.errors.append((i, err.reason, str(err)))
        except UnsupportedError:
            out.fallback.append(i)
    return out


def _everything(_path: str) -> bool:
    return True


class _Lockstep:
    """The state of one :func:`read_all` walk: where each wanted value is, per path, as
    chunks of (message indices, offsets, ...); ``bad`` marks messages to walk alone."""

    def __init__(
        self, arr: NDArray[np.uint8], base: NDArray[np.int64], end: NDArray[np.int64], want: Any
    ) -> None:
        self.arr = arr
        self.base = base
        self.end = end
        self.want = want
        self.bad = np.zeros(len(end), dtype=bool)
        #: path -> chunks (messages, offsets, dtype, count)
        self.numbers: dict[str, list[tuple[NDArray[np.int64], NDArray[np.int64], str, int]]] = {}
        #: path -> chunks (messages, text starts, text lengths, element or -1, wanted)
        self.strings: dict[
            str, list[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], int, bool]]
        ] = {}

    def _keep(
        self, idx: NDArray[np.int64], pos: NDArray[np.int64], ok: NDArray[np.bool_]
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        if ok.all():
            return idx, pos
        self.bad[idx[~ok]] = True
        return idx[ok], pos[ok]

    def _align(self, idx: NDArray[np.int64], pos: NDArray[np.int64], size: int) -> Any:
        if size == 1:
            return pos
        b = self.base[idx]
        return b + (pos - b + size - 1) // size * size

    def _u32(self, pos: NDArray[np.int64]) -> NDArray[np.int64]:
        a = self.arr
        return (
            a[pos].astype(np.int64)
            | a[pos + 1].astype(np.int64) << 8
            | a[pos + 2].astype(np.int64) << 16
            | a[pos + 3].astype(np.int64) << 24
        )

    def _count(
        self, idx: NDArray[np.int64], pos: NDArray[np.int64]
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        pos = self._align(idx, pos, 4)
        idx, pos = self._keep(idx, pos, pos + 4 <= self.end[idx])
        return idx, pos + 4, self._u32(pos)

    def _string(
        self, idx: NDArray[np.int64], pos: NDArray[np.int64], path: str, elem: int
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        idx, pos, n = self._count(idx, pos)
        end = pos + n
        full = n > 0  # a length of 0 reads as "", as Fast CDR reads it
        ok = end <= self.end[idx]
        check = ok & full
        ok[check] = self.arr[end[check] - 1] == 0
        keep = ok.all()
        idx, pos = self._keep(idx, pos, ok)
        if not keep:
            n, end = n[ok], end[ok]
        length = np.maximum(n - 1, 0)
        self.strings.setdefault(path, []).append((idx, pos, length, elem, bool(self.want(path))))
        return idx, end

    def struct(
        self, idx: NDArray[np.int64], pos: NDArray[np.int64], schema: Schema, prefix: str
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        for name, ftype in schema:
            if not len(idx):
                break
            path = f"{prefix}{name}"
            if isinstance(ftype, str):
                if ftype == "string":
                    idx, pos = self._string(idx, pos, path, -1)
                    continue
                dtype, size = _PRIMITIVES[ftype]
                pos = self._align(idx, pos, size)
                idx, pos = self._keep(idx, pos, pos + size <= self.end[idx])
                if self.want(path):
                    self.numbers.setdefault(path, []).append((idx, pos, dtype, 1))
                pos = pos + size
            elif ftype and isinstance(ftype[0], tuple):  # a nested struct
                idx, pos = self.struct(idx, pos, ftype, f"{path}.")
            else:
                idx, pos = self._sequence(idx, pos, ftype, path)
        return idx, pos

    def _sequence(
        self, idx: NDArray[np.int64], pos: NDArray[np.int64], ftype: tuple[Any, ...], path: str
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        kind, elem = ftype[0], ftype[1]
        if kind == "seq":
            idx, pos, counts = self._count(idx, pos)
        else:
            counts = np.full(len(idx), int(ftype[2]), dtype=np.int64)
        if elem == "empty":  # a non-empty one: walked alone, it falls back
            return self._keep(idx, pos, counts == 0)
        if isinstance(elem, tuple):  # structs: at least one byte each
            ok = counts <= self.end[idx] - pos
            idx, pos = self._keep(idx, pos, ok)
            counts = counts[ok]
        parts_i: list[NDArray[np.int64]] = []
        parts_p: list[NDArray[np.int64]] = []
        for c in np.unique(counts).tolist():
            sel = counts == c
            i_c, p_c = idx[sel], pos[sel]
            if isinstance(elem, tuple):
                for k in range(c):
                    i_c, p_c = self.struct(i_c, p_c, elem, f"{path}[{k}].")
            elif elem == "string":
                if c == 0:  # read gives an empty tuple
                    zero = np.zeros(len(i_c), dtype=np.int64)
                    self.strings.setdefault(path, []).append(
                        (i_c, zero, zero, -2, bool(self.want(path)))
                    )
                for k in range(c):
                    i_c, p_c = self._string(i_c, p_c, path, k)
            else:
                dtype, size = _PRIMITIVES[str(elem)]
                if c:
                    p_c = self._align(i_c, p_c, size)
                i_c, p_c = self._keep(i_c, p_c, p_c + c * size <= self.end[i_c])
                if self.want(path):
                    self.numbers.setdefault(path, []).append((i_c, p_c, dtype, c))
                p_c = p_c + c * size
            parts_i.append(i_c)
            parts_p.append(p_c)
        if not parts_i:
            return idx, pos
        return np.concatenate(parts_i), np.concatenate(parts_p)

    def values(self, data: bytes, n: int) -> list[dict[str, Any] | None]:
        """Each message's wanted fields (strings decoded, every string's UTF-8 checked)."""
        out: list[dict[str, Any]] = [{} for _ in range(n)]
        bad = self.bad
        for path, chunks in self.numbers.items():
            for idx, pos, dtype, count in chunks:
                width = count * np.dtype(dtype).itemsize
                rows = _gather(self.arr, pos, width)
                vals = np.ascontiguousarray(rows).view(dtype).reshape(len(idx), count).tolist()
                for i, v in zip(idx.tolist(), vals, strict=True):
                    out[i][path] = tuple(v)
        seqs: dict[tuple[int, str], dict[int, str]] = {}
        for path, schunks in self.strings.items():
            for idx, start, length, elem, wanted in schunks:
                if not len(idx) or (elem == -2 and not wanted):
                    continue
                if not wanted:  # only checked: ASCII without a NUL needs no decoding
                    longest = int(length.max())
                    cols = np.arange(longest, dtype=np.int64)
                    where = np.minimum(start[:, None] + cols, len(self.arr) - 1)
                    byte = self.arr[where]
                    odd = ((byte >= 0x80) | (byte == 0)) & (cols < length[:, None])
                    check = np.flatnonzero(odd.any(axis=1))
                    idx, start, length = idx[check], start[check], length[check]
                rows = idx.tolist()
                raws = [
                    data[a : a + m] for a, m in zip(start.tolist(), length.tolist(), strict=True)
                ]
                decoded = _texts(raws) if wanted and elem == -1 else None
                if decoded is not None:  # every one NUL-free UTF-8: decoded in one go
                    for i, text in zip(rows, decoded, strict=True):
                        out[i][path] = text
                    continue
                for i, raw in zip(rows, raws, strict=True):
                    if 0 in raw:  # decode_text's rules, inlined: this runs per string
                        bad[i] = True  # walked alone, it says why
                        continue
                    try:
                        text = raw.decode("utf-8")
                    except UnicodeDecodeError:
                        bad[i] = True
                        continue
                    if not wanted:
                        continue
                    if elem == -1:
                        out[i][path] = text
                    elif elem == -2:
                        out[i][path] = ()
                    else:
                        seqs.setdefault((i, path), {})[elem] = text
        for (i, path), texts in seqs.items():
            out[i][path] = tuple(texts[k] for k in range(len(texts)))
        return [*out]


def _texts(raws: list[bytes]) -> list[str] | None:
    """Each of ``raws`` decoded as UTF-8, or None if one holds a NUL or is not UTF-8 (then
    each is judged alone). Joined by NULs and decoded once: a NUL is no part of a multi-byte
    sequence, so the whole decodes iff each one does, and splits back into them."""
    joined = b"\x00".join(raws)
    if joined.count(0) != len(raws) - 1:
        return None
    try:
        return joined.decode("utf-8").split("\x00")
    except UnicodeDecodeError:
        return None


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


#: rows at least this wide are gathered through a strided view
_WIDE = 32


def _gather(data: NDArray[np.uint8], starts: NDArray[np.int64], length: int) -> NDArray[np.uint8]:
    """Rows ``data[s : s + length]`` for every start ``s`` (a copy); wide ones picked as rows
    of a strided view of ``data`` (no index array of ``len(starts) * length`` offsets to
    build: a 999 x 160 frame topic in 42 us instead of 224 us; the view costs about 17 us)."""
    if not _WIDE <= length <= len(data):
        rows: NDArray[np.uint8] = data[starts[:, None] + np.arange(length, dtype=np.int64)]
        return rows
    return np.lib.stride_tricks.sliding_window_view(data, length)[starts]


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
        except MessageError as err:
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
            same = _same_structure(arr, s[cand], int(s[i]), lay.structure)
            members = np.concatenate([members, cand[same]])
            todo[cand[same]] = False
        out.groups.append(_group(arr, members, s[members], lay, int(s[i]), fields))
    return out


def _same_structure(
    arr: NDArray[np.uint8], starts: NDArray[np.int64], base: int, structure: list[tuple[int, int]]
) -> NDArray[np.bool_]:
    """Which messages starting at ``starts`` have the template's (at ``base``) bytes at every
    structure range. Ranges a few bytes apart are first compared as one block, padding
    included (wide blocks as rows of a strided view); a message whose blocks differ is then
    compared range by range, so padding that differs never splits a layout."""
    ranges = sorted((off - base, size) for off, size in structure)
    blocks: list[list[int]] = []
    for off, size in ranges:
        if blocks and off - blocks[-1][1] <= 3:
            blocks[-1][1] = max(blocks[-1][1], off + size)
        else:
            blocks.append([off, off + size])
    same = np.ones(len(starts), dtype=bool)
    for lo, hi in blocks:
        same &= (_gather(arr, starts + lo, hi - lo) == arr[base + lo : base + hi]).all(axis=1)
    if not same.all():
        cols = np.concatenate([np.arange(off, off + size) for off, size in ranges])
        r = np.flatnonzero(~same)
        same[r] = (arr[starts[r][:, None] + cols] == arr[base + cols]).all(axis=1)
    return same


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

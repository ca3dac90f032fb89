"""``sensor_msgs/JointState`` straight to and from its CDR bytes, for pcrc's named values.

A raw subscription (``create_subscription(..., raw=True)``) hands the callback the serialized
message, and ``Publisher.publish(bytes)`` sends serialized bytes as they are: neither builds a
Python ``JointState`` (every rosidl field setter validates in Python) nor runs rclpy's
``convert_to_py`` / ``convert_from_py``. On pcrc's hops those conversions cost more than the
model. This module reads and writes the one fixed layout (ROS 2 Jazzy, XCDR1 little-endian, as
Fast DDS puts it on the wire):

    00 01 00 00                                  encapsulation CDR_LE, options 0
    int32 sec, uint32 nanosec                    header.stamp
    uint32 n, n bytes (NUL included)             header.frame_id
    uint32 count, count x string                 name (each string 4-aligned)
    uint32 count, [pad to 8], count x float64    position, velocity, effort

alignment counted from the byte after the encapsulation, padding zero. The bytes written are
the ones a typed publisher puts on the wire for the equivalent message (a test pins them
against ``rclpy.serialization.serialize_message`` and a live publisher), so echo tools and
typed subscribers see exactly the same messages. Decoding follows :mod:`pcrc_msgs_py.cdr.wire`
(the rules and rejection reasons every pcrc CDR reader shares: other CDR kinds such as
big-endian go through rclpy's own deserializer, ``bad_cdr`` if it cannot read them either),
then applies the checks of :func:`pcrc_msgs_py.values.from_named_values` in the same order.
"""

from __future__ import annotations

import struct
import sys
from array import array
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

from pcrc_msgs_py.cdr.wire import CDR_LE as _CDR_LE
from pcrc_msgs_py.cdr.wire import MessageError, is_other_cdr, read_string
from pcrc_msgs_py.values import JointPositions, NamedValues, checked_named_values

__all__ = [
    "CdrNamedValuesEncoder",
    "decode_joint_state_cdr",
    "decode_named_values_cdr",
    "encode_named_values",
    "named_values_from_cdr",
    "read_joint_state",
]

_NS = 1_000_000_000
_HEAD = struct.Struct("<iII")  # stamp.sec, stamp.nanosec, frame_id length (bytes 4..16)
_U32 = struct.Struct("<I")
_INT32_MAX = 2**31 - 1
_LITTLE = sys.byteorder == "little"
#: (prefix, frame, names, end, unique) of recently decoded name blocks, newest first (see
#: _names; entries are immutable, so threads sharing the list never see a half-made one)
_RECENT_MAX = 8
#: float64 arrays this long or shorter unpack with a cached Struct
_SMALL = 64


@lru_cache(maxsize=_SMALL + 1)
def _doubles(n: int) -> struct.Struct:
    return struct.Struct(f"<{n}d")


def _pad(pos: int, size: int) -> int:
    """Padding bytes before a ``size``-aligned field at absolute ``pos`` (payload from 4)."""
    return -(pos - 4) % size


# ---------------------------------------------------------------------------------------------
# writing


def _string_bytes(text: str, what: str) -> bytes:
    try:
        raw = text.encode("utf-8")
    except (AttributeError, UnicodeEncodeError):
        raise MessageError("bad_string", f"{what}: {text!r} is not encodable text") from None
    if 0 in raw:  # rclpy would send the text cut at the NUL; no reader here accepts it
        raise MessageError("bad_string", f"{what}: {text!r} holds a NUL")
    return _U32.pack(len(raw) + 1) + raw + b"\x00"


@lru_cache(maxsize=256)
def _name_block(frame: str, names: tuple[str, ...]) -> bytes:
    """Bytes 12.. up to the end of ``name``: frame_id, then the names (with their padding)."""
    out = bytearray(_string_bytes(frame, "frame_id"))
    pos = 12 + len(out)
    pad = _pad(pos, 4)
    out += b"\x00" * pad + _U32.pack(len(names))
    pos += pad + 4
    for i, n in enumerate(names):
        s = _string_bytes(n, f"name[{i}]")
        pad = _pad(pos, 4)
        out += b"\x00" * pad + s
        pos += pad + len(s)
    return bytes(out)


@lru_cache(maxsize=256)
def _tail(start: int, counts: tuple[int, int, int]) -> struct.Struct:
    """The struct of stamp, name block (``start - 12`` bytes) and the three float64 sequences
    of ``counts`` elements, for a name block ending at absolute byte ``start``."""
    return struct.Struct(f"<4siI{start - 12}s" + _sequences_format(start, counts))


def _sequences_format(start: int, counts: tuple[int, int, int]) -> str:
    """The struct format (no byte order) of three float64 sequences of ``counts`` elements
    from absolute byte ``start``, each length and array at its CDR alignment."""
    fmt = []
    pos = start
    for n in counts:
        pad = _pad(pos, 4)
        fmt.append(f"{pad}xI" if pad else "I")
        pos += pad + 4
        if n:
            pad = _pad(pos, 8)
            fmt.append(f"{pad}x{n}d" if pad else f"{n}d")
            pos += pad + 8 * n
    return "".join(fmt)


def _stamp(stamp_ns: int) -> tuple[int, int]:
    if stamp_ns < 0:
        raise MessageError("negative_stamp", f"{stamp_ns} ns")
    sec, nsec = divmod(stamp_ns, _NS)
    if sec > _INT32_MAX:
        raise MessageError("stamp_out_of_range", f"{stamp_ns} ns")
    return sec, nsec


def _pack(
    block: bytes,
    stamp_ns: int,
    values: Sequence[float],
    rates: Sequence[float],
    flags: Sequence[float],
) -> bytes:
    sec, nsec = _stamp(stamp_ns)
    n = len(values), len(rates), len(flags)
    return _tail(12 + len(block), n).pack(
        _CDR_LE, sec, nsec, block, n[0], *values, n[1], *rates, n[2], *flags
    )


def encode_named_values(v: NamedValues) -> bytes:
    """The CDR bytes of :func:`pcrc_msgs_py.values.to_named_values` ``(v)``: what its
    publisher would put on the wire (publish them with ``Publisher.publish(bytes)``)."""
    return _pack(_name_block(v.frame, tuple(v.names)), v.stamp_ns, v.values, v.rates, v.flags)


class CdrNamedValuesEncoder:
    """:class:`pcrc_msgs_py.values.NamedValuesEncoder` writing bytes: fixed names and frame
    encoded once, then one ``struct`` pack per sample (a node's output on every tick)."""

    def __init__(self, names: Sequence[str], frame: str = "") -> None:
        self.names = tuple(names)
        self.frame = frame
        self._block = _name_block(frame, self.names)
        self._start = 12 + len(self._block)

    def encode(
        self,
        stamp_ns: int,
        values: Sequence[float],
        rates: Sequence[float] = (),
        flags: Sequence[float] = (),
    ) -> bytes:
        """The serialized message of one sample."""
        sec, nsec = _stamp(stamp_ns)
        n = len(values), len(rates), len(flags)
        return _tail(self._start, n).pack(
            _CDR_LE, sec, nsec, self._block, n[0], *values, n[1], *rates, n[2], *flags
        )


# ---------------------------------------------------------------------------------------------
# reading

_recent: list[tuple[bytes, str, tuple[str, ...], int, bool]] = []
#: (end of the name block, message length) -> the struct of the three float64 sequences last
#: seen there and their counts (see _sequences)
_layouts: dict[tuple[int, int], tuple[struct.Struct, int, int, int]] = {}
_LAYOUTS_MAX = 256


def _names(buf: bytes, end: int) -> tuple[str, tuple[str, ...], int, bool]:
    """frame_id, the names, the position after them and whether the names are unique. A
    writer sends the same frame and names again and again: when the bytes from the
    frame_id's length to the last name equal those of a recently decoded message, they decode
    to the same strings (the alignment is the same, both start at byte 12), so those are
    reused without reading them again."""
    for prefix, frame, names, stop, unique in _recent:
        if buf.startswith(prefix, 12):
            return frame, names, stop, unique
    frame, pos = read_string(buf, 12, end, "frame_id")
    pos += _pad(pos, 4)
    if pos + 4 > end:
        raise MessageError("truncated", f"name: count at byte {pos} past the end {end}")
    (count,) = _U32.unpack_from(buf, pos)
    pos += 4
    if count > (end - pos) // 4:
        raise MessageError("truncated", f"name: {count} strings at byte {pos} past the end")
    out = []
    for i in range(count):
        pos += _pad(pos, 4)
        text, pos = read_string(buf, pos, end, f"name[{i}]")
        out.append(text)
    names = tuple(out)
    unique = len(set(names)) == len(names)
    if pos - 12 <= 4096:  # remember ordinary name blocks, not a giant one
        _recent.insert(0, (bytes(buf[12:pos]), frame, names, pos, unique))
        del _recent[_RECENT_MAX:]
    return frame, names, pos, unique


def _floats(buf: bytes, pos: int, end: int, what: str) -> tuple[tuple[float, ...], int]:
    pos += _pad(pos, 4)
    if pos + 4 > end:
        raise MessageError("truncated", f"{what}: count at byte {pos} past the end {end}")
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    if not n:
        return (), pos
    pos += _pad(pos, 8)
    if n > (end - pos) // 8:
        raise MessageError("truncated", f"{what}: {n} x float64 at byte {pos} past the end")
    if n <= _SMALL:
        return _doubles(n).unpack_from(buf, pos), pos + 8 * n
    a = array("d")
    a.frombytes(buf[pos : pos + 8 * n])
    if not _LITTLE:
        a.byteswap()
    return tuple(a), pos + 8 * n


def _sequences(
    buf: bytes, start: int, end: int
) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """position, velocity and effort from ``start`` (the end of the names). A message of the
    same length whose names end at the same byte usually has the same counts: its three
    sequences are unpacked with the struct of the last one, in one call, and kept only if
    the counts read match the struct's (then the layout is the same, so are the values)."""
    key = (start, end)
    known = _layouts.get(key)
    if known is not None:
        s, n0, n1, n2 = known
        v = s.unpack_from(buf, start)
        if v[0] == n0 and v[n0 + 1] == n1 and v[n0 + n1 + 2] == n2:
            return v[1 : n0 + 1], v[n0 + 2 : n0 + n1 + 2], v[n0 + n1 + 3 :]
    position, pos = _floats(buf, start, end, "position")
    velocity, pos = _floats(buf, pos, end, "velocity")
    effort, pos = _floats(buf, pos, end, "effort")
    counts = (len(position), len(velocity), len(effort))
    if len(_layouts) < _LAYOUTS_MAX and max(counts) <= _SMALL:
        _layouts[key] = (_sequence_struct(start, counts), *counts)
    return position, velocity, effort


@lru_cache(maxsize=_LAYOUTS_MAX)
def _sequence_struct(start: int, counts: tuple[int, int, int]) -> struct.Struct:
    """The struct of three float64 sequences of ``counts`` elements from absolute ``start``."""
    return struct.Struct("<" + _sequences_format(start, counts))


def read_joint_state(
    buf: bytes,
) -> tuple[int, str, tuple[str, ...], tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """(stamp ns, frame_id, name, position, velocity, effort) of a serialized JointState;
    raises MessageError for bytes that are not one (trailing bytes are ignored, as by rclpy)."""
    end = len(buf)
    if end < 16:
        if end >= 2 and buf[:2] != _CDR_LE[:2]:
            return _typed(buf)
        raise MessageError("truncated", f"{end} bytes, shorter than a JointState header")
    if buf[:2] != b"\x00\x01":
        return _typed(buf)
    sec, nsec, _ = _HEAD.unpack_from(buf, 4)
    frame, names, pos, _unique = _names(buf, end)
    position, velocity, effort = _sequences(buf, pos, end)
    return sec * _NS + nsec, frame, names, position, velocity, effort


def _typed(
    buf: bytes,
) -> tuple[int, str, tuple[str, ...], tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """Another encapsulation (big-endian, XCDR2): rclpy's deserializer reads it."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    if len(buf) < 4 or not is_other_cdr(buf):
        raise MessageError("bad_encapsulation", f"encapsulation {bytes(buf[:2]).hex()}")
    try:
        m: Any = deserialize_message(bytes(buf), JointState)
    except Exception as e:  # rclpy raises its own errors for bytes it cannot read
        raise MessageError("bad_cdr", f"rclpy could not read it: {type(e).__name__}") from None
    st = m.header.stamp
    return (
        int(st.sec) * _NS + int(st.nanosec),
        str(m.header.frame_id),
        tuple(m.name),
        tuple(m.position),
        tuple(m.velocity),
        tuple(m.effort),
    )


def named_values_from_cdr(buf: bytes) -> NamedValues:
    """:func:`pcrc_msgs_py.values.from_named_values` of the serialized message: the same
    value, or a MessageError with the same reason, plus rejections of malformed bytes."""
    end = len(buf)
    if end < 16 or buf[:2] != b"\x00\x01":
        stamp, frame, names, values, rates, flags = read_joint_state(buf)
        unique = len(set(names)) == len(names)
    else:  # read_joint_state's CDR_LE path, inlined: this runs for every message
        sec, nsec, _ = _HEAD.unpack_from(buf, 4)
        stamp = sec * _NS + nsec
        frame, names, pos, unique = _names(buf, end)
        values, rates, flags = _sequences(buf, pos, end)
    return checked_named_values(stamp, names, values, rates, flags, frame, unique=unique)


def decode_named_values_cdr(buf: bytes) -> tuple[int, NamedValues]:
    """(stamp ns, named values) from serialized bytes: the raw twin of
    :func:`pcrc_msgs_py.values.decode_named_values`. The contract decoder of every message on
    a named-values topic: :func:`named_values_from_cdr`'s CDR_LE path written out (the same
    checks in the same order; a test holds the two to the same outcomes)."""
    end = len(buf)
    if end < 16 or buf[:2] != b"\x00\x01":
        v = named_values_from_cdr(buf)
        return v.stamp_ns, v
    sec, nsec, _ = _HEAD.unpack_from(buf, 4)
    stamp = sec * _NS + nsec
    frame, names, pos, unique = _names(buf, end)
    values, rates, flags = _sequences(buf, pos, end)
    return stamp, checked_named_values(stamp, names, values, rates, flags, frame, unique=unique)


def decode_joint_state_cdr(buf: bytes) -> tuple[int, JointPositions]:
    """(stamp ns, joint positions by name) from serialized bytes: the raw twin of
    :func:`pcrc_msgs_py.values.decode_joint_state`."""
    stamp, _frame, names, pos, _vel, _eff = read_joint_state(buf)
    if len(names) != len(pos):
        raise MessageError("size_mismatch", f"{len(names)} names, {len(pos)} positions")
    if stamp <= 0:
        raise MessageError("zero_or_negative_stamp", f"stamp {stamp} ns")
    return stamp, JointPositions(names, pos)

"""The rules every pcrc CDR reader applies to the same bytes: one encapsulation rule, one
string rule, one set of rejection reasons, one error type (:class:`MessageError`).

- **Encapsulation.** ``00 01`` (CDR_LE, as Fast DDS and rosbag2 write) is read by pcrc's own
  code; the other CDR kinds RTPS defines (``00 00`` CDR_BE up to ``00 0b``, XCDR2 among them)
  are valid but left to the ROS deserializer (rclpy on a subscription, rosbags in a bag);
  anything else is ``bad_encapsulation``.
- **Strings.** A uint32 length counting the NUL, then the bytes. A length of 0 reads as ``""``
  (Fast CDR reads it so). The last byte must be the NUL and no other byte may be one (rclpy
  would silently cut the text at the first NUL), and the text must be UTF-8 (rclpy would
  replace the bad bytes): otherwise ``bad_string``.
- **Lengths.** A string, a count or a value past the message's end is ``truncated``; bytes after
  the last field are ignored (rclpy leaves up to 8 unset bytes there after empty float64
  sequences).
"""

from __future__ import annotations

import struct

from pcrc_msgs_py.errors import MessageError

__all__ = [
    "CDR_LE",
    "REASONS",
    "MessageError",
    "decode_text",
    "is_cdr_le",
    "is_other_cdr",
    "read_string",
]

_U32 = struct.Struct("<I")

#: The encapsulation header of little-endian CDR (options bytes 0).
CDR_LE = b"\x00\x01\x00\x00"

#: Every reason a pcrc CDR reader rejects bytes with (``MessageError.reason``); ``bad_cdr``: the
#: ROS deserializer could not read another encapsulation either.
REASONS = ("truncated", "bad_string", "bad_encapsulation", "bad_cdr")


def is_cdr_le(head: bytes) -> bool:
    """The first two bytes are CDR_LE's."""
    return head[:2] == b"\x00\x01"


def is_other_cdr(head: bytes) -> bool:
    """The first two bytes are another CDR kind of RTPS (``00 00`` .. ``00 0b``, not CDR_LE):
    valid, but left to the ROS deserializer."""
    return len(head) >= 2 and head[0] == 0 and head[1] <= 11 and head[1] != 1


def decode_text(raw: bytes, what: str, pos: int) -> str:
    """The text of a string's bytes ``raw`` (its terminating NUL excluded), read from byte
    ``pos``: ``bad_string`` if it holds a NUL or is not UTF-8."""
    if 0 in raw:
        raise MessageError("bad_string", f"{what}: string at byte {pos} holds a NUL")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise MessageError("bad_string", f"{what}: string at byte {pos} is not UTF-8") from None


def read_string(buf: bytes, pos: int, end: int, what: str) -> tuple[str, int]:
    """The string whose (4-aligned, little-endian) length field is at ``pos`` in a message
    ending at ``end``, and the position after it."""
    if pos + 4 > end:
        raise MessageError("truncated", f"{what}: string length at byte {pos} past the end {end}")
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    if n == 0:  # Fast CDR writes at least the NUL, but reads a length of 0 as ""
        return "", pos
    if n > end - pos:
        raise MessageError("truncated", f"{what}: string of {n} bytes at byte {pos} past the end")
    stop = pos + n - 1
    if buf[stop] != 0:
        raise MessageError("bad_string", f"{what}: string at byte {pos} is not NUL-terminated")
    return decode_text(bytes(buf[pos:stop]), what, pos), stop + 1

"""``geometry_msgs/PoseStamped`` read straight from its CDR bytes: the Foxglove bridge derives
its frames from every nozzle pose, where rclpy's ``deserialize_message`` (every nested
``__init__`` and setter check) cost a quarter of its work. The rules and rejection reasons are
:mod:`pcrc_msgs_py.cdr.wire`'s; other CDR kinds (big-endian) go through rclpy.

    00 01 00 00                                  encapsulation CDR_LE, options 0
    int32 sec, uint32 nanosec                    header.stamp
    uint32 n, n bytes (NUL included)             header.frame_id
    [pad to 8], 7 x float64                      pose.position xyz, pose.orientation xyzw
"""

from __future__ import annotations

import struct
from typing import Any, NamedTuple

from pcrc_msgs_py.cdr.wire import MessageError, is_cdr_le, is_other_cdr, read_string

__all__ = ["StampedPose", "read_pose_stamped"]

_STAMP = struct.Struct("<iI")
_POSE = struct.Struct("<7d")


class StampedPose(NamedTuple):
    """The fields of one PoseStamped."""

    sec: int
    nanosec: int
    frame_id: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


def read_pose_stamped(buf: bytes) -> StampedPose:
    """The stamp, frame and pose of a serialized PoseStamped; MessageError for bytes that are
    not one (trailing bytes are ignored, as by rclpy)."""
    end = len(buf)
    if end >= 2 and not is_cdr_le(buf):
        return _typed(buf)
    if end < 12:
        raise MessageError("truncated", f"{end} bytes, shorter than a header's stamp")
    sec, nsec = _STAMP.unpack_from(buf, 4)
    frame, pos = read_string(buf, 12, end, "frame_id")
    pos += -(pos - 4) % 8
    if pos + 56 > end:
        raise MessageError("truncated", f"pose: 7 x float64 at byte {pos} past the end {end}")
    v = _POSE.unpack_from(buf, pos)
    return StampedPose(sec, nsec, frame, v[:3], v[3:])


def _typed(buf: bytes) -> StampedPose:
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message

    if len(buf) < 4 or not is_other_cdr(buf):
        raise MessageError("bad_encapsulation", f"encapsulation {bytes(buf[:2]).hex()}")
    try:
        m: Any = deserialize_message(bytes(buf), PoseStamped)
    except Exception as e:  # rclpy raises its own errors for bytes it cannot read
        raise MessageError("bad_cdr", f"rclpy could not read it: {type(e).__name__}") from None
    p, o = m.pose.position, m.pose.orientation
    return StampedPose(
        int(m.header.stamp.sec),
        int(m.header.stamp.nanosec),
        str(m.header.frame_id),
        (float(p.x), float(p.y), float(p.z)),
        (float(o.x), float(o.y), float(o.z), float(o.w)),
    )

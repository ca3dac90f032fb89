"""The two messages the bridge derives its frames from, read straight from their CDR bytes.

rclpy's ``deserialize_message`` builds a full Python message (every nested ``__init__`` and
setter check), which was a quarter of the bridge's work per frame; these readers take only
the fields `pcrc_nodes.view.derive.Deriver` reads (``header``, ``name``/``position`` of a
``sensor_msgs/JointState``, ``pose`` of a ``geometry_msgs/PoseStamped``) into plain objects
with the same attribute paths. Both byte orders of the encapsulation header are read; bytes
that end early raise ValueError.
"""

from __future__ import annotations

import struct
from types import SimpleNamespace
from typing import Any

__all__ = ["joint_state", "pose_stamped"]

_ORDER = {b"\x00\x00": ">", b"\x00\x01": "<"}  # CDR_BE, CDR_LE (ROS 2 writes CDR_LE)


class _Reader:
    """CDR after the 4-byte encapsulation header: alignment is relative to its end."""

    def __init__(self, data: bytes) -> None:
        try:
            self.o = _ORDER[bytes(data[:2])]
        except KeyError:
            raise ValueError(f"not a CDR encapsulation: {bytes(data[:4])!r}") from None
        self.data = memoryview(data)[4:]
        self.pos = 0

    def _read(self, fmt: str, size: int, align: int) -> tuple[Any, ...]:
        self.pos += -self.pos % align
        try:
            out = struct.unpack_from(self.o + fmt, self.data, self.pos)
        except struct.error as e:
            raise ValueError(f"CDR message ends early: {e}") from None
        self.pos += size
        return out

    def u32(self) -> int:
        return int(self._read("I", 4, 4)[0])

    def i32(self) -> int:
        return int(self._read("i", 4, 4)[0])

    def f64s(self, n: int) -> tuple[float, ...]:
        return self._read(f"{n}d", 8 * n, 8) if n else ()

    def string(self) -> str:
        n = self.u32()  # with the terminating NUL
        if n == 0 or self.pos + n > len(self.data):
            raise ValueError(f"string of {n} bytes at {self.pos} past the message's end")
        s = bytes(self.data[self.pos : self.pos + n - 1]).decode("utf-8")
        self.pos += n
        return s

    def header(self) -> SimpleNamespace:
        sec, nanosec = self.i32(), self.u32()
        stamp = SimpleNamespace(sec=sec, nanosec=nanosec)
        return SimpleNamespace(stamp=stamp, frame_id=self.string())


def joint_state(data: bytes) -> SimpleNamespace:
    """``header``, ``name`` and ``position`` of a ``sensor_msgs/JointState`` (CDR)."""
    r = _Reader(data)
    header = r.header()
    names = [r.string() for _ in range(r.u32())]
    position = list(r.f64s(r.u32()))
    return SimpleNamespace(header=header, name=names, position=position)


def pose_stamped(data: bytes) -> SimpleNamespace:
    """``header`` and ``pose`` of a ``geometry_msgs/PoseStamped`` (CDR)."""
    r = _Reader(data)
    header = r.header()
    px, py, pz, qx, qy, qz, qw = r.f64s(7)
    return SimpleNamespace(
        header=header,
        pose=SimpleNamespace(
            position=SimpleNamespace(x=px, y=py, z=pz),
            orientation=SimpleNamespace(x=qx, y=qy, z=qz, w=qw),
        ),
    )

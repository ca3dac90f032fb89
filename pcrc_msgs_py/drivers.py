"""Encoders for the driver-level messages the simulators publish (what a real UR driver,
F/T sensor, enabling-switch I/O, hoist base or range sensor would send)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState, Joy, Range

from pcrc_msgs_py.values import ns_to_stamp

__all__ = [
    "joint_state_msg",
    "joy_msg",
    "odometry_msg",
    "pose_msg",
    "range_msg",
    "switch_buttons",
    "wrench_msg",
]


def joint_state_msg(
    stamp_ns: int, names: Sequence[str], position: Iterable[float], velocity: Iterable[float] = ()
) -> JointState:
    """A UR-driver style JointState."""
    m = JointState()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.name = list(names)
    m.position = [float(x) for x in position]
    m.velocity = [float(x) for x in velocity]
    return m


def pose_msg(
    stamp_ns: int, frame: str, position: Iterable[float], orientation_xyzw: Iterable[float]
) -> PoseStamped:
    """A PoseStamped (orientation as x, y, z, w)."""
    m = PoseStamped()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = frame
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = (float(v) for v in position)
    o.x, o.y, o.z, o.w = (float(v) for v in orientation_xyzw)
    return m


def wrench_msg(
    stamp_ns: int, frame: str, force: Iterable[float], torque: Iterable[float] = (0.0, 0.0, 0.0)
) -> WrenchStamped:
    """A load-cell WrenchStamped."""
    m = WrenchStamped()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = frame
    f, t = m.wrench.force, m.wrench.torque
    f.x, f.y, f.z = (float(v) for v in force)
    t.x, t.y, t.z = (float(v) for v in torque)
    return m


def switch_buttons(positions: Sequence[int]) -> list[int]:
    """3-position switch states (0 released, 1 middle, 2 squeezed) as Joy buttons: per
    switch an enabling contact then a panic contact (Bm -> 0, 1; Bb -> 2, 3)."""
    out: list[int] = []
    for p in positions:
        out += [1 if p == 1 else 0, 1 if p == 2 else 0]
    return out


def joy_msg(stamp_ns: int, buttons: Sequence[int], axes: Sequence[float] = ()) -> Joy:
    """A Joy message (digital inputs)."""
    m = Joy()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.buttons = [int(b) for b in buttons]
    m.axes = [float(a) for a in axes]
    return m


def odometry_msg(stamp_ns: int, x: float, y: float, yaw: float, vx: float, vy: float) -> Odometry:
    """Planar odometry: pose in ``odom``; the twist's linear x, y carry the velocity in
    ``odom`` axes (the extractor uses its magnitude, which no frame changes)."""
    m = Odometry()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = "odom"
    m.child_frame_id = "base_link"
    m.pose.pose.position.x = float(x)
    m.pose.pose.position.y = float(y)
    m.pose.pose.orientation.z = math.sin(yaw / 2.0)
    m.pose.pose.orientation.w = math.cos(yaw / 2.0)
    m.twist.twist.linear.x = float(vx)
    m.twist.twist.linear.y = float(vy)
    return m


def range_msg(stamp_ns: int, frame: str, metres: float, max_range: float = 4.0) -> Range:
    """An ultrasonic-style Range reading."""
    m = Range()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = frame
    m.radiation_type = Range.ULTRASOUND
    m.field_of_view = 0.5
    m.min_range = 0.02
    m.max_range = float(max_range)
    m.range = float(metres)
    return m

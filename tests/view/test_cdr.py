"""The bridge's CDR readers of JointState and PoseStamped give what rclpy deserialises."""

from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from pcrc_nodes.view.cdr import joint_state, pose_stamped


@pytest.mark.parametrize(
    ("frame", "names", "position"),
    [
        ("", [], []),
        ("base", ["a"], [1.5]),
        ("odd_frame", ["shoulder_pan_joint", "x", "wrist"], [0.1, -2.0, math.inf]),
        ("w", [f"j{i}" for i in range(6)], [float(i) / 3 for i in range(6)]),
    ],
)
def test_joint_state_reads_as_rclpy_writes(frame: str, names: list[str], position: list) -> None:
    """Stamp, frame, names and positions equal the message serialised (velocity after)."""
    msg = JointState(name=names, position=position, velocity=[9.0] * len(names))
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = -3, 999_999_999
    got = joint_state(serialize_message(msg))
    assert (got.header.stamp.sec, got.header.stamp.nanosec) == (-3, 999_999_999)
    assert got.header.frame_id == frame
    assert got.name == names and got.position == position


@pytest.mark.parametrize("frame", ["", "wall", "abc"])
def test_pose_stamped_reads_as_rclpy_writes(frame: str) -> None:
    """Position and orientation equal the message serialised, for frames of any length."""
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 34
    p, o = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = 0.1, -0.2, 3.0, 0.0, 0.6, 0.0, 0.8
    got = pose_stamped(serialize_message(msg))
    assert (got.header.frame_id, got.header.stamp.sec, got.header.stamp.nanosec) == (frame, 12, 34)
    gp, go = got.pose.position, got.pose.orientation
    assert (gp.x, gp.y, gp.z, go.x, go.y, go.z, go.w) == (0.1, -0.2, 3.0, 0.0, 0.6, 0.0, 0.8)


def test_truncated_or_foreign_bytes_raise_value_error() -> None:
    """Bytes cut short or without a CDR header are a ValueError, never a struct error."""
    data = serialize_message(JointState(name=["a", "b"], position=[1.0, 2.0]))
    for cut in (50, 30, 10, 6):  # in the positions, the names, the header, the stamp
        with pytest.raises(ValueError, match=r"CDR|string"):
            joint_state(data[:cut])
    with pytest.raises(ValueError, match="CDR encapsulation"):
        pose_stamped(b"\x07\x07\x00\x00" + bytes(64))

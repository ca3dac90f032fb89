"""The PoseStamped hop reader (and the bridge's JointState and PoseStamped views of the
codec) give what rclpy deserialises, and reject bad bytes with the codec's reasons."""

from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from pcrc_msgs_py.cdr.pose import read_pose_stamped
from pcrc_msgs_py.errors import MessageError
from pcrc_nodes.view.bridge import joint_state, pose_stamped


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


def test_big_endian_pose_goes_through_rclpy() -> None:
    """A CDR_BE PoseStamped (rosbags writes one) reads as its little-endian twin."""
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    t = ts.types
    msg = t["geometry_msgs/msg/PoseStamped"](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=5, nanosec=6), frame_id="wall"
        ),
        pose=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=1.25, y=-2.0, z=0.5),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.6, z=0.0, w=0.8),
        ),
    )
    be = bytes(ts.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped", little_endian=False))
    le = bytes(ts.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
    assert be[:2] == b"\x00\x00"
    assert read_pose_stamped(be) == read_pose_stamped(le)
    assert read_pose_stamped(le) == (5, 6, "wall", (1.25, -2.0, 0.5), (0.0, 0.6, 0.0, 0.8))


def test_truncated_or_foreign_bytes_are_rejected_with_a_reason() -> None:
    """Bytes cut short or without a CDR header raise MessageError (a ValueError) with one of
    the codec's reasons, never a struct error."""
    data = serialize_message(JointState(name=["a", "b"], position=[1.0, 2.0]))
    for cut in (50, 30, 10, 6):  # in the positions, the names, the header, the stamp
        with pytest.raises(MessageError, match="truncated"):
            joint_state(data[:cut])
    pose = serialize_message(PoseStamped())
    for cut in range(len(pose)):
        with pytest.raises(MessageError, match="truncated"):
            read_pose_stamped(pose[:cut])
    with pytest.raises(MessageError, match="bad_encapsulation"):
        pose_stamped(b"\x07\x07\x00\x00" + bytes(64))

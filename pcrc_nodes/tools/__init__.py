"""ROS 2 command-line tools on rclpy + rosbags, since the PyPI wheels ship no ``ros2`` CLI:
topic/node discovery, echo, hz, and rosbag2 record / play / info (standard bag format)."""

from __future__ import annotations

from pcrc_nodes.tools.bag_info import BagInfo, TopicSummary, format_bag_info, read_bag_info
from pcrc_nodes.tools.bag_play import BagPlayer
from pcrc_nodes.tools.bag_record import BagRecorder, RecordSummary, Storage
from pcrc_nodes.tools.errors import (
    BagError,
    FieldError,
    ToolError,
    TopicNotFoundError,
    UnknownTypeError,
)
from pcrc_nodes.tools.graph import RosSession, ros_session, spin_until

__all__ = [
    "BagError",
    "BagInfo",
    "BagPlayer",
    "BagRecorder",
    "FieldError",
    "RecordSummary",
    "RosSession",
    "Storage",
    "ToolError",
    "TopicNotFoundError",
    "TopicSummary",
    "UnknownTypeError",
    "format_bag_info",
    "read_bag_info",
    "ros_session",
    "spin_until",
]

"""Small bags built in a test's tmp_path with the rosbags Writer, and read back as rclpy
messages, for replay tests."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from rclpy.serialization import deserialize_message, serialize_message
from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.tools.types import get_message

__all__ = ["Stamped", "read_bag", "write_bag"]


class Stamped(NamedTuple):
    """One bag entry: topic, type name, bag time (ns) and the rclpy message."""

    topic: str
    type: str
    stamp: int
    msg: Any


def write_bag(
    path: Path,
    entries: Sequence[Stamped],
    *,
    storage: str = "mcap",
    qos: dict[str, list[Qos]] | None = None,
) -> Path:
    """Write ``entries`` to a new bag directory ``path`` (MCAP or sqlite3), rosbag2 version 8."""
    store = get_typestore(Stores.ROS2_JAZZY)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=8, storage_plugin=plugin) as writer:
        conns = {}
        for e in entries:
            if e.topic not in conns:
                conns[e.topic] = writer.add_connection(
                    e.topic,
                    e.type,
                    typestore=store,
                    offered_qos_profiles=(qos or {}).get(e.topic, []),
                )
            writer.write(conns[e.topic], e.stamp, serialize_message(e.msg))
    return path


def read_bag(path: Path) -> list[Stamped]:
    """Every message of the bag at ``path``, deserialized with rclpy, in bag order."""
    with Reader(path) as reader:
        return [
            Stamped(c.topic, c.msgtype, t, deserialize_message(raw, get_message(c.msgtype)))
            for c, t, raw in reader.messages()
        ]

"""A shipped bag with the bridge's derived channels added, so it looks in Foxglove as live does.

The bags carry no frames (there is no tf here), so the layout's 3-D panel is empty on them.
``export_bag`` copies every message of a rosbag2 bag unchanged (the same CDR bytes, the bag's
own ros2msg schemas, the same log times) into one MCAP file written by the Foxglove SDK, and adds
``<ns>/view/tf`` and ``<ns>/view/scene`` computed from the bag's joint states and nozzle poses
by the very code the live bridge runs (`Deriver`). ``pcrc view --bag BAG -o OUT.mcap``.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import foxglove
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.mcap import MCAPWriteOptions
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.errors import InputError
from pcrc_nodes.view.derive import Deriver, frame_transforms, stamp_ns
from pcrc_nodes.view.scene import CellGeometry
from pcrc_nodes.view.schemas import ros2msg_schema

__all__ = ["ExportResult", "export_bag"]


class ExportResult(NamedTuple):
    """What was written: messages copied, derived messages added, inputs skipped."""

    path: Path
    copied: int
    transforms: int
    scenes: int
    rejected: dict[str, int]


def export_bag(
    bag: Path,
    out: Path,
    *,
    namespace: str = "/anbot",
    tf_rate: float = 20.0,
    geometry: CellGeometry | None = None,
    overwrite: bool = False,
) -> ExportResult:
    """Copy ``bag`` into ``out`` (MCAP) adding the derived frames and scene at most
    ``tf_rate`` per second of bag time; raises `InputError` for an unreadable bag."""
    ns = namespace.rstrip("/")
    joints, pose = f"{ns}/joint_states", f"{ns}/nozzle/pose"
    deriver = Deriver(geometry)
    ctx = foxglove.Context()
    period = int(1e9 / tf_rate)
    copied = transforms = 0
    if out.exists() and not overwrite:
        raise InputError(f"{out}: exists; remove it or write elsewhere (-o)")
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as e:  # rosbags raises its own errors for a missing or broken bag
        raise InputError(f"{bag}: cannot open as a rosbag2 bag: {e}") from None
    try:
        options = MCAPWriteOptions(profile="ros2")
        with foxglove.open_mcap(
            out, allow_overwrite=overwrite, context=ctx, writer_options=options
        ):
            channels = {}
            for conn in reader.connections:
                text = conn.msgdef.data if conn.msgdef and conn.msgdef.data else None
                channels[conn.id] = foxglove.Channel(
                    conn.topic,
                    message_encoding="cdr",
                    schema=foxglove.Schema(
                        name=conn.msgtype,
                        encoding="ros2msg",
                        data=(text or ros2msg_schema(conn.msgtype)).encode(),
                    ),
                    context=ctx,
                )
            tf = FrameTransformsChannel(f"{ns}/view/tf", context=ctx)
            scene = SceneUpdateChannel(f"{ns}/view/scene", context=ctx)
            last = -period
            for conn, t_ns, raw in reader.messages():
                channels[conn.id].log(bytes(raw), log_time=t_ns)
                copied += 1
                if conn.topic == pose:
                    deriver.on_pose(reader.deserialize(raw, conn.msgtype))
                elif conn.topic == joints and t_ns - last >= period:
                    msg = reader.deserialize(raw, conn.msgtype)
                    frames = deriver.frames(msg)
                    if frames is None:
                        continue
                    last = t_ns
                    stamp = stamp_ns(msg)
                    tf.log(frame_transforms(stamp, frames), log_time=t_ns)
                    scene.log(deriver.scene(stamp), log_time=t_ns)
                    transforms += 1
    finally:
        reader.close()
    return ExportResult(out, copied, transforms, transforms, dict(deriver.rejected))

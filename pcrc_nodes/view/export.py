"""A shipped bag with the bridge's derived channels added, so it looks in Foxglove as live does.

The bags carry no frames (there is no tf here), so the layout's 3-D panel is empty on them.
``export_bag`` copies every message of a rosbag2 bag unchanged (the same CDR bytes, the bag's
own ros2msg schemas, the same log times) into one MCAP file written by the Foxglove SDK, and adds
``<ns>/view/tf`` and ``<ns>/view/scene`` computed from the bag's joint states and nozzle poses
by the very code the live bridge runs (`Deriver`). ``pcrc view --bag BAG -o OUT.mcap``.

The bag's namespace is resolved as the bag reader does (a topic's contract name stripped off,
`bag_namespace`) when the one asked for has no joint states, so bags recorded without a
namespace (the first Jexo bags) and with one export alike. A Jexo bag (its ``jexo/laser/pose``)
gets the Jexo's frames and scene and ``<ns>/view/grip_force`` (F_G of each raw grip frame); a
Jexo bag without joint states still gets the scene's wall, loops and laser point (``wall ->
laser_point`` from the recorded pose), with no arm.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import NamedTuple

import foxglove
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.mcap import MCAPWriteOptions

from pcrc_nodes.bags.damaged import damaged_bag
from pcrc_nodes.bags.io.opener import open_bag
from pcrc_nodes.bags.reader import split_topic
from pcrc_nodes.errors import InputError
from pcrc_nodes.view.derive import (
    GRIP_FORCE_SCHEMA,
    Deriver,
    GripForce,
    frame_transforms,
    kind_for_topics,
    stamp_ns,
)
from pcrc_nodes.view.scene import CellGeometry
from pcrc_nodes.view.schemas import ros2msg_schema

__all__ = ["ExportResult", "bag_namespace", "export_bag"]


class ExportResult(NamedTuple):
    """What was written: messages copied, derived messages added, inputs skipped."""

    path: Path
    copied: int
    transforms: int
    scenes: int
    rejected: dict[str, int]


def bag_namespace(topics: Iterable[str], preferred: str = "") -> str:
    """The namespace of a bag's topics: ``preferred`` if its joint states or authority are
    there, else the namespace of the first topic with a contract name (as `read_bag`)."""
    ns = preferred.rstrip("/")
    names = set(topics)
    if {f"{ns}/joint_states", f"{ns}/pcrc/authority"} & names:
        return ns
    for t in sorted(names):
        split = split_topic(t)
        if split is not None and split[1] in ("joint_states", "pcrc/authority"):
            return split[0]
    return ns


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
    ctx = foxglove.Context()
    period = int(1e9 / tf_rate)
    copied = transforms = 0
    if out.exists() and not overwrite:
        raise InputError(f"{out}: exists; remove it or write elsewhere (-o)")
    # through rosbags: the copy keeps every connection's message definition
    opened = open_bag(bag, prefer="rosbags")
    topics = set(opened.definitions)
    ns = bag_namespace(topics, namespace)
    kind = kind_for_topics(topics, ns, geometry)
    deriver = Deriver(kind=kind)
    joints = f"{ns}/joint_states"
    pose = f"{ns}/{kind.pose_topic or kind.marker_topic}"
    # a Jexo bag without joint states: the scene from the recorded laser point alone
    from_pose = kind.pose_topic is None and joints not in topics
    grip = GripForce() if kind.grip_force else None
    raw, tare = f"{ns}/grip/frame", f"{ns}/grip/tare_sum"
    try:
        with damaged_bag(bag):
            options = MCAPWriteOptions(profile="ros2")
            with foxglove.open_mcap(
                out, allow_overwrite=overwrite, context=ctx, writer_options=options
            ):
                channels = {}
                for name, (msgtype, text) in opened.definitions.items():
                    channels[name] = foxglove.Channel(
                        name,
                        message_encoding="cdr",
                        schema=foxglove.Schema(
                            name=msgtype,
                            encoding="ros2msg",
                            data=(text or ros2msg_schema(msgtype)).encode(),
                        ),
                        context=ctx,
                    )
                tf = FrameTransformsChannel(f"{ns}/view/tf", context=ctx)
                scene = SceneUpdateChannel(f"{ns}/view/scene", context=ctx)
                grip_ch = None
                if grip is not None:
                    grip_ch = foxglove.Channel(
                        f"{ns}/view/grip_force",
                        message_encoding="json",
                        schema=foxglove.Schema(
                            name="pcrc.GripForce",
                            encoding="jsonschema",
                            data=json.dumps(GRIP_FORCE_SCHEMA).encode(),
                        ),
                        context=ctx,
                    )
                last = -period
                for conn, t_ns, data in opened.messages():
                    channels[conn.topic].log(bytes(data), log_time=t_ns)
                    copied += 1
                    if grip is not None and grip_ch is not None and conn.topic in (raw, tare):
                        msg = opened.deserialize(data, conn.msgtype)
                        if conn.topic == tare:
                            grip.on_tare(msg)
                        elif (value := grip.on_frame(msg)) is not None:
                            grip_ch.log(json.dumps(value).encode(), log_time=t_ns)
                    if conn.topic == pose and (kind.pose_topic is not None or from_pose):
                        msg = opened.deserialize(data, conn.msgtype)
                        fresh = deriver.on_pose(msg) and t_ns - last >= period
                        if fresh and from_pose and deriver.nozzle is not None:
                            last = t_ns
                            stamp = stamp_ns(msg)
                            tf.log(frame_transforms(stamp, [deriver.nozzle]), log_time=t_ns)
                            scene.log(deriver.scene(stamp), log_time=t_ns)
                            transforms += 1
                    elif conn.topic == joints and t_ns - last >= period:
                        msg = opened.deserialize(data, conn.msgtype)
                        frames = deriver.frames(msg)
                        if frames is None:
                            continue
                        last = t_ns
                        stamp = stamp_ns(msg)
                        tf.log(frame_transforms(stamp, frames), log_time=t_ns)
                        scene.log(deriver.scene(stamp), log_time=t_ns)
                        transforms += 1
    except InputError:
        out.unlink(missing_ok=True)  # a half-written copy is no copy
        raise
    return ExportResult(out, copied, transforms, transforms, dict(deriver.rejected))

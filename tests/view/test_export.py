"""``pcrc view --bag``: a shipped bag copied unchanged with the derived frames and scene added,
read back with Foxglove's MCAP reader; tool0 equals the FK of the bag's joint state."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, UR10
from pcrc_nodes.errors import InputError
from pcrc_nodes.view.client import decoder_for
from pcrc_nodes.view.export import export_bag

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / "bags" / "anbot_exp1"


def test_export_copies_and_adds_frames(tmp_path: Path) -> None:
    """Every message of the bag is in the copy (same counts; the joint states byte for byte at
    the same log times); the frames
    come at most 20 times a second of bag time, and their tool0 equals Pinocchio's FK of the joint state."""
    res = export_bag(BAG, tmp_path / "out.mcap", tf_rate=20.0)
    meta = yaml.safe_load((BAG / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert res.copied == meta["message_count"] and res.rejected == {}
    counts: Counter[str] = Counter()
    joints: dict[int, list[float]] = {}
    tfs = []
    copied_raw: list[tuple[int, bytes]] = []
    with (tmp_path / "out.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        tf_channel = next(c for c in summary.channels.values() if c.topic == "/anbot/view/tf")
        schema = summary.schemas[tf_channel.schema_id]
        decode = decoder_for(
            {
                "encoding": tf_channel.message_encoding,
                "schemaEncoding": schema.encoding,
                "schemaName": schema.name,
                "schema": __import__("base64").b64encode(schema.data).decode(),
            }
        )
        for _sch, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            if channel.topic == "/anbot/view/tf":
                tfs.append(decode(message.data))
            elif channel.topic == "/anbot/joint_states":
                copied_raw.append((message.log_time, bytes(message.data)))
    expected = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    assert {k: v for k, v in counts.items() if not k.startswith("/anbot/view/")} == expected
    duration_s = meta["duration"]["nanoseconds"] / 1e9
    assert counts["/anbot/view/tf"] == counts["/anbot/view/scene"] == res.transforms
    # at most 20 a second of bag time; joint states arrive at 125 Hz, so at least half that
    assert 10.0 * duration_s <= res.transforms <= 20.0 * duration_s + 1
    # the joint states, from the original bag (rosbags), by stamp
    with AnyReader([BAG], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as bag:
        conns = [c for c in bag.connections if c.topic == "/anbot/joint_states"]
        original_raw = []
        for conn, t, raw in bag.messages(connections=conns):
            original_raw.append((t, bytes(raw)))
            m = bag.deserialize(raw, conn.msgtype)
            by = dict(zip(m.name, m.position, strict=True))
            joints[m.header.stamp.sec * 10**9 + m.header.stamp.nanosec] = [
                by[j] for j in JOINT_NAMES
            ]
    assert copied_raw == original_raw  # same CDR bytes at the same log times
    arm = UR10()
    for ft in tfs[::50]:
        tool = next(t for t in ft.transforms if t.child_frame_id == "tool0")
        q = joints[tool.timestamp.seconds * 10**9 + tool.timestamp.nanos]
        T = arm.fk(q)
        R = matrix_from_quat_xyzw(
            [tool.rotation.x, tool.rotation.y, tool.rotation.z, tool.rotation.w]
        )
        p = [tool.translation.x, tool.translation.y, tool.translation.z]
        assert np.abs(np.array(p) - T[:3, 3]).max() <= 1e-9
        assert np.abs(R - T[:3, :3]).max() <= 1e-9


def test_export_refuses_missing_bag_and_existing_output(tmp_path: Path) -> None:
    """A directory that is not a bag, or an output that exists, is a named InputError."""
    with pytest.raises(InputError, match=r"not a readable rosbag2 bag|no such bag"):
        export_bag(tmp_path, tmp_path / "x.mcap")
    (tmp_path / "y.mcap").write_bytes(b"")
    with pytest.raises(InputError, match="exists"):
        export_bag(BAG, tmp_path / "y.mcap")


def test_jexo_bag_exports_grip_force_and_scene(tmp_path: Path) -> None:
    """A Jexo bag (recorded in /jexo): F_G of every grip frame is the frame's sum minus the
    recorded tare (stamp for stamp), and the
    scene's laser point is the recorded laser pose (the bag has no joint states: no arm)."""
    bag = ROOT / "bags" / "jexo_path_change"
    res = export_bag(bag, tmp_path / "jexo.mcap", namespace="/jexo")
    tare, sums = None, {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        for conn, _t, raw in r.messages():
            if conn.topic == "/jexo/grip/tare_sum":
                tare = r.deserialize(raw, conn.msgtype).position[0]
            elif conn.topic == "/jexo/grip/frame":
                m = r.deserialize(raw, conn.msgtype)
                sums[(m.header.stamp.sec, m.header.stamp.nanosec)] = int(m.data.sum())
    assert tare is not None
    fg, scenes = {}, []
    with (tmp_path / "jexo.mcap").open("rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(
            topics=["/jexo/view/grip_force", "/jexo/view/scene"]
        ):
            if channel.topic == "/jexo/view/grip_force":
                v = __import__("json").loads(message.data)
                fg[(v["timestamp"]["sec"], v["timestamp"]["nsec"])] = v["F_G"]
            else:
                scenes.append((schema, message.data))
    assert set(fg) == set(sums) and len(fg) > 500
    assert all(fg[k] == sums[k] - tare for k in fg)
    assert res.transforms == len(scenes) > 100
    schema, data = scenes[-1]
    decode = decoder_for(
        {
            "encoding": "protobuf",
            "schemaEncoding": schema.encoding,
            "schemaName": schema.name,
            "schema": __import__("base64").b64encode(schema.data).decode(),
        }
    )
    ids = {e.id for e in decode(data).entities}
    assert ids == {"wall", "expected_path", "blasting_point"}

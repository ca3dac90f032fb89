"""`pcrc view` against a live ANBOT cell: a Foxglove WebSocket client decodes what the bridge
sends with the schemas it was sent, and the values equal what the graph (and `topic echo`)
carries; the tool0 transform equals Pinocchio's forward kinematics."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Image, JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.core.observe.kinematics import UR10
from pcrc_nodes.core.sim.anbot import BASE
from pcrc_nodes.launch.cell import ROOT, load_cell
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.view.client import FoxgloveClient, decoder_for
from tests.helpers.echoed import echo_heard_by_client
from tests.helpers.processes import PCRC, child
from tests.nodes.graph import collector, isolated_env

pytestmark = [pytest.mark.dds, pytest.mark.slow]

NS = "/anbot"
_PORT = re.compile(r"ws://127\.0\.0\.1:(\d+)")


def _cell(tmp: Path) -> Path:
    """The C4 cell of anbot_role_change plus the TMMAS grip publisher (for grip/frame)."""
    data = yaml.safe_load((ROOT / "config/cells/anbot_role_change.yaml").read_text())
    data["case_study"] = str(ROOT / data["case_study"])
    data["parameter_files"] = [
        str(ROOT / f) for f in [*data["parameter_files"], "config/grip.yaml"]
    ]
    data["restart"] = {"policy": "never"}
    data["nodes"].append(
        {"name": "grip_publisher", "executable": "pcrc-grip-publisher", "case_study": False}
    )
    path = tmp / "cell.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _port(view) -> int:
    assert view.wait_for_line(r"ws://127\.0\.0\.1:\d+", 60.0), view.err
    m = _PORT.search(view.err)
    assert m is not None
    return int(m[1])


def _seq(status) -> str:
    return next(kv.value for kv in status.values if kv.key == "seq")


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def test_client_decodes_what_the_graph_carries(tmp_path: Path) -> None:
    """Authority, control value, grip frames and frame transforms arrive over
    foxglove.websocket.v1 with ros2msg/protobuf schemas, equal to the ROS messages; tool0 equals
    Pinocchio's FK of the joint state of the same stamp to 1e-9."""
    env = isolated_env()
    cell, path = load_cell(str(_cell(tmp_path)))
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    with collector(env) as col:
        auth = col.listen(
            DiagnosticArray, f"{NS}/pcrc/authority", qos_profile(topic("pcrc/authority").qos)
        )
        cv = col.listen(
            JointState, f"{NS}/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
        )
        frames = col.listen(Image, f"{NS}/grip/frame", qos_profile(topic("grip/frame").qos))
        joints = col.listen(
            JointState, f"{NS}/joint_states", qos_profile(topic("joint_states").qos)
        )
        sup.start()
        try:
            with (
                child([*PCRC, "view", NS, "--port", "0"], env=env) as view,
                child([*PCRC, "sim", "anbot", "--scenario", "exp2", "-n", NS], env=env) as sim,
            ):
                client = FoxgloveClient(f"ws://127.0.0.1:{_port(view)}")
                assert client.subprotocol in ("foxglove.websocket.v1", "foxglove.sdk.v1")
                wanted = [
                    f"{NS}/pcrc/authority",
                    f"{NS}/pcrc/control_value",
                    f"{NS}/grip/frame",
                    f"{NS}/view/tf",
                ]

                def drain() -> None:  # the collector keeps up with 125 Hz joint states
                    for _ in range(50):
                        col.executor.spin_once(timeout_sec=0.0)

                def advertised() -> bool:
                    drain()
                    return all(client.channel(t) for t in wanted)

                assert client.poll_until(advertised, 90.0), (
                    sorted(c["topic"] for c in client.channels.values()),
                    view.err,
                )
                chans = {t: client.channel(t) for t in wanted}
                client.subscribe(c["id"] for c in chans.values())

                decode_frame = decoder_for(chans[f"{NS}/grip/frame"])

                def frames_in_both() -> int:
                    # best-effort frames: the collector and the throttled bridge each see a
                    # subset; wait until at least three stamps are in both (a condition, not time)
                    ros = {_stamp(m.header) for m in frames}
                    ids = client.messages.get(chans[f"{NS}/grip/frame"]["id"], [])
                    return sum(_stamp(decode_frame(m.payload).header) in ros for m in ids)

                def enough() -> bool:
                    drain()
                    return (
                        all(len(client.messages.get(c["id"], [])) >= 5 for c in chans.values())
                        and frames_in_both() >= 3
                    )

                assert client.poll_until(enough, 90.0), (
                    {t: len(client.messages.get(c["id"], [])) for t, c in chans.items()},
                    view.err,
                    sim.err,
                )
                # `pcrc topic echo` of the latched authority names a seq the client also decoded
                # (tests/helpers/echoed.py: the SDK drops a slow client's oldest messages, so
                # it may echo up to three times)
                auth_ch = chans[f"{NS}/pcrc/authority"]
                e_status, tried = echo_heard_by_client(
                    f"{NS}/pcrc/authority", client, auth_ch["id"], decoder_for(auth_ch), env, drain
                )
                e_seq = str(tried[-1])
                client.close()
        finally:
            sup.stop()

    # schemas as advertised
    assert chans[f"{NS}/pcrc/authority"]["schemaEncoding"] == "ros2msg"
    assert chans[f"{NS}/pcrc/authority"]["encoding"] == "cdr"
    assert chans[f"{NS}/view/tf"]["schemaName"] == "foxglove.FrameTransforms"
    dec = {t: decoder_for(c) for t, c in chans.items()}
    got = {t: [dec[t](m.payload) for m in client.messages[c["id"]]] for t, c in chans.items()}

    # authority: every decoded message equals the ROS message of the same seq
    # (latched with depth 1: the collector may miss one between two ticks, as may the client)
    ros_auth = {(_seq(m.status[0]), m.status[0].hardware_id): m for m in auth}
    same_auth = 0
    for d in got[f"{NS}/pcrc/authority"]:
        r = ros_auth.get((_seq(d.status[0]), d.status[0].hardware_id))
        if r is None:
            continue
        assert d.status[0].message == r.status[0].message
        assert [(kv.key, kv.value) for kv in d.status[0].values] == [
            (kv.key, kv.value) for kv in r.status[0].values
        ]
        same_auth += 1
    assert same_auth >= 3
    decoded_seqs = {_seq(d.status[0]): d for d in got[f"{NS}/pcrc/authority"]}
    assert e_seq in decoded_seqs, (e_seq, sorted(decoded_seqs))
    d0 = decoded_seqs[e_seq].status[0]
    assert (d0.message, d0.hardware_id) == (e_status["message"], e_status["hardware_id"])
    assert [(kv.key, kv.value) for kv in d0.values] == [
        (kv["key"], kv["value"]) for kv in e_status["values"]
    ]

    # control value: names and values equal the ROS message of the same stamp
    ros_cv = {_stamp(m.header): m for m in cv}
    matched = 0
    for d in got[f"{NS}/pcrc/control_value"]:
        r = ros_cv.get(_stamp(d.header))
        if r is not None:
            assert list(d.name) == list(r.name)
            assert list(d.position) == list(r.position)
            matched += 1
    assert matched >= 3

    # grip frames: the 10x16 pressure image, byte for byte
    ros_frames = {_stamp(m.header): bytes(m.data) for m in frames}
    same = [d for d in got[f"{NS}/grip/frame"] if ros_frames.get(_stamp(d.header)) == bytes(d.data)]
    assert len(same) >= 3 and all(
        (d.height, d.width, d.encoding) == (10, 16, "mono8") for d in same
    )

    # frame transforms: tool0 from Pinocchio FK of the joint state with the same stamp
    arm = UR10()
    ros_q = {_stamp(m.header): dict(zip(m.name, m.position, strict=True)) for m in joints}
    checked = 0
    for ft in got[f"{NS}/view/tf"]:
        by_child = {t.child_frame_id: t for t in ft.transforms}
        base = by_child["base_link"]
        assert base.parent_frame_id == "wall"
        assert np.allclose(
            [base.translation.x, base.translation.y, base.translation.z], BASE[:3, 3], atol=1e-12
        )
        tool = by_child["tool0"]
        assert tool.parent_frame_id == "base_link"
        stamp = tool.timestamp.seconds * 1_000_000_000 + tool.timestamp.nanos
        q = ros_q.get(stamp)
        if q is None:
            continue
        T = arm.fk(
            [
                q[j]
                for j in (
                    "shoulder_pan_joint",
                    "shoulder_lift_joint",
                    "elbow_joint",
                    "wrist_1_joint",
                    "wrist_2_joint",
                    "wrist_3_joint",
                )
            ]
        )
        p = np.array([tool.translation.x, tool.translation.y, tool.translation.z])
        R = matrix_from_quat_xyzw(
            [tool.rotation.x, tool.rotation.y, tool.rotation.z, tool.rotation.w]
        )
        assert np.abs(p - T[:3, 3]).max() <= 1e-9
        assert np.abs(R - T[:3, :3]).max() <= 1e-9
        checked += 1
    assert checked >= 3, f"{checked} transforms matched a joint state by stamp"

"""`pcrc view /jexo` against the live Jexo exoskeleton cell (simulator, rules, mux): a Foxglove
WebSocket client decodes the Jexo's frame transforms, its raw grip frames, its F_G and its
authority with the schemas it was sent; the values equal what the graph (and `topic echo`)
carries (the ROS markers too), and the laser_point frame derived from the joint states through the Jexo URDF lands on
the simulator's own laser point of the same stamp to 1e-9."""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image, JointState
from visualization_msgs.msg import MarkerArray

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.core.jexo.guidance import PATHS
from pcrc_nodes.core.jexo.pointing import AIM0
from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.view.client import FoxgloveClient, decoder_for
from pcrc_nodes.view.jexo import standoff_from_elbow
from tests.helpers.echoed import echo_heard_by_client
from tests.helpers.processes import PCRC, child
from tests.nodes.graph import collector, isolated_env

pytestmark = [pytest.mark.dds, pytest.mark.slow]

NS = "/jexo"
_PORT = re.compile(r"ws://127\.0\.0\.1:(\d+)")
AUTH, RAW, TF, FG = (
    f"{NS}/pcrc/authority",
    f"{NS}/grip/frame",
    f"{NS}/view/tf",
    f"{NS}/view/grip_force",
)


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _seq(status) -> str:
    return next(kv.value for kv in status.values if kv.key == "seq")


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


def test_client_decodes_the_jexo_cell(tmp_path: Path) -> None:
    """Authority, raw grip frames, F_G and frame transforms arrive over the Foxglove WebSocket
    protocol, equal to the ROS messages; laser_point equals jexo/laser/pose to 1e-9 and the
    hand equals the pointing model of the joint state with the same stamp."""
    env = isolated_env()
    cell, path = load_cell("jexo_assist")
    assert cell.namespace == NS
    # the cell as shipped; its session outlasts a slow start on a loaded machine, and a crash
    # is not hidden by a restart
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, "duration": 300.0}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    restart = cell.restart.model_copy(update={"policy": "never"})
    cell = cell.model_copy(update={"nodes": nodes, "restart": restart})
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    with collector(env) as col:
        auth = col.listen(DiagnosticArray, AUTH, qos_profile(topic("pcrc/authority").qos))
        frames = col.listen(Image, RAW, qos_profile(topic("grip/frame").qos))
        joints = col.listen(
            JointState, f"{NS}/joint_states", qos_profile(topic("joint_states").qos)
        )
        poses = col.listen(
            PoseStamped, f"{NS}/jexo/laser/pose", qos_profile(topic("jexo/laser/pose").qos)
        )
        tares = col.listen(
            JointState, f"{NS}/grip/tare_sum", qos_profile(topic("grip/tare_sum").qos)
        )
        latched = QoSProfile(
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        markers = col.listen(MarkerArray, f"{NS}/view/markers", latched)
        with child([*PCRC, "view", NS, "--port", "0"], env=env) as view:
            sup.start()
            try:
                assert view.wait_for_line(r"ws://127\.0\.0\.1:\d+", 60.0), view.err
                m = _PORT.search(view.err)
                assert m is not None
                client = FoxgloveClient(f"ws://127.0.0.1:{m[1]}")
                assert client.subprotocol in ("foxglove.websocket.v1", "foxglove.sdk.v1")
                wanted = [AUTH, RAW, TF, FG]

                last_drain = [0.0]

                def drain() -> None:  # the collector keeps up with 100 Hz joint states
                    if time.monotonic() - last_drain[0] < 0.02:
                        return  # between two client frames: let the client read on
                    last_drain[0] = time.monotonic()
                    for _ in range(50):
                        col.executor.spin_once(timeout_sec=0.0)

                def advertised() -> bool:
                    drain()
                    return all(client.channel(t) for t in wanted)

                assert client.poll_until(advertised, 60.0), (
                    sorted(c["topic"] for c in client.channels.values()),
                    view.err,
                    sup.poll(),
                )
                chans = {t: client.channel(t) for t in wanted}
                client.subscribe(c["id"] for c in chans.values())
                decode_raw = decoder_for(chans[RAW])

                def frames_in_both() -> int:
                    # best-effort frames: the collector and the throttled bridge each see a
                    # subset; wait until three stamps are in both (a condition, not time)
                    ros = {_stamp(f.header) for f in frames}
                    ids = client.messages.get(chans[RAW]["id"], [])
                    return sum(_stamp(decode_raw(x.payload).header) in ros for x in ids)

                decode_tf = decoder_for(chans[TF])
                tf_stamps: list[int] = []  # the laser point's stamp of each transform, in order

                def tf_in_both() -> int:
                    # the collector may drop joint states or poses on a loaded machine (its
                    # queue is the contract's depth): wait until three transforms have both
                    for x in client.messages.get(chans[TF]["id"], [])[len(tf_stamps) :]:
                        ts = decode_tf(x.payload).transforms
                        laser = next(t.timestamp for t in ts if t.child_frame_id == "laser_point")
                        tf_stamps.append(laser.seconds * 1_000_000_000 + laser.nanos)
                    q = {_stamp(j.header) for j in joints}
                    p = {_stamp(m.header) for m in poses}
                    return sum(s in q and s in p for s in tf_stamps)

                def enough() -> bool:
                    drain()
                    return (
                        all(len(client.messages.get(c["id"], [])) >= 5 for c in chans.values())
                        and frames_in_both() >= 3
                        and tf_in_both() >= 3
                        and bool(tares)
                        and bool(markers)
                    )

                assert client.poll_until(enough, 60.0), (
                    {t: len(client.messages.get(c["id"], [])) for t, c in chans.items()},
                    view.err,
                    sup.poll(),
                )
                decode_auth = decoder_for(chans[AUTH])
                # the echoed message, heard by the client too (tests/helpers/echoed.py: the
                # SDK drops a slow client's oldest messages, so it may echo up to three times)
                e_status, tried = echo_heard_by_client(
                    AUTH, client, chans[AUTH]["id"], decode_auth, env, drain
                )
                e_seq = str(tried[-1])
                print(f"echoed seqs {tried}")
                drain()
                client.close()
            finally:
                sup.stop()

    assert chans[AUTH]["schemaEncoding"] == "ros2msg" and chans[AUTH]["encoding"] == "cdr"
    assert chans[RAW]["schemaName"] == "sensor_msgs/msg/Image"
    assert chans[TF]["schemaName"] == "foxglove.FrameTransforms"
    assert (chans[FG]["encoding"], chans[FG]["schemaEncoding"]) == ("json", "jsonschema")
    dec = {t: decoder_for(c) if t != FG else None for t, c in chans.items()}
    got = {
        t: [
            dec[t](x.payload) if dec[t] else json.loads(x.payload) for x in client.messages[c["id"]]
        ]
        for t, c in chans.items()
    }

    # authority: each decoded message equals the ROS message of the same seq; the echoed one
    ros_auth = {_seq(a.status[0]): a for a in auth}
    same = 0
    for d in got[AUTH]:
        r = ros_auth.get(_seq(d.status[0]))
        if r is not None:
            assert (d.status[0].message, d.status[0].hardware_id) == (
                r.status[0].message,
                r.status[0].hardware_id,
            )
            assert [(kv.key, kv.value) for kv in d.status[0].values] == [
                (kv.key, kv.value) for kv in r.status[0].values
            ]
            same += 1
    assert same >= 3
    d0 = next(d for d in got[AUTH] if _seq(d.status[0]) == e_seq).status[0]
    assert (d0.message, d0.hardware_id) == (e_status["message"], e_status["hardware_id"])
    assert [(kv.key, kv.value) for kv in d0.values] == [
        (kv["key"], kv["value"]) for kv in e_status["values"]
    ]

    # raw grip frames byte for byte; F_G = the frame's sum minus the latched tare
    ros_frames = {_stamp(f.header): bytes(f.data) for f in frames}
    same_frames = [d for d in got[RAW] if ros_frames.get(_stamp(d.header)) == bytes(d.data)]
    assert len(same_frames) >= 3
    assert all((d.height, d.width, d.encoding) == (10, 16, "mono8") for d in same_frames)
    tare = dict(zip(tares[-1].name, tares[-1].position, strict=True))["tare_sum"]
    fg_checked = 0
    for v in got[FG]:
        data = ros_frames.get(v["timestamp"]["sec"] * 1_000_000_000 + v["timestamp"]["nsec"])
        if data is not None:
            assert v["F_G"] == sum(data) - tare
            fg_checked += 1
    assert fg_checked >= 1

    # the ROS markers for RViz: the wall and both loops, in the wall frame
    wall, *loops = markers[-1].markers
    assert {m.header.frame_id for m in markers[-1].markers} == {"wall"}
    assert wall.type == wall.CUBE and len(loops) == 2
    assert [(p.x, p.y) for p in loops[1].points][:4] == [tuple(v) for v in PATHS[1].tolist()]

    # frames: laser_point from the joint states equals the simulator's laser point; the hand
    # is the shoulder (aim point + stand-off) plus the stand-off along the beam
    ros_q = {_stamp(j.header): dict(zip(j.name, j.position, strict=True)) for j in joints}
    ros_p = {_stamp(p.header): _vec(p.pose.position) for p in poses}
    checked = 0
    for ft in got[TF]:
        by_child = {t.child_frame_id: t for t in ft.transforms}
        assert by_child["jexo_aim"].parent_frame_id == "wall"
        assert np.allclose(_vec(by_child["jexo_aim"].translation)[:2], AIM0, atol=1e-12)
        laser, hand = by_child["laser_point"], by_child["jexo_hand"]
        assert (laser.parent_frame_id, hand.parent_frame_id) == ("wall", "jexo_aim")
        stamp = laser.timestamp.seconds * 1_000_000_000 + laser.timestamp.nanos
        q, p = ros_q.get(stamp), ros_p.get(stamp)
        if q is None or p is None:
            continue
        assert np.abs(_vec(laser.translation) - p).max() <= 1e-9
        pan, tilt, elbow = q["jexo_shoulder_pan"], q["jexo_shoulder_tilt"], q["jexo_elbow"]
        s = standoff_from_elbow(elbow)
        beam = np.array(
            [math.sin(pan) * math.cos(tilt), math.sin(tilt), -math.cos(pan) * math.cos(tilt)]
        )
        assert np.abs(_vec(hand.translation) - (np.array([0.0, 0.0, s]) + s * beam)).max() <= 1e-9
        R = matrix_from_quat_xyzw(
            [laser.rotation.x, laser.rotation.y, laser.rotation.z, laser.rotation.w]
        )
        assert np.abs(R[:, 2] - beam).max() <= 1e-9
        checked += 1
    assert checked >= 3, f"{checked} transforms matched a joint state and a laser pose by stamp"

"""A Jexo bag with the messages the assist node must reject, for live-equals-replay tests:
jexo_mixed's node inputs up to 13 s (the A2 and A3 handovers) in the replay's order, each
fault a changed copy of a recorded message sent again after the next one of its topic, and
the human-started reaction relabelled ``unexpected`` in its header.frame_id (its kind value
stays -1)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import KeyValue
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from pcrc_msgs_py.cdr.joint_state import encode_named_values
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.bags.io.rawmcap import read_mcap
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.tools.types import get_message

__all__ = ["FAULTS", "faulted_bag"]

SOURCE = ROOT / "bags" / "jexo_mixed"
#: the node's inputs in the replay's order at equal stamps (grip/sum: the replay's figures)
ORDER = (
    "grip/sum",
    "grip/frame",
    "grip/reaction",
    "pcrc/arbiter/authority",
    "jexo/laser/pose",
    "handlebar/wrench",
)
END_NS = 13_000_000_000  # up to just past the A3 handover at 12.11 s: two events, six changes
_NS = 1_000_000_000
STORE = get_typestore(Stores.ROS2_JAZZY)


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * _NS + int(msg.header.stamp.nanosec)


def _when(topic: str, msg: Any) -> int:
    """When the assist rules act on the message: a reaction when it was decided."""
    if topic == "grip/reaction":
        return round(dict(zip(msg.name, msg.position, strict=True))["decided_s"] * _NS)
    return _stamp_ns(msg)


def _recorded() -> list[tuple[str, str, Any]]:
    """jexo_mixed's node inputs up to END_NS as rclpy messages, in the replay's order."""
    names = {f"/jexo/{t}": t for t in ORDER}
    raw = read_mcap(sorted(SOURCE.glob("*.mcap")), lambda t: t in names)
    rows = []
    for topic, rt in raw.topics.items():
        mtype = get_message(rt.msgtype)
        for k, (s, e) in enumerate(zip(rt.starts.tolist(), rt.ends.tolist(), strict=True)):
            msg = deserialize_message(raw.data[s:e], mtype)
            name = names[topic]
            when = _when(name, msg)
            if when <= END_NS:
                rows.append((when, ORDER.index(name), int(rt.log_times[k]), name, rt.msgtype, msg))
    rows.sort(key=lambda r: r[:3])
    return [(name, mtype, msg) for *_, name, mtype, msg in rows]


def _copy(msg: Any) -> Any:
    return deserialize_message(serialize_message(msg), type(msg))


def _nth(msgs: list[tuple[str, str, Any]], topic: str, when_s: float) -> int:
    """The index of the first ``topic`` message acted on at or after ``when_s``."""
    return next(i for i, (t, _, m) in enumerate(msgs) if t == topic and _when(t, m) >= when_s * _NS)


#: A fault: (what the node must count, or "" for accepted, topic, where: s, change)
Fault = tuple[str, str, float, Callable[[Any], Any]]


def _set(**fields: Any) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        for k, v in fields.items():
            setattr(m, k, v)
        return m

    return change


def _cell(value: int) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        data = bytearray(m.data)
        data[7] = value
        m.data = bytes(data)
        return m

    return change


def _force(x: float) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        m.wrench.force.x = x
        return m

    return change


def _pose_x(x: float) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        m.pose.position.x = x
        return m

    return change


def _value(name: str, v: float) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        pos = list(m.position)
        pos[list(m.name).index(name)] = v
        m.position = pos
        return m

    return change


def _restamped(change: Callable[[Any], Any], ns: int) -> Callable[[Any], Any]:
    def restamp(m: Any) -> Any:
        m = change(m)
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, _NS)
        return m

    return restamp


def _status(**fields: Any) -> Callable[[Any], Any]:
    def change(m: Any) -> Any:
        st = m.status[0]
        for k, v in fields.items():
            if k == "Omega":
                st.values = [
                    KeyValue(key=kv.key, value=v if kv.key == "Omega" else kv.value)
                    for kv in st.values
                ]
            else:
                setattr(st, k, v)
        return m

    return change


def _no_status(m: Any) -> Any:
    m.status = []
    return m


def _stamp_zero(m: Any) -> Any:
    m.header.stamp.sec, m.header.stamp.nanosec = 0, 0
    return m


#: Each fault is a copy of the message of ``topic`` at ``where`` (s), changed, and sent again
#: after the next message of that topic (so a copy left unchanged is a repeated stamp, and
#: arrives after a newer one).
FAULTS: list[Fault] = [
    ("grip_frame.stamp_not_increasing", "grip/frame", 3.0, lambda m: m),
    ("grip_frame.out_of_range", "grip/frame", 3.2, _cell(200)),
    ("grip_frame.bad_encoding", "grip/frame", 3.4, _set(encoding="rgb8")),
    ("grip_frame.bad_shape", "grip/frame", 3.6, _set(height=16, width=10)),
    ("grip_frame.zero_or_negative_stamp", "grip/frame", 3.8, _stamp_zero),
    ("handlebar.stamp_not_increasing", "handlebar/wrench", 4.0, lambda m: m),
    ("handlebar.non_finite", "handlebar/wrench", 4.5, _force(math.nan)),
    ("laser_pose.non_finite", "jexo/laser/pose", 4.6, _pose_x(math.inf)),
    ("laser_pose.stamp_not_increasing", "jexo/laser/pose", 4.7, lambda m: m),
    ("reaction.stamp_not_increasing", "grip/reaction", 5.0, lambda m: m),
    # (restamped after the last reaction: a copy's own stamp is not after it, so the stamp
    # checks, which come first, would reject it before its kind is read)
    ("reaction.bad_kind", "grip/reaction", 5.0, _restamped(_value("kind", 0.5), END_NS - 1)),
    ("reaction.non_finite", "grip/reaction", 5.0, _value("peak", math.nan)),
    ("confidence.bad_authority", "pcrc/arbiter/authority", 6.0, _status(message="MAYBE")),
    ("confidence.non_finite", "pcrc/arbiter/authority", 7.0, _status(Omega="nan")),
    ("confidence.not_authority", "pcrc/arbiter/authority", 8.0, _no_status),
]


def faulted_bag(tmp_path: Path) -> tuple[Path, dict[str, int]]:
    """The bag with every fault, and the rejections they must give. The human-started
    reaction at 5.26 s also names the other kind in its header.frame_id (accepted: the node
    reads the kind value)."""
    msgs = _recorded()
    human = _nth(msgs, "grip/reaction", 5.0)
    assert msgs[human][2].header.frame_id == "human_initiated"
    msgs[human][2].header.frame_id = "unexpected"
    want: dict[str, int] = {}
    for what, topic, at, change in sorted(FAULTS, key=lambda f: -f[2]):  # later ones first
        i = _nth(msgs, topic, at)
        bad = change(_copy(msgs[i][2]))
        after = next(k for k in range(i + 1, len(msgs)) if msgs[k][0] == topic)
        msgs.insert(after + 1, (topic, msgs[i][1], bad))
        want[what] = want.get(what, 0) + 1
    return _write(tmp_path / "faulted", msgs), want


def _serialize(msg: Any) -> bytes:
    """What a publisher puts on the wire: a JointState as pcrc's named-values publishers
    encode it (rclpy's serialize_message leaves 8 bytes after empty float64 sequences, which
    rosbags refuses as a size mismatch), anything else by rclpy."""
    if isinstance(msg, JointState):
        return encode_named_values(
            NamedValues(
                _stamp_ns(msg),
                tuple(msg.name),
                tuple(msg.position),
                tuple(msg.velocity),
                tuple(msg.effort),
                msg.header.frame_id,
            )
        )
    return bytes(serialize_message(msg))


def _write(path: Path, msgs: list[tuple[str, str, Any]]) -> Path:
    """A rosbag2 MCAP bag of the messages under the cell's namespace, logged in order."""
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conns: dict[str, Any] = {}
        for k, (topic, mtype, msg) in enumerate(msgs):
            if topic not in conns:
                conns[topic] = w.add_connection(f"/jexo/{topic}", mtype, typestore=STORE)
            w.write(conns[topic], k + 1, _serialize(msg))
    return path

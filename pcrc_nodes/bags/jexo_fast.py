"""The Jexo replay's inputs read fast: the raw messages of the bag's MCAP file
(:func:`~pcrc_nodes.bags.rawmcap.read_mcap`, no rosbags metadata parsing) and only the fields
the assist pipeline reads, a whole topic at a time, straight from the CDR bytes
(:mod:`pcrc_nodes.core.stream.cdr`). It gives the events :func:`pcrc_nodes.bags.jexo._inputs`
builds through rosbags, in the same order (a test pins it on every shipped bag).

A message that is not valid CDR for its type, or lacks a field the replay reads, is an
:class:`~pcrc_nodes.errors.InputError` naming the topic, the message and the reason (the
rosbags path raises on it too, but with rosbags' own exception).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.bags.jexo import (
    _ARBITER,
    _FRAME,
    _NS,
    _ORDER,
    _POSE,
    _REACTION,
    _SUM,
    _WRENCH,
    Event,
    _kind,
    contract_name,
)
from pcrc_nodes.bags.rawmcap import McapError, RawBag, read_mcap
from pcrc_nodes.core.stream import cdr
from pcrc_nodes.errors import InputError

__all__ = ["fast_inputs"]

_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
#: the numeric fields read per input (strings come with every group)
_FIELDS = {
    _SUM: ("position",),
    _FRAME: ("height", "width", "data"),
    _REACTION: ("position",),
    _POSE: ("pose.position.x", "pose.position.y"),
    _WRENCH: ("wrench.force.x", "wrench.force.y", "wrench.force.z"),
}
#: the message type each input must have
_TYPES = {
    _SUM: "sensor_msgs/msg/JointState",
    _FRAME: "sensor_msgs/msg/Image",
    _REACTION: "sensor_msgs/msg/JointState",
    _ARBITER: "diagnostic_msgs/msg/DiagnosticArray",
    _POSE: "geometry_msgs/msg/PoseStamped",
    _WRENCH: "geometry_msgs/msg/WrenchStamped",
}


class _FallbackError(Exception):
    """The bag holds what this reader does not handle: the rosbags path reads it."""


def fast_inputs(bag: Path) -> list[Event] | None:
    """The replay's input events of ``bag``, sorted as :func:`pcrc_nodes.bags.jexo._inputs`
    sorts them, or None when the bag is not one this reader handles (the caller then uses
    rosbags); InputError names a malformed message."""
    from pcrc_nodes.bags.reader import _mcap_files

    files = _mcap_files(Path(bag))
    if files is None:
        return None
    names: dict[str, int] = {}

    def want(topic: str) -> bool:
        name = contract_name(topic, _ORDER)
        if name not in _ORDER:
            return False
        names[topic] = _ORDER.index(name)
        return True

    try:
        raw = read_mcap(files, want)
        return _events(bag, raw, names)
    except (McapError, _FallbackError):
        return None


def _events(bag: Path, raw: RawBag, names: dict[str, int]) -> list[Event]:
    stamps: list[NDArray[np.int64]] = []
    codes: list[NDArray[np.int64]] = []
    logged: list[NDArray[np.int64]] = []
    values: list[Any] = []
    for topic, rt in raw.topics.items():
        key = names[topic]
        if rt.msgtype != _TYPES[key]:
            raise _FallbackError(f"{topic}: {rt.msgtype}")
        where = f"{bag}: {topic}"
        if key == _ARBITER:
            stamp, vals = _decisions(where, raw.data, rt.starts, rt.ends)
        else:
            stamp, vals = _decode(where, key, raw.data, rt.starts, rt.ends)
        stamps.append(stamp)
        codes.append(np.full(len(stamp), key, dtype=np.int64))
        logged.append(rt.log_times)
        values += vals
    if not stamps:
        return []
    stamp = np.concatenate(stamps)
    code = np.concatenate(codes)
    # ties: by topic, then in log-time order (a topic recorded under two names: merged)
    order = np.lexsort((np.concatenate(logged), code, stamp))
    s, c = stamp.tolist(), code.tolist()
    return [(s[i], c[i], values[i]) for i in order.tolist()]


def _fail(where: str, index: int, reason: str) -> InputError:
    return InputError(f"{where}: message {index}: {reason}")


def _decode(
    where: str, code: int, data: bytes, starts: NDArray[np.int64], ends: NDArray[np.int64]
) -> tuple[NDArray[np.int64], list[Any]]:
    """(stamps, values) of one fixed-layout input topic, in log-time order."""
    out = cdr.decode(data, starts, ends, cdr.SCHEMAS[_TYPES[code]], (*_STAMP, *_FIELDS[code]))
    if out.fallback:
        raise _FallbackError(where)
    if out.errors:
        i, _reason, detail = out.errors[0]
        raise _fail(where, i, detail)
    n = len(starts)
    stamp = np.zeros(n, dtype=np.int64)
    vals: list[Any] = [None] * n
    for g in out.groups:
        v = g.numbers
        stamp[g.index] = v["header.stamp.sec"][:, 0].astype(np.int64) * _NS + v[
            "header.stamp.nanosec"
        ][:, 0].astype(np.int64)
        idx = g.index.tolist()
        if code == _POSE:
            rows: list[Any] = list(
                zip(
                    v["pose.position.x"][:, 0].tolist(),
                    v["pose.position.y"][:, 0].tolist(),
                    strict=True,
                )
            )
        elif code == _WRENCH:
            fx, fy, fz = (v[f"wrench.force.{a}"][:, 0] for a in "xyz")
            rows = list(
                zip(fx.tolist(), fy.tolist(), fz.tolist(), np.hypot(fx, fy).tolist(), strict=True)
            )
        elif code == _FRAME:
            rows = _frames(where, g)
        else:
            rows = _named(where, code, g, stamp)
        for i, r in zip(idx, rows, strict=True):
            vals[i] = r
    return stamp, vals


def _frames(where: str, g: cdr.Group) -> list[NDArray[np.uint8]]:
    """Each message's data as its height x width frame."""
    data = g.numbers["data"]
    h = g.numbers["height"][:, 0]
    w = g.numbers["width"][:, 0]
    bad = np.flatnonzero(h.astype(np.int64) * w != data.shape[1])
    if len(bad):
        k = int(bad[0])
        raise _fail(
            where, int(g.index[k]), f"{h[k]} x {w[k]} frame with {data.shape[1]} data bytes"
        )
    if len(set(h.tolist())) == 1 and len(set(w.tolist())) == 1:
        return list(data.reshape(len(data), int(h[0]), int(w[0])))
    return [row.reshape(int(a), int(b)) for row, a, b in zip(data, h, w, strict=True)]


def _named(where: str, code: int, g: cdr.Group, stamp: NDArray[np.int64]) -> list[Any]:
    """grip/sum's F_G, or a reaction's kind with its stamp set to when it was decided."""
    names = g.strings["name"]
    pos = g.numbers["position"]
    if len(names) != pos.shape[1]:
        raise _fail(where, int(g.index[0]), f"{len(names)} names but {pos.shape[1]} positions")
    col = {n: k for k, n in enumerate(names)}
    if code == _SUM:
        if "F_G" not in col:
            return [None] * len(pos)
        return pos[:, col["F_G"]].tolist()  # type: ignore[no-any-return]
    if "decided_s" in col:
        decided = pos[:, col["decided_s"]].tolist()
    else:
        decided = (stamp[g.index] / _NS).tolist()
    stamp[g.index] = [round(float(d) * _NS) for d in decided]
    kind = _kind(str(g.strings["header.frame_id"]))
    return [kind] * len(pos)


def _decision_field(path: str) -> bool:
    """The fields of an arbiter decision the replay reads."""
    return path.startswith(("header.stamp.", "status[0].values[")) or path == "status[0].message"


def _decisions(
    where: str, data: bytes, starts: NDArray[np.int64], ends: NDArray[np.int64]
) -> tuple[NDArray[np.int64], list[Any]]:
    """(stamps, (authority, reason)) of the arbiter's decisions, walked in lockstep
    (:func:`~pcrc_nodes.core.stream.cdr.read_all`: their strings differ from one message to
    the next, so no template groups them)."""
    rows = cdr.read_all(data, starts, ends, cdr.SCHEMAS[_TYPES[_ARBITER]], _decision_field)
    if rows.fallback:
        raise _FallbackError(where)
    if rows.errors:
        i, _reason, detail = rows.errors[0]
        raise _fail(where, i, detail)
    stamps: list[int] = []
    vals: list[Any] = []
    for i, m in enumerate(rows.values):
        if m is None or "status[0].message" not in m:  # (None: only if rejected, raised above)
            raise _fail(where, i, "no status")
        stamps.append(m["header.stamp.sec"][0] * _NS + m["header.stamp.nanosec"][0])
        reason = ""
        k = 0
        while f"status[0].values[{k}].key" in m:
            if m[f"status[0].values[{k}].key"] == "reason":
                reason = m[f"status[0].values[{k}].value"]  # the last one, as a dict keeps
            k += 1
        vals.append((m["status[0].message"], reason))
    return np.array(stamps, dtype=np.int64), vals

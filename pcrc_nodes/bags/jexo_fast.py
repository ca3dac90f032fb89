"""The Jexo replay's inputs read fast: the raw messages of the bag's MCAP file
(:func:`~pcrc_nodes.bags.io.opener.open_bag`, no rosbags metadata parsing) and only the fields
the assist pipeline reads, a whole topic at a time, straight from the CDR bytes
(:mod:`pcrc_msgs_py.cdr.columns`), each message through the assist node's own checks (the
contract's decoders' field-level checks in ``pcrc_msgs_py``, then the stamp checks of
:class:`~pcrc_nodes.core.jexo.inputs.AssistInputs`). It gives the events and rejections
:func:`pcrc_nodes.bags.jexo._inputs` gives through rosbags, in the same order (a test pins it
on every shipped bag and on bags with bad messages).

A message that is not valid CDR for its type, or a grip/sum whose values do not line up (the
figures' F_G, not a node input), is an :class:`~pcrc_nodes.errors.InputError` naming the
topic, the message and the reason (the rosbags path raises on it too, but with rosbags' own
exception).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pcrc_msgs_py.authority import authority_from_fields
from pcrc_msgs_py.cdr import SCHEMAS
from pcrc_msgs_py.cdr import columns as cdr
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import check_frame, reaction_from_values, reaction_time_ns
from pcrc_msgs_py.values import (
    MAX_WIRE_FLOAT,
    checked_named_values,
    force_from_fields,
    pose_from_fields,
)
from pcrc_nodes.bags.io.opener import open_mcap
from pcrc_nodes.bags.io.rawmcap import RawBag
from pcrc_nodes.bags.jexo_events import (
    EV_ARBITER,
    EV_FRAME,
    EV_POSE,
    EV_REACTION,
    EV_SUM,
    EV_WRENCH,
    FRAME_SHAPE,
    FRAME_SIZE,
    ORDER,
    JexoInputs,
    contract_name,
    event_kind,
)
from pcrc_nodes.core.jexo.inputs import (
    CONFIDENCE,
    GRIP_FRAME,
    HANDLEBAR,
    LASER_POSE,
    REACTION,
    AssistInputs,
)
from pcrc_nodes.errors import InputError

_NS = 1_000_000_000

__all__ = ["fast_inputs"]

_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
#: the numeric fields read per input (strings come with every group)
_FIELDS = {
    EV_SUM: ("position",),
    EV_FRAME: ("height", "width", "step", "data"),
    EV_REACTION: ("position", "velocity", "effort"),
    EV_POSE: (
        "pose.position.x",
        "pose.position.y",
        "pose.position.z",
        "pose.orientation.x",
        "pose.orientation.y",
        "pose.orientation.z",
        "pose.orientation.w",
    ),
    EV_WRENCH: ("wrench.force.x", "wrench.force.y", "wrench.force.z"),
}
#: the message type each input must have
_TYPES = {
    EV_SUM: "sensor_msgs/msg/JointState",
    EV_FRAME: "sensor_msgs/msg/Image",
    EV_REACTION: "sensor_msgs/msg/JointState",
    EV_ARBITER: "diagnostic_msgs/msg/DiagnosticArray",
    EV_POSE: "geometry_msgs/msg/PoseStamped",
    EV_WRENCH: "geometry_msgs/msg/WrenchStamped",
}


class _FallbackError(Exception):
    """The bag holds what this reader does not handle: the rosbags path reads it."""


def fast_inputs(bag: Path) -> JexoInputs | None:
    """The replay's inputs of ``bag``, through the assist node's checks and sorted as
    :func:`pcrc_nodes.bags.jexo._inputs` gives them, or None when the bag is not one this
    reader handles (the caller then uses rosbags); InputError names a message that is not
    CDR (or a grip/sum without its values)."""
    names: dict[str, int] = {}

    def want(topic: str) -> bool:
        name = contract_name(topic, ORDER)
        if name not in ORDER:
            return False
        names[topic] = ORDER.index(name)
        return True

    opened = open_mcap(bag, want)
    if opened is None:  # not a bag pcrc's MCAP reader takes: rosbags reads it (the caller)
        return None
    try:
        return _events(bag, opened.raw, names)
    except _FallbackError:
        return None


def _events(bag: Path, raw: RawBag, names: dict[str, int]) -> JexoInputs:
    per_code: dict[int, list[tuple[NDArray[np.int64], NDArray[np.int64], Any]]] = {}
    for topic, rt in raw.topics.items():
        key = names[topic]
        if rt.msgtype != _TYPES[key]:
            raise _FallbackError(f"{topic}: {rt.msgtype}")
        where = f"{bag}: {topic}"
        # (the values of a pose or F_H topic: a float array, one row per message)
        decoded = (
            _decisions(where, raw.data, rt.starts, rt.ends)
            if key == EV_ARBITER
            else _decode(where, key, raw.data, rt.starts, rt.ends)
        )
        per_code.setdefault(key, []).append((decoded[0], rt.log_times, decoded[1]))
    inputs = AssistInputs()
    stamps: list[NDArray[np.int64]] = []
    codes: list[NDArray[np.int64]] = []
    logged: list[NDArray[np.int64]] = []
    values: list[Any] = []
    for key in sorted(per_code):
        parts = per_code[key]
        stamp = np.concatenate([p[0] for p in parts])
        log = np.concatenate([p[1] for p in parts])
        rows = key in (EV_POSE, EV_WRENCH)
        vals: Any = (
            np.concatenate([p[2] for p in parts]) if rows else [v for p in parts for v in p[2]]
        )
        # the node's checks in the order it receives the messages (a topic recorded under
        # two names: merged in log-time order)
        order = np.argsort(log, kind="stable") if len(parts) > 1 else None
        if order is not None:
            stamp, log = stamp[order], log[order]
            vals = vals[order] if rows else [vals[i] for i in order.tolist()]
        keep = _accept(inputs, key, stamp, vals)
        if not keep.all():
            stamp, log = stamp[keep], log[keep]
            vals = (
                vals[keep] if rows else [v for v, k in zip(vals, keep.tolist(), strict=True) if k]
            )
        if key == EV_POSE:
            vals = vals[:, :2]
        if rows:  # pose (x, y), F_H (F_x, F_y, F_z, |F_xy|) tuples
            vals = list(zip(*np.asarray(vals).T.tolist(), strict=True)) if len(vals) else []
        stamps.append(stamp)
        codes.append(np.full(len(stamp), key, dtype=np.int64))
        logged.append(log)
        values += vals
    if not stamps:
        return JexoInputs([], inputs.counts)
    stamp = np.concatenate(stamps)
    code = np.concatenate(codes)
    # ties: by topic, then in log-time order
    order = np.lexsort((np.concatenate(logged), code, stamp))
    picked = list(map(values.__getitem__, order.tolist()))
    events = list(zip(stamp[order].tolist(), code[order].tolist(), picked, strict=True))
    return JexoInputs(events, inputs.counts)


def _accept(inputs: AssistInputs, code: int, stamp: NDArray[np.int64], vals: Any) -> Any:
    """Which messages of one input the assist node accepts, in arrival order, as its
    subscriptions take them: the contract decoder's checks, then the stamp checks (the rest
    counted); a reaction's value becomes its kind, its stamp when it was decided."""
    if code == EV_SUM:
        return np.ones(len(vals), dtype=bool)
    if code in (EV_POSE, EV_WRENCH):
        what = LASER_POSE if code == EV_POSE else HANDLEBAR
        keep = _decoded_rows(inputs, code, stamp, vals)
        ok = np.flatnonzero(keep)
        keep[ok] = inputs.stamps(what, stamp[ok])
        if code == EV_WRENCH:
            inputs.forces(stamp[keep])
        return keep
    what = {EV_FRAME: GRIP_FRAME, EV_REACTION: REACTION, EV_ARBITER: CONFIDENCE}[code]
    keep = np.array([not isinstance(v, MessageError) for v in vals], dtype=bool)
    for v in vals:
        if isinstance(v, MessageError):  # the decoder's rejections: no stamp state
            inputs.reject(what, v.reason, v.detail)
    if code in (EV_FRAME, EV_REACTION):
        ok = np.flatnonzero(keep)
        keep[ok] = inputs.stamps(what, stamp[ok])
    if code == EV_FRAME:
        inputs.frames(stamp[keep])
        return keep
    for i in np.flatnonzero(keep).tolist():
        v = vals[i]
        if code == EV_REACTION:
            try:
                r = reaction_from_values(v)
            except MessageError as e:
                inputs.reject(REACTION, e.reason, e.detail)
                keep[i] = False
                continue
            inputs.reaction()
            stamp[i] = reaction_time_ns(r)
            vals[i] = event_kind(r.kind)
        else:
            inputs.confidence()
            vals[i] = (v.authority, v.reason)
    return keep


def _decoded_rows(
    inputs: AssistInputs, code: int, stamp: NDArray[np.int64], vals: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Which pose or F_H rows the contract's decoder accepts (``pose_from_fields``,
    ``force_from_fields``): all at once when every row is finite, in range, of a unit
    quaternion and stamped after 0; a row that is not is handed to the decoder itself, which
    names why (counted)."""
    fields = vals if code == EV_POSE else vals[:, :3]
    good = (np.isfinite(fields) & (np.abs(fields) <= MAX_WIRE_FLOAT)).all(axis=1) & (stamp > 0)
    if code == EV_POSE:
        q = vals[:, 3:7]
        norm = np.sqrt(
            q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2] + q[:, 3] * q[:, 3]
        )
        good &= ~(np.abs(norm - 1.0) > 1e-3)
    what = LASER_POSE if code == EV_POSE else HANDLEBAR
    for i in np.flatnonzero(~good).tolist():
        row = fields[i].tolist()
        try:
            if code == EV_POSE:
                pose_from_fields(int(stamp[i]), row[:3], row[3:])
            else:
                force_from_fields(int(stamp[i]), row)
        except MessageError as e:
            inputs.reject(what, e.reason, e.detail)
            continue
        good[i] = True  # (the decoder takes it after all)
    return good


def _fail(where: str, index: int, reason: str) -> InputError:
    return InputError(f"{where}: message {index}: {reason}")


def _decode(
    where: str, code: int, data: bytes, starts: NDArray[np.int64], ends: NDArray[np.int64]
) -> tuple[NDArray[np.int64], Any]:
    """(stamps, values) of one fixed-layout input topic, in log-time order (a value: what the
    replay reads, or the MessageError the node's decoder raises)."""
    out = cdr.decode(data, starts, ends, SCHEMAS[_TYPES[code]], (*_STAMP, *_FIELDS[code]))
    if out.fallback:
        raise _FallbackError(where)
    if out.errors:
        i, _reason, detail = out.errors[0]
        raise _fail(where, i, detail)
    n = len(starts)
    stamp = np.zeros(n, dtype=np.int64)
    if code in (EV_POSE, EV_WRENCH):
        return stamp, _floats(code, out.groups, stamp, n)
    vals: list[Any] = [None] * n
    for g in out.groups:
        v = g.numbers
        stamp[g.index] = v["header.stamp.sec"][:, 0].astype(np.int64) * _NS + v[
            "header.stamp.nanosec"
        ][:, 0].astype(np.int64)
        idx = g.index.tolist()
        rows: list[Any]
        if code == EV_FRAME:
            rows = _frames(g, stamp[g.index])
        elif code == EV_SUM:
            rows = _sums(where, g)
        else:
            rows = _reactions(g, stamp[g.index])
        for i, r in zip(idx, rows, strict=True):
            vals[i] = r
    return stamp, vals


def _floats(
    code: int, groups: list[cdr.Group], stamp: NDArray[np.int64], n: int
) -> NDArray[np.float64]:
    """Stamps (into ``stamp``) and values of a pose topic (rows x, y, z, q_x, q_y, q_z, q_w)
    or an F_H topic (rows F_x, F_y, F_z, |F_xy|), one row per message."""
    out = np.zeros((n, 7 if code == EV_POSE else 4))
    for g in groups:
        v = g.numbers
        stamp[g.index] = v["header.stamp.sec"][:, 0].astype(np.int64) * _NS + v[
            "header.stamp.nanosec"
        ][:, 0].astype(np.int64)
        if code == EV_POSE:
            for k, f in enumerate(_FIELDS[EV_POSE]):
                out[g.index, k] = v[f][:, 0]
        else:
            fx, fy, fz = (v[f"wrench.force.{a}"][:, 0] for a in "xyz")
            out[g.index, 0], out[g.index, 1], out[g.index, 2] = fx, fy, fz
            out[g.index, 3] = np.hypot(fx, fy)
    return out


def _frames(g: cdr.Group, stamp: NDArray[np.int64]) -> list[Any]:
    """Each message's data as its 10 x 16 frame, or the frame contract's MessageError
    (:func:`~pcrc_msgs_py.grip.check_frame`, the node's check)."""
    data = g.numbers["data"]
    h = g.numbers["height"][:, 0].tolist()
    w = g.numbers["width"][:, 0].tolist()
    step = g.numbers["step"][:, 0].tolist()
    encoding = str(g.strings["encoding"])
    size = data.shape[1]
    sized = size == FRAME_SIZE
    peaks = data.max(axis=1).tolist() if sized and len(data) else [0] * len(data)
    frames = list(data.reshape(len(data), *FRAME_SHAPE)) if sized else [None] * len(data)
    if len(data) and len(set(h)) == len(set(w)) == len(set(step)) == 1:
        # one call for the group: its largest cell and earliest stamp pass iff every one does
        try:
            check_frame(min(stamp.tolist()), encoding, h[0], w[0], step[0], size, max(peaks))
            return frames
        except MessageError:
            pass  # each one says which fails, and why
    out: list[Any] = []
    for k, ns in enumerate(stamp.tolist()):
        try:
            check_frame(ns, encoding, h[k], w[k], step[k], size, peaks[k])
        except MessageError as e:
            out.append(e)
            continue
        out.append(frames[k])
    return out


def _rows(g: cdr.Group, field: str) -> list[tuple[float, ...]]:
    return [tuple(r) for r in g.numbers[field].tolist()]


def _sums(where: str, g: cdr.Group) -> list[Any]:
    """grip/sum's F_G (the figures' F_G: not an input the node checks)."""
    names = g.strings["name"]
    pos = g.numbers["position"]
    if len(names) != pos.shape[1]:
        raise _fail(where, int(g.index[0]), f"{len(names)} names but {pos.shape[1]} positions")
    if "F_G" not in names:
        return [None] * len(pos)
    return pos[:, list(names).index("F_G")].tolist()  # type: ignore[no-any-return]


def _reactions(g: cdr.Group, stamp: NDArray[np.int64]) -> list[Any]:
    """Each reaction's checked named values as the node's subscription decodes them (its
    kind is read after the stamp checks: :func:`_accept`), or the MessageError raised."""
    names = tuple(g.strings["name"])
    frame = str(g.strings["header.frame_id"])
    unique = len(set(names)) == len(names)
    out: list[Any] = []
    for ns, pos, vel, eff in zip(
        stamp.tolist(),
        _rows(g, "position"),
        _rows(g, "velocity"),
        _rows(g, "effort"),
        strict=True,
    ):
        try:
            out.append(checked_named_values(ns, names, pos, vel, eff, frame, unique=unique))
        except MessageError as e:
            out.append(e)
    return out


def _decision_field(path: str) -> bool:
    """The fields of an arbiter decision the node's decoder reads (``status[1].level``: to
    count the statuses)."""
    return path.startswith(("header.stamp.", "status[0].values[")) or path in _STATUS_FIELDS


_STATUS_FIELDS = frozenset(
    ("status[0].name", "status[0].message", "status[0].hardware_id", "status[1].level")
)


#: the paths of a decision's first values (key, value), formatted once
_VALUE_PATHS = tuple(
    (f"status[0].values[{k}].key", f"status[0].values[{k}].value") for k in range(16)
)


def _decisions(
    where: str, data: bytes, starts: NDArray[np.int64], ends: NDArray[np.int64]
) -> tuple[NDArray[np.int64], list[Any]]:
    """(stamps, decoded authority or MessageError) of the arbiter's decisions, walked in
    lockstep (:func:`~pcrc_msgs_py.cdr.columns.read_all`: their strings differ from one
    message to the next, so no template groups them), each through the node's decoder's
    checks (:func:`~pcrc_msgs_py.authority.authority_from_fields`)."""
    rows = cdr.read_all(data, starts, ends, SCHEMAS[_TYPES[EV_ARBITER]], _decision_field)
    if rows.fallback:
        raise _FallbackError(where)
    if rows.errors:
        i, _reason, detail = rows.errors[0]
        raise _fail(where, i, detail)
    stamps: list[int] = []
    vals: list[Any] = []
    for m in rows.values:
        assert m is not None  # (None: only if rejected, raised above)
        stamp = m["header.stamp.sec"][0] * _NS + m["header.stamp.nanosec"][0]
        stamps.append(stamp)
        statuses = 0 if "status[0].name" not in m else 2 if "status[1].level" in m else 1
        kv: dict[str, str] = {}
        for key, value in _VALUE_PATHS:
            if key not in m:
                break
            kv[m[key]] = m[value]
        else:
            k = len(_VALUE_PATHS)
            while f"status[0].values[{k}].key" in m:
                kv[m[f"status[0].values[{k}].key"]] = m[f"status[0].values[{k}].value"]
                k += 1
        try:
            vals.append(
                authority_from_fields(
                    stamp,
                    statuses,
                    m.get("status[0].name", ""),
                    m.get("status[0].message", ""),
                    m.get("status[0].hardware_id", ""),
                    kv,
                )
            )
        except MessageError as e:
            vals.append(e)
    return np.array(stamps, dtype=np.int64), vals

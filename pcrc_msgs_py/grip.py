"""Grip values on the wire: the TMMAS frame, grip sum, hand orientation, reaction events.

* ``grip/frame`` -- ``sensor_msgs/Image``, 10 x 16 ``mono8``: row r = ring r along the bar
  (height 10), column c = column c + 1 around it (width 16), column 0 on mark 1, going the way
  the marks are numbered; the uncovered slit (mark 17) lies between column 15 and column 0.
  Cell values are the raw 0..127 readings.
* ``grip/sum`` -- ``JointState`` named values ``F_G`` (tared sum), ``F_G_raw``, ``cells_over_25``,
  ``grasped`` (0/1) and ``sensor_ok`` (0 while the sensor is dead: constant or frozen frames;
  ``grasped`` is then 0 and a consumer must not read ``F_G`` as a grip).
* ``grip/tare_sum`` -- ``JointState``, latched: ``tare_sum`` (the unloaded bar's sum) and ``frames``
  (frames averaged); ``header.frame_id`` = how it was set (``service``, ``file``, ``auto``).
* ``grip/orientation`` -- ``JointState``: ``position`` (mark 1..17), ``angle_deg`` (0 at mark 1),
  ``confidence`` (probability of that mark) then ``p1`` .. ``p17``.
* ``grip/reaction`` -- ``JointState``, one per event, stamped at the grip onset;
  ``header.frame_id`` = the kind (``unexpected`` / ``human_initiated`` / ``unclassified``);
  values ``kind`` (+1 unexpected, -1 human-initiated, 0 unclassified), ``lead_s`` (F_H onset
  minus F_G onset; NaN-free: 0 with ``has_force`` = 0), ``increase_pct``, ``baseline``,
  ``peak``, ``has_force``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import Image, JointState

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import (
    MAX_STAMP_S,
    NamedValues,
    from_named_values,
    ns_to_stamp,
    stamp_to_ns,
    to_named_values,
)

__all__ = [
    "FRAME_ENCODING",
    "Orientation",
    "Reaction",
    "Tare",
    "check_frame",
    "frame_from_image",
    "frame_to_image",
    "grip_sum_from_msg",
    "grip_sum_from_values",
    "grip_sum_to_msg",
    "orientation_from_msg",
    "orientation_to_msg",
    "reaction_from_msg",
    "reaction_from_values",
    "reaction_time_ns",
    "reaction_to_msg",
    "tare_from_msg",
    "tare_from_values",
    "tare_to_msg",
]

FRAME_ENCODING = "mono8"
ROWS, COLS, P_MAX = 10, 16, 127
_KIND_CODE = {"unexpected": 1.0, "human_initiated": -1.0, "unclassified": 0.0}
_KIND_OF_CODE = {c: k for k, c in _KIND_CODE.items()}


def frame_to_image(stamp_ns: int, frame: NDArray[np.uint8], frame_id: str = "handlebar") -> Image:
    """A 10 x 16 frame as a mono8 Image."""
    f = np.asarray(frame)
    if f.shape != (ROWS, COLS):
        raise MessageError("bad_shape", f"frame is {f.shape}, expected ({ROWS}, {COLS})")
    m = Image()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = frame_id
    m.height, m.width, m.step = ROWS, COLS, COLS
    m.encoding = FRAME_ENCODING
    m.is_bigendian = 0
    m.data = np.ascontiguousarray(f, dtype=np.uint8).tobytes()
    return m


def frame_from_image(msg: Image) -> tuple[int, NDArray[np.uint8]]:
    """(stamp ns, 10 x 16 uint8 frame) from an Image; rejects other shapes and encodings."""
    data = bytes(msg.data)
    size = len(data)
    shaped = size == ROWS * COLS
    f = np.frombuffer(data, dtype=np.uint8).reshape(ROWS, COLS) if shaped else None
    ns = stamp_to_ns(msg.header.stamp)
    check_frame(
        ns,
        msg.encoding,
        msg.height,
        msg.width,
        msg.step,
        size,
        int(f.max()) if f is not None else 0,
    )
    assert f is not None  # (check_frame rejects any other size)
    return ns, f.copy()


def check_frame(
    stamp_ns: int, encoding: str, height: int, width: int, step: int, size: int, peak: int
) -> None:
    """The frame contract's checks on an Image's fields (``size`` data bytes, ``peak`` its
    largest cell, read only when the size is right), in their order: MessageError with the
    reason, or None. :func:`frame_from_image` and the Jexo bag replay's decoders call it."""
    if encoding != FRAME_ENCODING:
        raise MessageError("bad_encoding", f"{encoding!r}, expected {FRAME_ENCODING!r}")
    if (height, width) != (ROWS, COLS):
        raise MessageError("bad_shape", f"{height} x {width}, expected {ROWS} x {COLS}")
    if step != COLS or size != ROWS * COLS:
        raise MessageError("bad_size", f"step {step}, {size} bytes")
    if peak > P_MAX:
        raise MessageError("out_of_range", f"cell value {peak} > {P_MAX}")
    if stamp_ns <= 0:
        raise MessageError("zero_or_negative_stamp", f"stamp {stamp_ns} ns")


def grip_sum_to_msg(
    stamp_ns: int, f_g: float, raw: float, cells: int, grasped: bool, sensor_ok: bool = True
) -> JointState:
    """The grip sum as named values."""
    return to_named_values(
        NamedValues(
            stamp_ns,
            ("F_G", "F_G_raw", "cells_over_25", "grasped", "sensor_ok"),
            (
                float(f_g),
                float(raw),
                float(cells),
                1.0 if grasped and sensor_ok else 0.0,
                1.0 if sensor_ok else 0.0,
            ),
        )
    )


def grip_sum_from_msg(msg: JointState) -> tuple[int, float, bool]:
    """(stamp ns, tared F_G, grasped) from ``grip/sum``; MessageError ``sensor_dead`` when the
    publisher flagged the sensor dead (its F_G is no grip)."""
    return grip_sum_from_values(from_named_values(msg))


def grip_sum_from_values(v: NamedValues) -> tuple[int, float, bool]:
    """:func:`grip_sum_from_msg` of the decoded named values (what ``subscribe`` delivers)."""
    d = v.as_dict()
    if "F_G" not in d:
        raise MessageError("missing_name", "F_G")
    if d.get("sensor_ok", 1.0) < 0.5:
        raise MessageError("sensor_dead", "the grip publisher reports a dead sensor")
    return v.stamp_ns, d["F_G"], d.get("grasped", 0.0) >= 0.5


@dataclass(frozen=True, slots=True)
class Tare:
    """The unloaded bar's sum, shared on ``grip/tare_sum``."""

    stamp_ns: int
    tare_sum: float
    frames: int
    source: str  # service | file | auto


def tare_to_msg(t: Tare) -> JointState:
    """Encode a tare."""
    if not (np.isfinite(t.tare_sum) and t.tare_sum >= 0):
        raise MessageError("out_of_range", f"tare_sum {t.tare_sum}")
    return to_named_values(
        NamedValues(
            t.stamp_ns, ("tare_sum", "frames"), (t.tare_sum, float(t.frames)), frame=t.source
        )
    )


def tare_from_msg(msg: JointState) -> Tare:
    """Decode ``grip/tare_sum``."""
    return tare_from_values(from_named_values(msg))


def tare_from_values(v: NamedValues) -> Tare:
    """:func:`tare_from_msg` of the decoded named values (what ``subscribe`` delivers)."""
    d = v.as_dict()
    if "tare_sum" not in d:
        raise MessageError("missing_name", "tare_sum")
    if not 0.0 <= d["tare_sum"] <= ROWS * COLS * P_MAX:
        raise MessageError("out_of_range", f"tare_sum {d['tare_sum']}")
    return Tare(v.stamp_ns, d["tare_sum"], round(d.get("frames", 0.0)), v.frame)


@dataclass(frozen=True, slots=True)
class Orientation:
    """A hand-orientation estimate."""

    stamp_ns: int
    position: int  # mark 1..17
    angle_deg: float
    probabilities: tuple[float, ...]  # 17 values, mark 1 first


def orientation_to_msg(o: Orientation) -> JointState:
    """Encode an orientation estimate."""
    if len(o.probabilities) != 17:
        raise MessageError("bad_size", f"{len(o.probabilities)} probabilities, expected 17")
    names = ("position", "angle_deg", "confidence", *(f"p{k}" for k in range(1, 18)))
    conf = o.probabilities[o.position - 1]
    values = (float(o.position), o.angle_deg, conf, *o.probabilities)
    return to_named_values(NamedValues(o.stamp_ns, names, values, frame="handlebar"))


def orientation_from_msg(msg: JointState) -> Orientation:
    """Decode ``grip/orientation``."""
    v = from_named_values(msg)
    d = v.as_dict()
    try:
        probs = tuple(d[f"p{k}"] for k in range(1, 18))
        pos = round(d["position"])
        angle = d["angle_deg"]
    except KeyError as e:
        raise MessageError("missing_name", str(e)) from None
    if not 1 <= pos <= 17:
        raise MessageError("out_of_range", f"position {pos}")
    return Orientation(v.stamp_ns, pos, angle, probs)


@dataclass(frozen=True, slots=True)
class Reaction:
    """A grip-reaction event."""

    stamp_ns: int  # grip onset
    kind: str  # unexpected | human_initiated | unclassified
    lead_s: float | None
    increase_pct: float
    baseline: float
    peak: float
    decided_ns: int = 0  # stamp of the sample the detector decided on (0: not given)


def reaction_time_ns(r: Reaction) -> int:
    """When the event was decided (``decided_s``), or its stamp (the grip onset) when the
    message does not say: the time the assist rules act on it from."""
    return r.decided_ns if r.decided_ns > 0 else r.stamp_ns


def reaction_to_msg(r: Reaction) -> JointState:
    """Encode a reaction event."""
    if r.kind not in _KIND_CODE:
        raise MessageError("bad_kind", r.kind)
    names: tuple[str, ...] = ("kind", "lead_s", "increase_pct", "baseline", "peak", "has_force")
    values: tuple[float, ...] = (
        _KIND_CODE[r.kind],
        0.0 if r.lead_s is None else float(r.lead_s),
        float(r.increase_pct),
        float(r.baseline),
        float(r.peak),
        0.0 if r.lead_s is None else 1.0,
    )
    if r.decided_ns > 0:
        names, values = (*names, "decided_s"), (*values, r.decided_ns * 1e-9)
    return to_named_values(NamedValues(r.stamp_ns, names, values, frame=r.kind))


def reaction_from_msg(msg: JointState) -> Reaction:
    """Decode ``grip/reaction``."""
    return reaction_from_values(from_named_values(msg))


def reaction_from_values(v: NamedValues) -> Reaction:
    """:func:`reaction_from_msg` of the decoded named values: the kind is the ``kind`` value
    (``header.frame_id`` only names it for a reader), MessageError ``bad_kind`` when it is
    none of +1, -1, 0 and ``missing_name`` when a value is missing."""
    d = v.as_dict()
    try:
        code = d["kind"]
    except KeyError as e:
        raise MessageError("missing_name", str(e)) from None
    kind = _KIND_OF_CODE.get(code)
    if kind is None:
        raise MessageError("bad_kind", f"kind = {code}")
    decided_s = d.get("decided_s", 0.0)
    if not 0.0 <= decided_s <= MAX_STAMP_S:  # finite, but past any stamp: never arithmetic
        raise MessageError("out_of_range", f"decided_s = {decided_s}")
    try:
        has = d["has_force"] >= 0.5
        return Reaction(
            v.stamp_ns,
            kind,
            d["lead_s"] if has else None,
            d["increase_pct"],
            d["baseline"],
            d["peak"],
            round(decided_s * 1e9),
        )
    except KeyError as e:
        raise MessageError("missing_name", str(e)) from None

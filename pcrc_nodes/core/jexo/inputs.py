"""What the assist node accepts of its inputs once they are decoded, ROS-free: the live node
(:mod:`pcrc_nodes.nodes.jexo_assist_node`) and the Jexo bag replay
(:mod:`pcrc_nodes.bags.jexo`, both decoders) call these, so a message one rejects the other
rejects, counted under the same ``input.reason`` names in one :class:`HealthCounts`.

The decoders' own checks (the frame contract, the named values, the authority message) live
with the wire contract (``pcrc_msgs_py``) and are counted here by :meth:`AssistInputs.reject`.
Per stream, in the order the messages arrive:

* ``grip_frame`` -- ``old_stamp``: not after the last accepted frame's stamp;
* ``handlebar`` -- ``bad_sample``: a non-finite force or a stamp not after the last accepted
  sample's (F_H is the tick);
* ``laser_pose`` -- ``non_finite``: x or y not finite (the pose has no stamp check);
* ``reaction``, ``confidence`` -- the decoders' checks only.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.safety.health import HealthCounts

__all__ = [
    "CONFIDENCE",
    "GRIP_FRAME",
    "HANDLEBAR",
    "LASER_POSE",
    "REACTION",
    "AssistInputs",
]

GRIP_FRAME = "grip_frame"
REACTION = "reaction"
CONFIDENCE = "confidence"
LASER_POSE = "laser_pose"
HANDLEBAR = "handlebar"


class AssistInputs:
    """The assist node's per-stream acceptance state and its counters (``counts``: the
    node's health, or a replay's own)."""

    def __init__(self, counts: HealthCounts | None = None) -> None:
        self.counts = counts if counts is not None else HealthCounts()
        self.last_frame_ns: int | None = None
        self.last_force_ns: int | None = None

    def reject(self, what: str, reason: str, detail: str = "") -> None:
        """Count a message a decoder rejected (``what``: one of the input names above)."""
        self.counts.reject(what, reason, detail)

    def frame(self, stamp_ns: int) -> bool:
        """A decoded grip frame stamped ``stamp_ns``: accepted (counted) or ``old_stamp``."""
        last = self.last_frame_ns
        if last is not None and stamp_ns <= last:
            self.counts.reject(GRIP_FRAME, "old_stamp")
            return False
        self.last_frame_ns = stamp_ns
        self.counts.accept(GRIP_FRAME)
        return True

    def reaction(self) -> None:
        """A decoded reaction event: accepted (counted)."""
        self.counts.accept(REACTION)

    def confidence(self) -> None:
        """A decoded confidence decision: accepted (counted)."""
        self.counts.accept(CONFIDENCE)

    def pose(self, x: float, y: float) -> bool:
        """A laser point: accepted (not counted, as the node never counted it) or
        ``non_finite``."""
        if math.isfinite(x) and math.isfinite(y):
            return True
        self.counts.reject(LASER_POSE, "non_finite")
        return False

    def force(self, stamp_ns: int, fx: float, fy: float, fz: float) -> bool:
        """An F_H sample: accepted (counted) or ``bad_sample`` (non-finite, or a stamp not
        after the last accepted one)."""
        last = self.last_force_ns
        finite = math.isfinite(fx) and math.isfinite(fy) and math.isfinite(fz)
        if not finite or (last is not None and stamp_ns <= last):
            self.counts.reject(HANDLEBAR, "bad_sample")
            return False
        self.last_force_ns = stamp_ns
        self.counts.accept(HANDLEBAR)
        return True

    # -- a whole stream at once (a replay): the same outcome and counts as the calls above
    # message by message, at numpy speed when every message is accepted

    def frames(self, stamps: NDArray[np.int64]) -> NDArray[np.bool_]:
        """:meth:`frame` of each decoded frame in turn."""
        last = self.last_frame_ns
        n = len(stamps)
        if n and (last is None or stamps[0] > last) and bool((stamps[1:] > stamps[:-1]).all()):
            self.last_frame_ns = int(stamps[-1])
            self.counts.accepted[GRIP_FRAME] += n
            return np.ones(n, dtype=bool)
        return np.array([self.frame(s) for s in stamps.tolist()], dtype=bool)

    def poses(self, xy: NDArray[np.float64]) -> NDArray[np.bool_]:
        """:meth:`pose` of each laser point (rows x, y) in turn."""
        if bool(np.isfinite(xy).all()):
            return np.ones(len(xy), dtype=bool)
        return np.array([self.pose(x, y) for x, y in xy.tolist()], dtype=bool)

    def forces(self, stamps: NDArray[np.int64], f: NDArray[np.float64]) -> NDArray[np.bool_]:
        """:meth:`force` of each F_H sample (rows F_x, F_y, F_z) in turn."""
        last = self.last_force_ns
        n = len(stamps)
        if (
            n
            and (last is None or stamps[0] > last)
            and bool((stamps[1:] > stamps[:-1]).all())
            and bool(np.isfinite(f).all())
        ):
            self.last_force_ns = int(stamps[-1])
            self.counts.accepted[HANDLEBAR] += n
            return np.ones(n, dtype=bool)
        return np.array(
            [self.force(s, *v) for s, v in zip(stamps.tolist(), f.tolist(), strict=True)],
            dtype=bool,
        )

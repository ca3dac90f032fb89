"""What the assist node accepts of its inputs, and how a Jexo bag replay applies the same, ROS-free.

The live node (:mod:`pcrc_nodes.nodes.jexo_assist_node`) takes grip frames, reactions, F_H and
laser poses through the shared ``subscribe()``: the contract's decoder (``pcrc_msgs_py``: the
frame contract, the checked named values, finite and in-range forces and poses, a unit
quaternion, a stamp > 0), then the stamp checks every node applies (:class:`StampGuard`: a
stamp not after the stream's last accepted one is ``stamp_not_increasing``), each rejection
counted as ``input.reason`` under the names below. The replay (:mod:`pcrc_nodes.bags.jexo`, both
decoders) calls the same decoders' checks, then :meth:`AssistInputs.stamp` /
:meth:`AssistInputs.stamps`, the same `StampGuard` with each message taken at its own stamp
(nothing in a recording lies ahead of its clock), so a message one rejects the other rejects,
counted alike. The confidence decision is judged by the authority consumer (source, sequence,
epoch), not by these.

Per stream, in the order the messages arrive:

* ``grip_frame`` -- the frame contract, then the stamp checks;
* ``reaction`` -- the named values, then the stamp checks, then the reaction's kind and times;
* ``handlebar`` -- F_H finite and in range, then the stamp checks (F_H is the tick);
* ``laser_pose`` -- position and quaternion finite, the quaternion unit, then the stamp checks;
* ``confidence`` -- the authority message and the consumer's verdict.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.safety.health import HealthCounts
from pcrc_nodes.core.stream.stamps import StampGuard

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
    """The assist node's input counters (``counts``: the node's health, or a replay's own),
    the newest accepted frame and F_H stamps, and a replay's stamp checks."""

    def __init__(self, counts: HealthCounts | None = None) -> None:
        self.counts = counts if counts is not None else HealthCounts()
        self.last_frame_ns: int | None = None
        self.last_force_ns: int | None = None
        #: a replay's stamp checks: the live nodes' rule, each message at its own stamp
        self.guard = StampGuard(0)

    def reject(self, what: str, reason: str, detail: str = "") -> None:
        """Count a message a decoder or a check rejected (``what``: a name above)."""
        self.counts.reject(what, reason, detail)

    # -- a replay: the stamp checks subscribe() applies live ---------------------------------

    def stamp(self, what: str, stamp_ns: int) -> bool:
        """Whether the stamp checks accept one decoded message of ``what`` (the rejection
        counted)."""
        reason = self.guard.check(what, stamp_ns, max(stamp_ns, 1))
        if reason is None:
            return True
        self.counts.reject(what, reason)
        return False

    def stamps(self, what: str, stamps: NDArray[np.int64]) -> NDArray[np.bool_]:
        """:meth:`stamp` of each of one stream's decoded messages in turn, at numpy speed."""
        ok = self.guard.replayed(what, stamps)
        if not ok.all():
            bad = stamps[~ok]
            zero = int((bad <= 0).sum())
            for reason, n in (
                ("zero_or_negative_stamp", zero),
                ("stamp_not_increasing", len(bad) - zero),
            ):
                for _ in range(n):
                    self.counts.reject(what, reason)
        return ok

    # -- accepted messages, live and in a replay ---------------------------------------------

    def frame(self, stamp_ns: int) -> None:
        """An accepted grip frame (counted, the newest)."""
        self.last_frame_ns = stamp_ns
        self.counts.accept(GRIP_FRAME)

    def frames(self, stamps: NDArray[np.int64]) -> None:
        """:meth:`frame` of each of these accepted frames, in turn."""
        if len(stamps):
            self.last_frame_ns = int(stamps[-1])
            self.counts.accepted[GRIP_FRAME] += len(stamps)

    def force(self, stamp_ns: int) -> None:
        """An accepted F_H sample (counted, the newest)."""
        self.last_force_ns = stamp_ns
        self.counts.accept(HANDLEBAR)

    def forces(self, stamps: NDArray[np.int64]) -> None:
        """:meth:`force` of each of these accepted samples, in turn."""
        if len(stamps):
            self.last_force_ns = int(stamps[-1])
            self.counts.accepted[HANDLEBAR] += len(stamps)

    def reaction(self) -> None:
        """An accepted reaction event (counted)."""
        self.counts.accept(REACTION)

    def confidence(self) -> None:
        """An accepted confidence decision (counted)."""
        self.counts.accept(CONFIDENCE)

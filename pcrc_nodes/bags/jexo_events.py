"""The Jexo replay's vocabulary, shared by its two decoders (:mod:`pcrc_nodes.bags.jexo`, the
rosbags one, and :mod:`pcrc_nodes.bags.jexo_fast`, straight from the CDR bytes): the topics it
reads, their order at equal stamps, and the events it makes of them."""

from __future__ import annotations

from typing import Any, NamedTuple

from pcrc_nodes.core.safety.health import HealthCounts

__all__ = [
    "EV_ARBITER",
    "EV_FRAME",
    "EV_POSE",
    "EV_REACTION",
    "EV_SUM",
    "EV_WRENCH",
    "FRAME_SHAPE",
    "FRAME_SIZE",
    "INPUTS",
    "NAMESPACE",
    "ORDER",
    "Event",
    "JexoInputs",
    "contract_name",
    "event_kind",
    "header_stamp",
]

_NS = 1_000_000_000

#: the assist node's inputs the replay reads
INPUTS = (
    "grip/frame",
    "grip/reaction",
    "pcrc/arbiter/authority",
    "jexo/laser/pose",
    "handlebar/wrench",
)
#: the cell's namespace, kept in the recordings (``/jexo/grip/frame``)
NAMESPACE = "/jexo"


def header_stamp(msg: Any) -> int:
    """A message's header stamp in ns."""
    return int(msg.header.stamp.sec) * _NS + int(msg.header.stamp.nanosec)


def contract_name(recorded: str, topics: tuple[str, ...], namespace: str = NAMESPACE) -> str:
    """A recorded topic's contract name: the cell's namespace stripped when what is left is
    one of ``topics`` (``/jexo/grip/frame`` -> ``grip/frame``; ``/jexo/jexo/laser/pose`` ->
    ``jexo/laser/pose``; a bag recorded without the namespace keeps ``jexo/laser/pose``)."""
    name = recorded.lstrip("/")
    prefix = namespace.strip("/") + "/"
    if name.startswith(prefix) and name[len(prefix) :] in topics:
        return name[len(prefix) :]
    return name


def event_kind(kind: str) -> Any:
    """A decoded reaction's kind (``Reaction.kind``: from its ``kind`` value) as the assist
    node hands it to the pipeline: None for ``unclassified``."""
    from pcrc_nodes.core.jexo.events import EventKind

    return None if kind == "unclassified" else EventKind(kind)


#: at equal stamps: grip first, then the decisions, the pose, and F_H (the tick) last
ORDER = ("grip/sum", "grip/frame", "grip/reaction", "pcrc/arbiter/authority", *INPUTS[3:])
EV_SUM, EV_FRAME, EV_REACTION, EV_ARBITER, EV_POSE, EV_WRENCH = range(len(ORDER))
FRAME_SHAPE = (10, 16)  # the frame contract's (pcrc_msgs_py.grip)
FRAME_SIZE = FRAME_SHAPE[0] * FRAME_SHAPE[1]

#: One replay input: (model-time stamp ns, its topic's index in ``ORDER``, its values):
#: grip/sum F_G (None: the message has none), a frame (10 x 16 uint8), a reaction (its kind
#: as ``event_kind`` gives it), an arbiter decision (authority, reason), a pose (x, y), a wrench
#: (F_x, F_y, F_z, |F_xy|).
Event = tuple[int, int, Any]


class JexoInputs(NamedTuple):
    """A bag's replay inputs: the events the assist node accepts, sorted, and its counters
    (accepted and rejected messages by ``input.reason``, as the live node counts them)."""

    events: list[Event]
    counts: HealthCounts

    @property
    def rejected(self) -> dict[str, int]:
        """Rejected messages by ``input.reason`` (``grip_frame.stamp_not_increasing``)."""
        return dict(sorted(self.counts.rejected.items()))

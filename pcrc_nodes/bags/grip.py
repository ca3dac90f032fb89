"""The TMMAS frames of a recorded bag, for ``pcrc orientation extract``: the bag read through the
one opener, the frames accepted by :func:`pcrc_nodes.core.grip.extract.accept_frames`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.bags.damaged import damaged_bag
from pcrc_nodes.bags.io.opener import list_topics, open_bag
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.extract import Extracted, accept_frames, extract
from pcrc_nodes.errors import InputError

__all__ = ["extract_bag", "read_frames"]

_IMAGE = "sensor_msgs/msg/Image"


def read_frames(
    bag: str | Path, topic: str | None = None
) -> tuple[NDArray[np.int64], NDArray[np.uint8], dict[str, int], str]:
    """(header stamps ns, frames (n, 10, 16), rejected by reason, topic) of a bag's frames.

    ``topic`` defaults to the one topic ending in ``grip/frame``."""
    p = Path(bag)
    try:
        types = list_topics(p)
    except InputError as e:
        raise DataError(str(e)) from None
    images = sorted(t for t, kind in types.items() if kind == _IMAGE)
    if topic is None:
        cands = [t for t in images if t.endswith("grip/frame")]
        if len(cands) != 1:
            found = ", ".join(images) or "none"
            raise DataError(
                f"{p}: {len(cands)} topics end in grip/frame (Image topics: {found});"
                " name one with --topic"
            )
        topic = cands[0]
    if topic not in images:
        raise DataError(f"{p}: no sensor_msgs/msg/Image topic {topic!r}")
    opened = open_bag(p, {topic}.__contains__)
    messages = (opened.deserialize(raw, rt.msgtype) for rt, _t, raw in opened.messages())
    with damaged_bag(p):  # a message rosbags cannot build: one line naming the bag
        stamps, frames, rejected = accept_frames(str(p), topic, messages)
    return stamps, frames, rejected, topic


def extract_bag(bag: str | Path, labels: str | Path, topic: str | None = None) -> Extracted:
    """Cut the labelled frames of ``bag`` by the time ranges of ``labels``."""
    stamps, frames, rejected, _ = read_frames(bag, topic)
    return extract(stamps, frames, rejected, labels)

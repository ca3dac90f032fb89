"""Read a rosbag2 bag (MCAP or sqlite3, via rosbags) into driver samples and recorded outputs.

Topic names are matched by their contract name after stripping the recording's namespace
(``/anbot/nozzle/pose`` -> ``nozzle/pose``). Driver samples carry the *header stamps*, so a
replay does not depend on when the recorder received each message.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from pcrc_msgs_py.contract import TOPICS
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES
from pcrc_nodes.core.stream.replay import DriverSample
from pcrc_nodes.errors import InputError

__all__ = ["BagContents", "read_bag"]

_NS = 1_000_000_000
_OUTPUTS = ("pcrc/control_value", "pcrc/authority", "pcrc/confidence", "pcrc/performance")


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * _NS + int(msg.header.stamp.nanosec)


def _fields(stream: str, msg: Any) -> dict[str, Any]:
    """Decoded values of one driver message, in the simulators' track fields."""
    if stream == "joint_states":
        index = {n: i for i, n in enumerate(msg.name)}
        pos = np.asarray(msg.position, dtype=float)
        return {"position": np.array([pos[index[j]] for j in JOINT_NAMES])}
    if stream == "nozzle/pose":
        p, o = msg.pose.position, msg.pose.orientation
        return {
            "position": np.array([p.x, p.y, p.z]),
            "orientation": np.array([o.x, o.y, o.z, o.w]),
        }
    if stream in ("handlebar/wrench", "hoist/handle_wrench"):
        f = msg.wrench.force
        return {"force": np.array([f.x, f.y, f.z])}
    if stream == "switches":
        return {"buttons": [int(b) for b in msg.buttons]}
    if stream == "hoist/impact":
        return {"impact": int(msg.buttons[0]) if len(msg.buttons) else 0}
    if stream == "hoist/odom":
        t = msg.twist.twist.linear
        return {"vx": float(t.x), "vy": float(t.y)}
    if stream in ("hoist/range_left", "hoist/range_right"):
        return {"range": float(msg.range)}
    if stream == "pcrc/signals":
        return dict(zip(msg.name, (float(x) for x in msg.position), strict=True))
    raise KeyError(stream)


_DRIVER = (
    "joint_states",
    "nozzle/pose",
    "handlebar/wrench",
    "switches",
    "hoist/odom",
    "hoist/range_left",
    "hoist/range_right",
    "hoist/impact",
    "hoist/handle_wrench",
    "pcrc/signals",
)


@dataclass
class BagContents:
    """What a bag holds: per driver stream the samples in recorded order, with repeated or
    backward stamps dropped (counted in ``rejected``) exactly as the live nodes drop them.
    ``pcrc/signals`` may have several publishers, so its per-signal order is checked later."""

    path: Path
    namespace: str
    driver: dict[str, list[tuple[int, dict[str, Any]]]] = field(default_factory=dict)
    outputs: dict[str, list[Any]] = field(default_factory=dict)
    duration_ns: int = 0
    message_count: int = 0
    rejected: dict[str, int] = field(default_factory=dict)

    @property
    def streams(self) -> set[str]:
        """The driver streams present."""
        return {s for s, v in self.driver.items() if v}

    def driver_samples(self, *, signals: bool) -> Iterator[DriverSample]:
        """Driver samples of every stream (``pcrc/signals`` only if ``signals``), each stream in
        stamp order; streams are independent, so their interleaving does not matter."""
        for stream, samples in self.driver.items():
            if stream == "pcrc/signals" and not signals:
                continue
            for stamp, f in samples:
                yield stamp, stream, f


@functools.lru_cache(maxsize=256)
def _split(topic: str) -> tuple[str, str] | None:
    """(namespace, contract name) for a recorded topic, or None if it is not pcrc's."""
    for name in sorted(TOPICS, key=len, reverse=True):
        if name.startswith("/"):
            continue
        if topic.endswith("/" + name):
            return topic[: -len(name) - 1], name
    return None


def read_bag(path: str | Path, *, outputs: bool = True) -> BagContents:
    """Read a pcrc bag; InputError names what is wrong with it.

    ``outputs=False`` skips the recorded decisions (a replay recomputes them), and recorded
    ``pcrc/signals`` are only decoded for cells without driver streams (the maze), which
    together halve the decoding of an ANBOT bag."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such bag")
    try:
        reader = AnyReader([p], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as e:  # rosbags raises several types for unreadable bags
        raise InputError(f"{p}: not a readable rosbag2 bag: {e}") from None
    out = BagContents(path=p, namespace="")
    try:
        out.duration_ns = int(reader.duration)
        conns = []
        names = {s[1] for c in reader.connections if (s := _split(c.topic)) is not None}
        drivers = names & (set(_DRIVER) - {"pcrc/signals"})
        for c in reader.connections:
            split = _split(c.topic)
            if split is None:
                continue
            ns, name = split
            wanted = (name in _DRIVER and not (name == "pcrc/signals" and drivers)) or (
                outputs and name in _OUTPUTS
            )
            if wanted:
                conns.append(c)
                out.namespace = out.namespace or ns
        for conn, _t, raw in reader.messages(connections=conns):
            ns, name = _split(conn.topic)  # type: ignore[misc]
            msg = reader.deserialize(raw, conn.msgtype)
            out.message_count += 1
            if name in _OUTPUTS:
                out.outputs.setdefault(name, []).append(msg)
                continue
            try:
                fields = _fields(name, msg)
            except (KeyError, IndexError, ValueError):
                continue  # a malformed driver message: the live extractor rejects it too
            stream = out.driver.setdefault(name, [])
            stamp = _stamp(msg)
            if stream and stamp <= stream[-1][0] and name != "pcrc/signals":
                out.rejected[name] = out.rejected.get(name, 0) + 1  # as the live node does
                continue
            stream.append((stamp, fields))
    finally:
        reader.close()
    return out

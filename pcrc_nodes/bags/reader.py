"""Read a rosbag2 bag (MCAP or sqlite3) into driver samples and recorded outputs.

Topic names are matched by their contract name after stripping the recording's namespace
(``/anbot/nozzle/pose`` -> ``nozzle/pose``). Driver samples carry the *header stamps*, so a
replay does not depend on when the recorder received each message.

The bag is opened by :func:`pcrc_nodes.bags.io.opener.open_bag` (raw CDR per topic). Two
decoders give the same samples. The fast one (the default) decodes only the fields the
extractors read, a whole topic at a time, straight from the CDR bytes
(:mod:`pcrc_msgs_py.cdr.columns`), into :class:`~pcrc_nodes.core.stream.replay.Columns`. The
full one builds every message with rosbags and picks the fields from it; it serves storage,
types and messages the fast one does not handle (big-endian CDR, non-empty struct sequences),
and, on bags rosbags opens, is the reference the fast one is tested against on every shipped
bag. Either way repeated or backward stamps are dropped by the live nodes' own
:class:`~pcrc_nodes.core.stream.stamps.StampGuard`.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from pcrc_msgs_py.cdr import SCHEMAS
from pcrc_msgs_py.cdr import columns as cdr
from pcrc_msgs_py.contract import TOPICS
from pcrc_nodes.bags.io.opener import Bag, open_bag, typestore
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES
from pcrc_nodes.core.stream.replay import Columns, DriverSample, Samples, held_streams
from pcrc_nodes.core.stream.stamps import StampGuard

__all__ = ["BagContents", "Decoder", "read_bag"]

#: ``fast``: CDR fields straight from the bytes where possible; ``full``: rosbags for all
Decoder = Literal["fast", "full"]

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
    driver: dict[str, Sequence[tuple[int, dict[str, Any]]]] = field(default_factory=dict)
    outputs: dict[str, list[Any]] = field(default_factory=dict)
    duration_ns: int = 0
    message_count: int = 0
    rejected: dict[str, int] = field(default_factory=dict)
    #: malformed messages per ``"stream: reason"`` (not valid CDR, or lacking a field the
    #: extractor reads), dropped as the live node drops them
    invalid: dict[str, int] = field(default_factory=dict)

    @property
    def streams(self) -> set[str]:
        """The driver streams present."""
        return {s for s, v in self.driver.items() if v}

    def driver_samples(
        self, *, signals: bool, held_ns: int | None = None
    ) -> Iterator[DriverSample]:
        """Driver samples of every stream (``pcrc/signals`` only if ``signals``), each stream in
        stamp order; streams are independent, so their interleaving does not matter. With
        ``held_ns``, only those a replay on that tick step needs (:func:`held_streams`)."""
        for stream, samples in self.driver_streams(signals=signals, held_ns=held_ns).items():
            for stamp, f in samples:
                yield stamp, stream, f

    def driver_streams(self, *, signals: bool, held_ns: int | None = None) -> dict[str, Samples]:
        """:meth:`driver_samples` per stream (each a sequence of ``(stamp, fields)``, a
        :class:`~pcrc_nodes.core.stream.replay.Columns` where the decoder gave one)."""
        streams: dict[str, Samples] = {
            s: v for s, v in self.driver.items() if signals or s != "pcrc/signals"
        }
        return streams if held_ns is None else held_streams(streams, held_ns)


@functools.lru_cache(maxsize=256)
def split_topic(topic: str) -> tuple[str, str] | None:
    """(namespace, contract name) for a recorded topic, or None if it is not pcrc's."""
    for name in sorted(TOPICS, key=len, reverse=True):
        if name.startswith("/"):
            continue
        if topic.endswith("/" + name):
            return topic[: -len(name) - 1], name
    return None


def _wanted(names: set[str], outputs: bool) -> set[str]:
    """The contract names to read from a bag holding ``names``."""
    drivers = names & (set(_DRIVER) - {"pcrc/signals"})
    return {
        n
        for n in names
        if (n in _DRIVER and not (n == "pcrc/signals" and drivers)) or (outputs and n in _OUTPUTS)
    }


def read_bag(path: str | Path, *, outputs: bool = True, decoder: Decoder = "fast") -> BagContents:
    """Read a pcrc bag; InputError names what is wrong with it.

    ``outputs=False`` skips the recorded decisions (a replay recomputes them), and recorded
    ``pcrc/signals`` are only decoded for cells without driver streams (the maze), which
    together halve the decoding of an ANBOT bag. ``decoder`` picks the fast or the full
    decoder (module docstring); both give the same samples."""
    names: dict[str, tuple[str, str]] = {}

    def want(topic: str) -> bool:  # what _wanted can pick: the rest is not even indexed
        split = split_topic(topic)
        if split is None or not (split[1] in _DRIVER or (outputs and split[1] in _OUTPUTS)):
            return False
        names[topic] = split
        return True

    bag = open_bag(path, want, prefer="mcap" if decoder == "fast" else "rosbags")
    if bag.reader == "mcap":
        return _read_fast(bag, names, outputs)
    return _read_full(bag, names, outputs)


def _replay_guard() -> StampGuard:
    """The live nodes' stamp checks, as a replay applies them (each message at its stamp)."""
    return StampGuard(0)


# ----------------------------------------------------------------------------- full decoder


def _read_full(bag: Bag, names: dict[str, tuple[str, str]], outputs: bool) -> BagContents:
    """Every wanted message built by rosbags, its fields picked by :func:`_fields`."""
    out = BagContents(path=bag.path, namespace="")
    out.duration_ns = bag.duration_ns
    wanted = _wanted({names[t][1] for t in bag.topics}, outputs)
    chosen = [t for t, rt in bag.topics.items() if names[t][1] in wanted]
    for t in sorted(chosen, key=lambda t: int(bag.topics[t].log_times[0])):
        out.namespace = out.namespace or names[t][0]
    guard = _replay_guard()
    lists: dict[str, list[tuple[int, dict[str, Any]]]] = {}
    for rt, _t, raw in bag.messages(chosen):
        name = names[rt.topic][1]
        out.message_count += 1
        try:
            msg = bag.deserialize(raw, rt.msgtype)
        except Exception:  # rosbags raises several types for bytes that are not CDR
            _count(out.invalid, name, "undecodable")
            continue
        if name in _OUTPUTS:
            out.outputs.setdefault(name, []).append(msg)
            continue
        try:
            fields = _fields(name, msg)
        except (KeyError, IndexError, ValueError):
            _count(out.invalid, name, "missing_field")  # the live extractor rejects it too
            continue
        stream = lists.setdefault(name, [])
        stamp = _stamp(msg)
        if name != "pcrc/signals" and guard.check(name, stamp, max(stamp, 1)) is not None:
            out.rejected[name] = out.rejected.get(name, 0) + 1
            continue
        stream.append((stamp, fields))
    out.driver.update(lists)
    return out


def _count(counts: dict[str, int], stream: str, reason: str, n: int = 1) -> None:
    if n:
        key = f"{stream}: {reason}"
        counts[key] = counts.get(key, 0) + n


# ----------------------------------------------------------------------------- fast decoder


def _read_fast(bag: Bag, names: dict[str, tuple[str, str]], outputs: bool) -> BagContents:
    """Driver fields decoded a topic at a time, straight from the CDR bytes."""
    raw = bag.raw
    wanted = _wanted({names[t][1] for t in raw.topics}, outputs)
    out = BagContents(path=bag.path, namespace="")
    out.duration_ns = bag.duration_ns
    guard = _replay_guard()
    # streams in the order their first messages came, as the full decoder meets them
    for topic, rt in sorted(raw.topics.items(), key=lambda kv: int(kv[1].log_times[0])):
        ns, name = names[topic]
        if name not in wanted:
            continue
        out.namespace = out.namespace or ns
        out.message_count += len(rt.log_times)
        if name in _OUTPUTS:
            msgs = out.outputs.setdefault(name, [])
            for s, e in zip(rt.starts.tolist(), rt.ends.tolist(), strict=True):
                try:
                    msgs.append(bag.deserialize(raw.data[s:e], rt.msgtype))
                except Exception:  # rosbags raises several types for bytes that are not CDR
                    _count(out.invalid, name, "undecodable")
            continue
        stamps, samples = _decode_stream(name, rt.msgtype, raw.data, rt.starts, rt.ends, out)
        if name != "pcrc/signals" and len(stamps):
            ok = guard.replayed(name, stamps)
            if not ok.all():
                out.rejected[name] = out.rejected.get(name, 0) + int((~ok).sum())
                samples = (
                    samples.take(ok)
                    if isinstance(samples, Columns)
                    else [x for x, k in zip(samples, ok, strict=True) if k]
                )
        if len(samples):
            out.driver[name] = samples
    return out


def _decode_stream(
    name: str,
    msgtype: str,
    data: bytes,
    starts: NDArray[np.int64],
    ends: NDArray[np.int64],
    out: BagContents,
) -> tuple[NDArray[np.int64], Sequence[tuple[int, dict[str, Any]]]]:
    """(header stamps, samples) of one driver topic, in log-time order; malformed messages
    are counted in ``out.invalid`` and left out."""
    schema = SCHEMAS.get(msgtype)
    fields = (*_STAMP, *_FIELDS.get(name, ()))
    decoded = cdr.decode(data, starts, ends, schema, fields) if schema is not None else None
    if decoded is None or decoded.fallback:
        return _decode_stream_full(name, msgtype, data, starts, ends, out)
    for _i, reason, _detail in decoded.errors:
        _count(out.invalid, name, reason)
    n = len(starts)
    stamp = np.zeros(n, dtype=np.int64)
    ok = np.zeros(n, dtype=bool)
    parts: list[tuple[NDArray[np.int64], dict[str, np.ndarray]]] = []
    for g in decoded.groups:
        stamp[g.index] = g.numbers["header.stamp.sec"][:, 0].astype(np.int64) * _NS + g.numbers[
            "header.stamp.nanosec"
        ][:, 0].astype(np.int64)
        try:
            cols = _columns(name, g)
        except (KeyError, IndexError, ValueError):
            _count(out.invalid, name, "missing_field", len(g.index))
            continue
        ok[g.index] = True
        parts.append((g.index, cols))
    if not parts:
        return np.zeros(0, dtype=np.int64), []
    keys = set(parts[0][1])
    shapes = {k: parts[0][1][k].shape[1:] for k in keys}
    if name == "pcrc/signals" or any(
        set(c) != keys or any(c[k].shape[1:] != shapes[k] for k in keys) for _, c in parts
    ):  # not one shape for the whole stream (e.g. Joy messages with different button counts)
        rows: dict[int, dict[str, Any]] = {}
        for index, c in parts:
            for r, i in enumerate(index.tolist()):
                rows[i] = _row(name, c, r)
        order = np.flatnonzero(ok)
        return stamp[order], [(int(stamp[i]), rows[int(i)]) for i in order]
    order = np.flatnonzero(ok)
    where = np.empty(n, dtype=np.int64)  # input index -> row in the concatenation
    where[np.concatenate([i for i, _ in parts])] = np.arange(sum(len(i) for i, _ in parts))
    values = {k: np.concatenate([c[k] for _, c in parts])[where[order]] for k in keys}
    return stamp[order], Columns(stamp[order], values)


_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
#: the numeric fields :func:`_columns` reads per stream (strings come with every group)
_FIELDS: dict[str, tuple[str, ...]] = {
    "joint_states": ("position",),
    "nozzle/pose": tuple(f"pose.position.{a}" for a in "xyz")
    + tuple(f"pose.orientation.{a}" for a in "xyzw"),
    "handlebar/wrench": tuple(f"wrench.force.{a}" for a in "xyz"),
    "hoist/handle_wrench": tuple(f"wrench.force.{a}" for a in "xyz"),
    "switches": ("buttons",),
    "hoist/impact": ("buttons",),
    "hoist/odom": ("twist.twist.linear.x", "twist.twist.linear.y"),
    "hoist/range_left": ("range",),
    "hoist/range_right": ("range",),
    "pcrc/signals": ("position",),
}


def _row(name: str, cols: dict[str, np.ndarray], r: int) -> dict[str, Any]:
    """One sample's fields, as :func:`_fields` gives them."""
    if name == "pcrc/signals":
        names, values = cols["name"], cols["position"][r]
        return dict(zip(names, (float(x) for x in values), strict=True))
    if name == "switches":
        return {"buttons": [int(b) for b in cols["buttons"][r]]}
    return {k: v[r] for k, v in cols.items()}


def _columns(name: str, g: cdr.Group) -> dict[str, np.ndarray]:
    """The fields :func:`_fields` picks, for a group of messages of one layout; raises
    KeyError, IndexError or ValueError where :func:`_fields` would."""
    v = g.numbers
    if name == "joint_states":
        index = {n: i for i, n in enumerate(g.strings["name"])}
        pos = v["position"]
        cols = [index[j] for j in JOINT_NAMES]
        if any(c >= pos.shape[1] for c in cols):
            raise IndexError("fewer positions than names")
        return {"position": pos[:, cols].astype(float)}
    if name == "nozzle/pose":
        p, o = "pose.position.", "pose.orientation."
        return {
            "position": np.hstack([v[p + a] for a in "xyz"]),
            "orientation": np.hstack([v[o + a] for a in "xyzw"]),
        }
    if name in ("handlebar/wrench", "hoist/handle_wrench"):
        return {"force": np.hstack([v["wrench.force." + a] for a in "xyz"])}
    if name == "switches":
        return {"buttons": v["buttons"].astype(np.int64)}
    if name == "hoist/impact":
        b = v["buttons"]
        return {"impact": b[:, 0].astype(np.int64) if b.shape[1] else np.zeros(len(b), int)}
    if name == "hoist/odom":
        t = "twist.twist.linear."
        return {"vx": v[t + "x"][:, 0], "vy": v[t + "y"][:, 0]}
    if name in ("hoist/range_left", "hoist/range_right"):
        return {"range": v["range"][:, 0].astype(float)}
    if name == "pcrc/signals":
        names = g.strings["name"]
        if len(names) != v["position"].shape[1]:
            raise ValueError("names and positions differ in length")
        return {"name": np.array(names, dtype=object), "position": v["position"]}
    raise KeyError(name)


def _decode_stream_full(
    name: str,
    msgtype: str,
    data: bytes,
    starts: NDArray[np.int64],
    ends: NDArray[np.int64],
    out: BagContents,
) -> tuple[NDArray[np.int64], list[tuple[int, dict[str, Any]]]]:
    """:func:`_decode_stream` through rosbags, for types or messages the CDR reader leaves."""
    store = typestore()
    samples: list[tuple[int, dict[str, Any]]] = []
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        try:
            msg = store.deserialize_cdr(data[s:e], msgtype)
        except Exception:  # rosbags raises several types for bytes that are not CDR
            _count(out.invalid, name, "undecodable")
            continue
        try:
            samples.append((_stamp(msg), _fields(name, msg)))
        except (KeyError, IndexError, ValueError):
            _count(out.invalid, name, "missing_field")
    return np.array([t for t, _ in samples], dtype=np.int64), samples

"""In-process replay: driver samples (from a simulator or a bag) through the extractors onto
the tick grid, exactly as the live extractor and tracker nodes do, without DDS.

A *driver sample* is ``(stamp_ns, stream, fields)`` where ``stream`` is a contract topic name
(``joint_states``, ``nozzle/pose`` ...) and ``fields`` the decoded values (the simulators'
track fields).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.observe.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.observe.extract import (
    BlastingExtractor,
    ForceExtractor,
    HoistExtractor,
    ManipulabilityExtractor,
    SignalSample,
    SwitchExtractor,
)
from pcrc_nodes.core.observe.kinematics import UR10
from pcrc_nodes.core.sim.common import Scenario
from pcrc_nodes.core.stream.ticks import NEVER, TickEngine, TickGrid

__all__ = [
    "HOLD_SAFE",
    "STREAM_OF_TRACK",
    "Columns",
    "DriverSample",
    "Extractors",
    "Samples",
    "grid_signals",
    "held_samples",
    "held_streams",
    "scenario_samples",
]

DriverSample = tuple[int, str, Mapping[str, Any]]

_NS = 1_000_000_000

#: simulator track name -> contract topic
STREAM_OF_TRACK = {
    "joint_states": "joint_states",
    "nozzle_pose": "nozzle/pose",
    "handlebar_wrench": "handlebar/wrench",
    "switches": "switches",
    "odom": "hoist/odom",
    "range_left": "hoist/range_left",
    "range_right": "hoist/range_right",
    "impact": "hoist/impact",
    "handle_wrench": "hoist/handle_wrench",
    "signals": "pcrc/signals",
}


#: Driver streams whose extractor output at every tick depends only on the samples some tick
#: holds (pointwise extractors; the blasting extractor's path variation reads the pose held at
#: each tick), so a replay may drop the others (:meth:`TickGrid.held_mask`). Not hoist/odom:
#: its acceleration differences successive samples. Not pcrc/signals: a message holds
#: several signals.
HOLD_SAFE = frozenset(
    {
        "joint_states",
        "nozzle/pose",
        "handlebar/wrench",
        "switches",
        "hoist/range_left",
        "hoist/range_right",
        "hoist/impact",
        "hoist/handle_wrench",
    }
)


ArrayLikeInt = Sequence[int] | NDArray[np.int64]


class Columns(Sequence[tuple[int, dict[str, Any]]]):
    """The samples of one driver stream as arrays: sample ``k`` is ``stamps[k]`` with
    ``{name: values[name][k]}`` (a row for vector fields). Reads as a sequence of
    ``(stamp, fields)`` like a list of samples."""

    __slots__ = ("stamps", "values")

    def __init__(self, stamps: ArrayLikeInt, values: Mapping[str, np.ndarray]) -> None:
        self.stamps: NDArray[np.int64] = np.asarray(stamps, dtype=np.int64)
        self.values = dict(values)
        for name, v in self.values.items():
            if len(v) != len(self.stamps):
                raise ValueError(f"{name}: {len(v)} values for {len(self.stamps)} stamps")

    def __len__(self) -> int:
        return len(self.stamps)

    @overload
    def __getitem__(self, i: int) -> tuple[int, dict[str, Any]]: ...
    @overload
    def __getitem__(self, i: slice) -> Columns: ...
    def __getitem__(self, i: int | slice) -> tuple[int, dict[str, Any]] | Columns:
        if isinstance(i, slice):
            return Columns(self.stamps[i], {k: v[i] for k, v in self.values.items()})
        return int(self.stamps[i]), {k: v[i] for k, v in self.values.items()}

    def take(self, index: NDArray[np.bool_] | NDArray[np.int64]) -> Columns:
        """The samples selected by a boolean mask or an index array."""
        return Columns(self.stamps[index], {k: v[index] for k, v in self.values.items()})

    def __repr__(self) -> str:
        return f"Columns({len(self)} samples, fields {sorted(self.values)})"


Samples = Sequence[tuple[int, Mapping[str, Any]]]


def held_streams(streams: Mapping[str, Samples], step_ns: int) -> dict[str, Samples]:
    """The samples of ``streams`` a replay on the grid ``k * step_ns`` needs, per stream: for
    the :data:`HOLD_SAFE` streams only those some tick holds (:meth:`TickGrid.held_mask`; a
    stream whose stamps do not increase strictly is kept whole), every sample of the others.
    The extractors and the tick engine fed these give exactly the ticks they give fed all."""
    grid = TickGrid(step_ns)
    out: dict[str, Samples] = {}
    for stream, samples in streams.items():
        if stream in HOLD_SAFE and len(samples) > 1:
            cols = samples if isinstance(samples, Columns) else None
            stamps = cols.stamps if cols is not None else np.array([t for t, _ in samples])
            if np.all(stamps[1:] > stamps[:-1]):
                keep = np.flatnonzero(grid.held_mask(stamps))
                samples = cols.take(keep) if cols is not None else [samples[int(i)] for i in keep]
        out[stream] = samples
    return out


def held_samples(streams: Mapping[str, Samples], step_ns: int) -> Iterator[DriverSample]:
    """:func:`held_streams` as driver samples, stream after stream."""
    for stream, samples in held_streams(streams, step_ns).items():
        for stamp, f in samples:
            yield stamp, stream, f


def scenario_samples(scenario: Scenario, offset_ns: int = 0) -> list[DriverSample]:
    """Every sample of every track, merged in stamp order (ties in track order)."""
    events: list[tuple[int, int, int, str]] = []
    for order, (name, track) in enumerate(scenario.tracks.items()):
        stamps = np.round(track.times * _NS).astype(np.int64) + offset_ns
        events += [(int(s), order, i, name) for i, s in enumerate(stamps)]
    events.sort()
    out: list[DriverSample] = []
    for stamp, _, i, name in events:
        values = scenario.tracks[name].values
        out.append((stamp, STREAM_OF_TRACK[name], {k: v[i] for k, v in values.items()}))
    return out


@dataclass
class Extractors:
    """Every extractor of a cell, dispatched by stream."""

    blasting: BlastingExtractor | None = None
    manipulability: ManipulabilityExtractor | None = None
    force: ForceExtractor | None = None
    switches: SwitchExtractor | None = None
    hoist: HoistExtractor | None = None

    @classmethod
    def anbot(cls, wall: WallPlane, path: ExpectedPath, step_ns: int) -> Extractors:
        """The ANBOT cell's extractors (C1 and C4 signals)."""
        return cls(
            blasting=BlastingExtractor(wall, path, step_ns),
            manipulability=ManipulabilityExtractor(UR10()),
            force=ForceExtractor("force"),
            switches=SwitchExtractor({"bm": (0, 1), "bb": (2, 3)}),
        )

    @classmethod
    def smart_hoist(cls) -> Extractors:
        """The Smart Hoist cell's extractor (C2 signals)."""
        return cls(hoist=HoistExtractor())

    def feed(self, stamp: int, stream: str, f: Mapping[str, Any]) -> list[SignalSample]:
        """Signal samples produced by one driver sample (none for streams not handled)."""
        if stream == "pcrc/signals":
            return [(stamp, str(k), float(v)) for k, v in f.items()]
        if stream == "joint_states" and self.manipulability is not None:
            return self.manipulability.feed(stamp, f["position"])
        if stream == "nozzle/pose" and self.blasting is not None:
            return self.blasting.feed(stamp, f["position"], f["orientation"])
        if stream == "handlebar/wrench" and self.force is not None:
            return self.force.feed(stamp, f["force"])
        if stream == "switches" and self.switches is not None:
            return self.switches.feed(stamp, [int(b) for b in f["buttons"]])
        h = self.hoist
        if h is None:
            return []
        if stream == "hoist/odom":
            return h.odometry(stamp, float(f["vx"]), float(f["vy"]))
        if stream in ("hoist/range_left", "hoist/range_right"):
            return h.range(stamp, stream.rsplit("_", 1)[1], float(f["range"]))
        if stream == "hoist/impact":
            return h.impact(stamp, bool(f["impact"]))
        if stream == "hoist/handle_wrench":
            return h.handle(stamp, f["force"])
        return []

    def run(self, samples: Iterable[DriverSample]) -> Iterator[SignalSample]:
        """Signal samples of a whole driver stream, in order."""
        for stamp, stream, f in samples:
            yield from self.feed(stamp, stream, f)

    def run_streams(self, streams: Mapping[str, Samples]) -> Iterator[SignalSample]:
        """:meth:`run` of the streams' samples, stream after stream: the same signal samples
        in the same order (a test pins it on every shipped bag). Streams held as
        :class:`Columns` go through their extractor at once where it has a batch form: the
        nozzle poses' geometry
        (:meth:`~pcrc_nodes.core.observe.extract.BlastingExtractor.feed_many`), the
        manipulability's J J^T and determinants (``ManipulabilityExtractor.feed_many``), the
        switches (``SwitchExtractor.feed_many``) and the force norms (``ForceExtractor.feed_many``, ``HoistExtractor.handle_many``)."""
        for stream, samples in streams.items():
            many = self._many(stream, samples) if isinstance(samples, Columns) else None
            if many is not None:
                yield from many
                continue
            for stamp, f in samples:
                yield from self.feed(stamp, stream, f)

    def _many(self, stream: str, cols: Columns) -> list[SignalSample] | None:
        """The signal samples of a whole stream by its extractor's batch form, or None."""
        v = cols.values
        force = v.get("force")
        rows = force is not None and force.ndim == 2
        if stream == "nozzle/pose" and self.blasting is not None:
            if {"position", "orientation"} <= v.keys():
                return self.blasting.feed_many(
                    cols.stamps.tolist(), v["position"], v["orientation"]
                )
        elif stream == "joint_states" and self.manipulability is not None:
            q = v.get("position")
            if q is not None and q.ndim == 2:
                return self.manipulability.feed_many(cols.stamps.tolist(), q)
        elif stream == "switches" and self.switches is not None:
            b = v.get("buttons")
            if b is not None and b.ndim == 2:
                return self.switches.feed_many(cols.stamps.tolist(), b)
        elif stream == "handlebar/wrench" and self.force is not None and rows:
            return self.force.feed_many(cols.stamps.tolist(), v["force"])
        elif stream == "hoist/handle_wrench" and self.hoist is not None and rows:
            return self.hoist.handle_many(cols.stamps.tolist(), v["force"])
        elif stream == "hoist/odom" and self.hoist is not None and _flat(v, "vx", "vy"):
            vx, vy = (np.asarray(v[k], dtype=float) for k in ("vx", "vy"))
            return self.hoist.odometry_many(cols.stamps.tolist(), vx.tolist(), vy.tolist())
        elif stream in _RANGES and self.hoist is not None and _flat(v, "range"):
            name = f"distance_{stream.rsplit('_', 1)[1]}"  # HoistExtractor.range's
            metres = np.asarray(v["range"], dtype=float).tolist()
            return [(s, name, m) for s, m in zip(cols.stamps.tolist(), metres, strict=True)]
        return None


_RANGES = ("hoist/range_left", "hoist/range_right")


def _flat(values: Mapping[str, np.ndarray], *names: str) -> bool:
    """Each of ``names`` is a field of one number per sample."""
    return all(n in values and np.ndim(values[n]) == 1 for n in names)


def grid_signals(
    samples: Iterable[SignalSample], names: Sequence[str], step_ns: int, *, every: int = 256
) -> tuple[list[float], list[dict[str, float]]]:
    """Hold ``names`` on the tick grid as a live tracker does (the same :class:`TickEngine`,
    ticking on the data alone): ticks from the first grid point where every signal has a
    sample, each from the latest sample at or before it, up to the last tick every signal has
    data for. Returns (tick times in s, rows).

    The engine is asked for due ticks after every ``every`` accepted samples and at the end,
    not after each one (a live tracker asks after each message, to publish at once): a tick
    due at the watermark is final, since each signal's later samples are stamped after it, so
    asking less often gives the same ticks, while the buffers stay bounded."""
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    engine: TickEngine[float] = TickEngine(names, step_ns, max_catch_up=10**9)
    times: list[float] = []
    rows: list[dict[str, float]] = []
    wanted = engine.held.names

    def flush() -> None:
        for t, held in engine.due(NEVER)[0]:
            times.append(t / _NS)
            rows.append({n: v for n, (_, v) in held.items()})

    added = 0
    for stamp, name, value in samples:
        if name in wanted and engine.add(name, stamp, value):
            added += 1
            if added % every == 0:
                flush()
    flush()
    return times, rows

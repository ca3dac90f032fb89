"""In-process replay: driver samples (from a simulator or a bag) through the extractors onto
the tick grid, exactly as the live extractor and tracker nodes do, without DDS.

A *driver sample* is ``(stamp_ns, stream, fields)`` where ``stream`` is a contract topic name
(``joint_states``, ``nozzle/pose`` ...) and ``fields`` the decoded values (the simulators'
track fields).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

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
from pcrc_nodes.core.stream.ticks import NEVER, TickEngine

__all__ = [
    "STREAM_OF_TRACK",
    "DriverSample",
    "Extractors",
    "grid_signals",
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


def grid_signals(
    samples: Iterable[SignalSample], names: Sequence[str], step_ns: int
) -> tuple[list[float], list[dict[str, float]]]:
    """Hold ``names`` on the tick grid as a live tracker does (the same :class:`TickEngine`,
    ticking on the data alone): ticks from the first grid point where every signal has a
    sample, each from the latest sample at or before it, up to the last tick every signal has
    data for. Returns (tick times in s, rows)."""
    engine: TickEngine[float] = TickEngine(names, step_ns, max_catch_up=10**9)
    times: list[float] = []
    rows: list[dict[str, float]] = []
    wanted = engine.held.names
    for stamp, name, value in samples:
        if name in wanted and engine.add(name, stamp, value):
            for t, held in engine.due(NEVER)[0]:
                times.append(t / _NS)
                rows.append({n: v for n, (_, v) in held.items()})
    return times, rows

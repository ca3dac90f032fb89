"""Network faults on a recorded bag: for the in-process replay (faulted driver samples, with
repeated and backward stamps rejected per stream as the live nodes reject them) and as a
fault-injected copy of the bag for a live replay over DDS (messages lost, repeated or moved in
*log time*, which is when `bag play` publishes them; the serialized messages and their header
stamps are unchanged)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from pcrc_nodes.bags.io.compress import write_rows
from pcrc_nodes.bags.io.opener import open_reader
from pcrc_nodes.bags.reader import BagContents
from pcrc_nodes.core.sim.faults import (
    FaultSpec,
    FaultStats,
    accept_increasing,
    inject,
    outages,
    stream_seed,
)

__all__ = ["FaultedBag", "fault_contents", "write_faulted_bag"]


@dataclass
class FaultedBag:
    """A faulted copy of a bag's contents and what the faults did, per stream."""

    contents: BagContents
    stats: dict[str, FaultStats] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)

    @property
    def total(self) -> FaultStats:
        """Every stream's faults summed."""
        out = FaultStats()
        for s in self.stats.values():
            out = out + s
        return out


def fault_contents(
    bag: BagContents, spec: FaultSpec, seed: int, streams: Sequence[str] | None = None
) -> FaultedBag:
    """``bag`` with ``spec`` applied to each driver stream (default: all but the recorded
    ``pcrc/signals``, which the ANBOT and hoist cells compute themselves): arrivals are the
    header stamps, outages are shared by all streams, and what a node would reject as a
    repeated or backward stamp is removed and counted."""
    names = [s for s in bag.driver if s != "pcrc/signals"] if streams is None else list(streams)
    stamps = [t for s in names for t, _ in bag.driver.get(s, [])]
    windows = outages(spec, min(stamps), max(stamps) + 1, seed) if stamps else []
    out = FaultedBag(replace(bag, driver=dict(bag.driver), rejected=dict(bag.rejected)))
    for s in names:
        samples = bag.driver.get(s, [])
        times = [t for t, _ in samples]
        deliveries, stats = inject(times, spec, stream_seed(seed, s), windows)
        kept, rejected = accept_increasing(deliveries, times)
        out.contents.driver[s] = [samples[i] for i in kept]
        out.stats[s] = stats
        out.rejected[s] = rejected
    return out


def write_faulted_bag(
    src: Path, dst: Path, spec: FaultSpec, seed: int, topics: Sequence[str] | None = None
) -> dict[str, FaultStats]:
    """Write a copy of bag ``src`` to ``dst`` (MCAP, zstd) with ``spec`` applied to ``topics``
    (default: every topic) in log time; other topics are copied unchanged. Returns the faults
    per topic."""
    with open_reader(src) as r:
        wanted = {c.topic for c in r.connections} if topics is None else set(topics)
        missing = wanted - {c.topic for c in r.connections}
        if missing:
            raise ValueError(f"{src}: no topics {sorted(missing)} to fault")
        rows: dict[str, list[tuple[int, int, bytes]]] = {}
        for c, t, raw in r.messages():
            rows.setdefault(c.topic, []).append((t, c.id, bytes(raw)))
        windows = outages(spec, r.start_time, r.end_time + 1, seed)
        out: list[tuple[int, int, bytes]] = []
        stats: dict[str, FaultStats] = {}
        for topic, msgs in rows.items():
            if topic not in wanted:
                out += msgs
                continue
            deliveries, stats[topic] = inject(
                [t for t, _, _ in msgs], spec, stream_seed(seed, topic), windows
            )
            out += [(d.arrival_ns, msgs[d.sample][1], msgs[d.sample][2]) for d in deliveries]
        out.sort(key=lambda row: row[0])
        write_rows(r, dst, out)
    return stats

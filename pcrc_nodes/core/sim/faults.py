"""Deterministic, seeded network faults on a stream of time-stamped samples.

A fault plan turns the nominal *arrival* times of one stream (one DDS writer) into deliveries:
messages are lost (random drops, or every message inside an outage window), delivered twice,
overtaken by their successor, or delayed by jitter. Header stamps are never touched: a network
delays and loses messages, it does not rewrite them, and the nodes key on header stamps. What
a receiver makes of the deliveries is :func:`accept_increasing`: a repeated or backward stamp is
rejected, exactly as every pcrc node rejects it per stream.

The same ``seed`` and stream key always give the same faults, so a faulted replay is as
reproducible as a clean one.
"""

from __future__ import annotations

import itertools
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

__all__ = [
    "Delivery",
    "FaultSpec",
    "FaultStats",
    "accept_increasing",
    "inject",
    "outages",
    "stream_seed",
]


@dataclass(frozen=True, slots=True)
class FaultSpec:
    """What goes wrong on the wire. Probabilities are per message; times are ns.

    ``jitter_ns`` moves each arrival uniformly within ``±jitter_ns`` (arrivals may then cross);
    ``burst_ns`` long outages start once in every ``burst_every_ns`` at a seeded offset, and
    lose what falls inside (``burst_delivers``: a reliable link instead holds it and delivers
    it all when the outage ends).
    """

    drop: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    jitter_ns: int = 0
    burst_ns: int = 0
    burst_every_ns: int = 0
    burst_delivers: bool = False

    def __post_init__(self) -> None:
        for name in ("drop", "duplicate", "reorder"):
            p = getattr(self, name)
            if not 0.0 <= p < 1.0:
                raise ValueError(f"fault {name} = {p!r}: expected a probability in [0, 1)")
        if self.jitter_ns < 0 or self.burst_ns < 0 or self.burst_every_ns < 0:
            raise ValueError(f"fault times must be >= 0 ns: {self}")
        if self.burst_ns and self.burst_every_ns < self.burst_ns:
            raise ValueError(
                f"burst_every_ns = {self.burst_every_ns} must be >= burst_ns = {self.burst_ns}"
            )

    @property
    def clean(self) -> bool:
        """True when the plan changes nothing."""
        return not (self.drop or self.duplicate or self.reorder or self.jitter_ns or self.burst_ns)

    def describe(self) -> str:
        """A short label such as ``drop=0.05 jitter_ns=20000000``."""
        parts = [
            f"{f.name}={getattr(self, f.name)}"
            for f in fields(self)
            if getattr(self, f.name) != f.default
        ]
        return " ".join(parts) or "clean"


class Delivery(NamedTuple):
    """One message handed to the receiver: when, which input sample, and whether a copy."""

    arrival_ns: int
    sample: int
    duplicate: bool


@dataclass(frozen=True, slots=True)
class FaultStats:
    """What a plan did to a stream (or, summed, to several)."""

    sent: int = 0
    dropped: int = 0
    outage_lost: int = 0
    outage_delayed: int = 0
    duplicated: int = 0
    reordered: int = 0
    delivered: int = 0

    def __add__(self, other: FaultStats) -> FaultStats:
        return FaultStats(*(getattr(self, f.name) + getattr(other, f.name) for f in fields(self)))


def stream_seed(seed: int, stream: str) -> list[int]:
    """The random-generator key of one stream: independent streams, reproducible runs."""
    return [seed, zlib.crc32(stream.encode())]


def outages(spec: FaultSpec, start_ns: int, end_ns: int, seed: int) -> list[tuple[int, int]]:
    """Outage windows ``[begin, end)`` over ``[start_ns, end_ns)``: one per ``burst_every_ns``,
    shared by every stream (an outage is the link's, not a topic's)."""
    if not spec.burst_ns or end_ns <= start_ns:
        return []
    rng = np.random.default_rng([seed, 0x0B5])
    out = []
    for w in range(start_ns, end_ns, spec.burst_every_ns):
        begin = w + int(rng.integers(0, spec.burst_every_ns - spec.burst_ns + 1))
        if begin < end_ns:
            out.append((begin, begin + spec.burst_ns))
    return out


def _outage_end(t: int, windows: Sequence[tuple[int, int]]) -> int | None:
    for begin, end in windows:
        if begin <= t < end:
            return end
    return None


def inject(
    arrivals_ns: Sequence[int],
    spec: FaultSpec,
    seed: int | Sequence[int],
    windows: Sequence[tuple[int, int]] = (),
) -> tuple[list[Delivery], FaultStats]:
    """Deliveries, in arrival order, of a stream whose messages would arrive at
    ``arrivals_ns`` on a clean link."""
    rng = np.random.default_rng(seed)
    n = len(arrivals_ns)
    # one draw of each kind per message, whether used or not, so that turning one fault on
    # does not reshuffle the others
    u_drop, u_dup, u_reorder = rng.random(n), rng.random(n), rng.random(n)
    jitter = rng.integers(-spec.jitter_ns, spec.jitter_ns + 1, n) if spec.jitter_ns else np.zeros(n)
    arrival: dict[int, int] = {}
    lost = delayed = dropped = 0
    for i, nominal in enumerate(arrivals_ns):
        held = _outage_end(nominal, windows)
        if held is not None and not spec.burst_delivers:
            lost += 1
            continue
        if u_drop[i] < spec.drop:
            dropped += 1
            continue
        if held is not None:
            delayed += 1
            arrival[i] = held + i  # released in order when the link comes back
        else:
            arrival[i] = int(nominal) + int(jitter[i])
    reordered = 0
    kept = sorted(arrival)
    for a, b in itertools.pairwise(kept):
        if u_reorder[a] < spec.reorder and arrival[a] <= arrival[b]:
            arrival[a] = arrival[b] + 1  # overtaken by its successor
            reordered += 1
    out = [Delivery(t, i, False) for i, t in arrival.items()]
    dups = [Delivery(arrival[i] + 1, i, True) for i in kept if u_dup[i] < spec.duplicate]
    out += dups
    out.sort()
    stats = FaultStats(
        sent=n,
        dropped=dropped,
        outage_lost=lost,
        outage_delayed=delayed,
        duplicated=len(dups),
        reordered=reordered,
        delivered=len(out),
    )
    return out, stats


def accept_increasing(
    deliveries: Sequence[Delivery], stamps_ns: Sequence[int]
) -> tuple[list[int], int]:
    """What a node keeps of ``deliveries``: the indices whose stamp exceeds every stamp it
    accepted before (in arrival order), and how many it rejected as repeated or backward."""
    kept: list[int] = []
    last: int | None = None
    rejected = 0
    for d in deliveries:
        s = stamps_ns[d.sample]
        if last is not None and s <= last:
            rejected += 1
            continue
        kept.append(d.sample)
        last = s
    return kept, rejected

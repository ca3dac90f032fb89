"""The one tick engine: tick-grid arithmetic, held-signal buffers and the loop that turns
stamped samples into ticks, used by the live tracker, by `pcrc evaluate` and by bag replay.

Ticks lie on the grid ``origin + k * step`` in integer nanoseconds (the live trackers use
origin 0, so every tracker of a cell ticks at the same instants; `pcrc evaluate` of a CSV uses
the first sample's time). Tick ``T`` is computed once every signal has delivered a sample
stamped at or after ``T`` (each stream arrives in stamp order, so nothing older can still
come), or, for liveness when a stream stops, once the clock has passed ``T + delay``. It uses
each signal's latest sample stamped at or before ``T`` (not merely the latest to arrive), so
the result depends neither on delivery order nor on how the processes are scheduled, and
equals the offline evaluation of the same samples.
"""

from __future__ import annotations

import bisect
from collections import deque
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["NEVER", "HeldSignals", "TickEngine", "TickGrid", "hold_rows"]

V = TypeVar("V")

#: A clock reading before every stamp: ticks come from the data alone (replay, evaluate).
NEVER = -(10**18)


@dataclass(frozen=True, slots=True)
class TickGrid:
    """Ticks at ``origin_ns + k * step_ns``, each due ``delay_ns`` after its time."""

    step_ns: int
    delay_ns: int = 0
    max_catch_up: int = 100
    origin_ns: int = 0

    def __post_init__(self) -> None:
        if self.step_ns <= 0 or self.delay_ns < 0 or self.max_catch_up < 1:
            raise ValueError(f"bad tick grid {self}")

    def ceil(self, t_ns: int) -> int:
        """The first tick at or after ``t_ns``."""
        o = self.origin_ns
        return o - (-(t_ns - o) // self.step_ns) * self.step_ns

    def floor(self, t_ns: int) -> int:
        """The last tick at or before ``t_ns``."""
        o = self.origin_ns
        return o + (t_ns - o) // self.step_ns * self.step_ns

    def due(
        self, now_ns: int, last_ns: int | None, first_ns: int, watermark_ns: int | None = None
    ) -> tuple[list[int], int]:
        """Ticks due at clock ``now_ns`` after tick ``last_ns`` (None before the first), never
        before ``first_ns``: those at or before ``watermark_ns`` (every input has data up to
        there) or before ``now_ns - delay``. Returns (ticks, how many were skipped past
        ``max_catch_up``)."""
        # floor() and ceil() inlined, max() as comparisons (equal ints either way): the live
        # tracker asks this on every message and timer tick
        o = self.origin_ns
        step = self.step_ns
        newest = o + (now_ns - self.delay_ns - o) // step * step
        if watermark_ns is not None:
            w = o + (watermark_ns - o) // step * step
            if w > newest:
                newest = w
        start = o - (-(first_ns - o) // step) * step
        if last_ns is not None and last_ns + step > start:
            start = last_ns + step
        if newest < start:
            return [], 0
        n = (newest - start) // step + 1
        skipped = n - self.max_catch_up if n > self.max_catch_up else 0
        start += skipped * step
        if start == newest:
            return [start], skipped
        return list(range(start, newest + 1, step)), skipped

    def held_mask(self, stamps_ns: ArrayLike) -> NDArray[np.bool_]:
        """Which of a stream's samples (stamps strictly increasing) some tick holds: sample
        ``i`` is the latest at or before a tick exactly when a tick lies in
        ``[stamp_i, stamp_i+1)``, and the last sample always is.

        A :class:`TickEngine` (and a :class:`~pcrc_nodes.core.observe.extract.TickHold`) fed
        only these samples computes every tick as with all of them: each tick reads the
        latest sample at or before it, which is kept; the newest stamp (the watermark) is
        kept; and a dropped first sample has the same first tick as the sample after it
        (no tick lies between them). So a replay may skip extracting the others."""
        s = np.asarray(stamps_ns, dtype=np.int64)
        if s.ndim != 1:
            raise ValueError(f"stamps must be one-dimensional, got shape {s.shape}")
        keep = np.ones(len(s), dtype=bool)
        if len(s) > 1:
            if np.any(s[1:] <= s[:-1]):
                raise ValueError("stamps must increase strictly")
            o = self.origin_ns
            first_tick = o - ((o - s[:-1]) // self.step_ns) * self.step_ns  # ceil, as ceil()
            keep[:-1] = first_tick < s[1:]
        return keep


class HeldSignals(Generic[V]):
    """Recent samples of each signal, answering "latest value stamped at or before T"."""

    def __init__(self, names: Iterable[str], keep_ns: int) -> None:
        self.names = frozenset(names)
        self.keep_ns = keep_ns
        self._s: dict[str, deque[tuple[int, V]]] = {n: deque() for n in self.names}
        self._stamps: dict[str, deque[int]] = {n: deque() for n in self.names}

    def add(self, name: str, stamp_ns: int, value: V) -> bool:
        """Store a sample; False (not stored) when its stamp goes backwards or repeats."""
        stamps = self._stamps[name]
        if stamps and stamp_ns <= stamps[-1]:
            return False
        stamps.append(stamp_ns)
        self._s[name].append((stamp_ns, value))
        return True

    def watermark_ns(self) -> int | None:
        """The newest time every signal has data up to (None until each has some)."""
        if any(not b for b in self._stamps.values()):
            return None
        return min(b[-1] for b in self._stamps.values())

    def first_common_ns(self) -> int | None:
        """The earliest time at which every signal has a sample (None until then)."""
        if any(not b for b in self._stamps.values()):
            return None
        return max(b[0] for b in self._stamps.values())

    def newest_ns(self) -> int | None:
        """The newest stamp held for any signal (None when nothing is held)."""
        return max((b[-1] for b in self._stamps.values() if b), default=None)

    def held(self, t_ns: int) -> Mapping[str, tuple[int, V]] | None:
        """Each signal's latest (stamp, value) at or before ``t_ns``; None if one has none."""
        out: dict[str, tuple[int, V]] = {}
        samples = self._s
        for name, stamps in self._stamps.items():
            if stamps and stamps[-1] <= t_ns:  # the newest (live: nearly always)
                out[name] = samples[name][-1]
                continue
            # stamps increase: bisect for the last one at or before t (buffers can be long
            # when one stream runs far ahead of another, e.g. in a replay)
            i = bisect.bisect_right(stamps, t_ns) - 1
            if i < 0:
                return None
            out[name] = samples[name][i]
        return out

    def prune(self, before_ns: int) -> None:
        """Drop samples no longer needed for ticks at or after ``before_ns``, keeping the
        latest one at or before it."""
        edge = before_ns - self.keep_ns
        for name, stamps in self._stamps.items():
            if len(stamps) > 1 and stamps[1] <= edge:
                buf = self._s[name]
                while len(stamps) > 1 and stamps[1] <= edge:
                    stamps.popleft()
                    buf.popleft()

    def trim(self, n: int) -> None:
        """Keep at most the newest ``n`` samples of each signal (a bound while no tick runs)."""
        for name, stamps in self._stamps.items():
            buf = self._s[name]
            while len(stamps) > n:
                stamps.popleft()
                buf.popleft()

    def drop_after(self, t_ns: int) -> int:
        """Forget samples stamped after ``t_ns`` (they failed a later sanity check); returns
        how many were dropped."""
        dropped = 0
        for name, stamps in self._stamps.items():
            buf = self._s[name]
            while stamps and stamps[-1] > t_ns:
                stamps.pop()
                buf.pop()
                dropped += 1
        return dropped


class TickEngine(Generic[V]):
    """Held signals on a tick grid: add samples as they arrive, ask which ticks are due.

    The live tracker asks after every message and on a timer with its ROS clock; replay and
    `pcrc evaluate` ask with :data:`NEVER`, so only the data decide (watermark ticking).
    """

    def __init__(
        self,
        names: Iterable[str],
        step_ns: int,
        *,
        delay_ns: int = 0,
        keep_ns: int = 0,
        origin_ns: int = 0,
        max_catch_up: int = 100,
    ) -> None:
        self.grid = TickGrid(step_ns, delay_ns, max_catch_up, origin_ns)
        self.held: HeldSignals[V] = HeldSignals(names, keep_ns)
        #: the last tick computed (None before the first)
        self.last_ns: int | None = None

    def add(self, name: str, stamp_ns: int, value: V) -> bool:
        """Hold a sample; False when its stamp does not increase for its signal."""
        return self.held.add(name, stamp_ns, value)

    def due(self, now_ns: int) -> tuple[list[tuple[int, Mapping[str, tuple[int, V]]]], int]:
        """The ticks due at clock ``now_ns``, each with every signal's held (stamp, value),
        and how many ticks were skipped past the catch-up bound. A tick at which some signal
        has no sample yet is passed over."""
        held = self.held
        first: int | None = None
        watermark = 0
        for b in held._stamps.values():  # first_common_ns() and watermark_ns() in one pass
            if not b:
                return [], 0  # a signal without data: no tick yet
            if first is None:
                first, watermark = b[0], b[-1]
            else:
                if b[0] > first:
                    first = b[0]
                if b[-1] < watermark:
                    watermark = b[-1]
        if first is None:  # no signals at all: max() of nothing raises, as it always did
            first = max([b[0] for b in held._stamps.values()])
        ticks, skipped = self.grid.due(now_ns, self.last_ns, first, watermark)
        if not ticks:
            return [], skipped
        out = []
        for t in ticks:
            h = held.held(t)
            if h is not None:
                out.append((t, h))
        self.last_ns = ticks[-1]
        held.prune(ticks[-1])
        return out, skipped


def hold_rows(stamps_ns: Sequence[int], rows: Sequence[V], step_ns: int) -> Iterator[tuple[int, V]]:
    """``(t0 + k step, row held at the tick)`` from the first row's stamp ``t0`` to the last
    stamp, each tick holding the latest row stamped at or before it (one stream: a table)."""
    return hold_stream(zip(stamps_ns, rows, strict=True), step_ns)


def hold_stream(rows: Iterable[tuple[int, V]], step_ns: int) -> Iterator[tuple[int, V]]:
    """:func:`hold_rows` over a stream of ``(stamp_ns, row)`` with increasing stamps: the
    watermark ticks of one stream (the grid ``t0 + k step`` of :class:`TickGrid`, every tick
    up to the newest stamp holding the latest row at or before it), yielded one at a time, so
    memory stays bounded however long a gap between two rows is (a CSV whose ``t`` jumps by
    1e6 s is millions of ticks)."""
    if step_ns <= 0:
        raise ValueError(f"tick step must be > 0 ns, got {step_ns}")
    origin: int | None = None
    held: V | None = None
    k = 0
    last = 0
    for stamp, row in rows:
        if origin is None:
            origin = stamp
        elif stamp <= last:
            raise ValueError(f"stamps must increase: {stamp} after {last}")
        # ticks before this row's stamp hold the previous row; the tick at it, this one
        while origin + k * step_ns < stamp:
            yield origin + k * step_ns, held  # type: ignore[misc]
            k += 1
        held, last = row, stamp
    if origin is None:
        return
    while origin + k * step_ns <= last:
        yield origin + k * step_ns, held  # type: ignore[misc]
        k += 1

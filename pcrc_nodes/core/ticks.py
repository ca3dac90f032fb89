"""Tick-grid arithmetic and held-signal buffers for the live trackers.

A live tracker ticks on the grid ``k * t_step`` of the ROS clock. Tick ``T`` is computed once
every signal has delivered a sample stamped at or after ``T`` (each stream arrives in stamp
order, so nothing older can still come), or, for liveness when a stream stops, once the clock
has passed ``T + delay``. It uses each signal's latest sample stamped at or before ``T`` (not
merely the latest to arrive), so the result depends neither on delivery order nor on how the
processes are scheduled, and equals the offline evaluation of the same samples.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

__all__ = ["HeldSignals", "TickGrid"]


@dataclass(frozen=True, slots=True)
class TickGrid:
    """Ticks at integer multiples of ``step_ns``, each due ``delay_ns`` after its time."""

    step_ns: int
    delay_ns: int = 0
    max_catch_up: int = 100

    def __post_init__(self) -> None:
        if self.step_ns <= 0 or self.delay_ns < 0 or self.max_catch_up < 1:
            raise ValueError(f"bad tick grid {self}")

    def ceil(self, t_ns: int) -> int:
        """The first tick at or after ``t_ns``."""
        return -(-t_ns // self.step_ns) * self.step_ns

    def due(
        self, now_ns: int, last_ns: int | None, first_ns: int, watermark_ns: int | None = None
    ) -> tuple[list[int], int]:
        """Ticks due at clock ``now_ns`` after tick ``last_ns`` (None before the first), never
        before ``first_ns``: those at or before ``watermark_ns`` (every input has data up to
        there) or before ``now_ns - delay``. Returns (ticks, how many were skipped past
        ``max_catch_up``)."""
        newest = (now_ns - self.delay_ns) // self.step_ns * self.step_ns
        if watermark_ns is not None:
            newest = max(newest, watermark_ns // self.step_ns * self.step_ns)
        start = self.ceil(first_ns) if last_ns is None else last_ns + self.step_ns
        start = max(start, self.ceil(first_ns))
        if newest < start:
            return [], 0
        n = (newest - start) // self.step_ns + 1
        skipped = max(0, n - self.max_catch_up)
        start += skipped * self.step_ns
        return list(range(start, newest + 1, self.step_ns)), skipped


class HeldSignals:
    """Recent samples of each signal, answering "latest value stamped at or before T"."""

    def __init__(self, names: Iterable[str], keep_ns: int) -> None:
        self.names = frozenset(names)
        self.keep_ns = keep_ns
        self._s: dict[str, deque[tuple[int, float]]] = {n: deque() for n in self.names}

    def add(self, name: str, stamp_ns: int, value: float) -> bool:
        """Store a sample; False (not stored) when its stamp goes backwards or repeats."""
        buf = self._s[name]
        if buf and stamp_ns <= buf[-1][0]:
            return False
        buf.append((stamp_ns, value))
        return True

    def watermark_ns(self) -> int | None:
        """The newest time every signal has data up to (None until each has some)."""
        if any(not b for b in self._s.values()):
            return None
        return min(b[-1][0] for b in self._s.values())

    def first_common_ns(self) -> int | None:
        """The earliest time at which every signal has a sample (None until then)."""
        if any(not b for b in self._s.values()):
            return None
        return max(b[0][0] for b in self._s.values())

    def held(self, t_ns: int) -> Mapping[str, tuple[int, float]] | None:
        """Each signal's latest (stamp, value) at or before ``t_ns``; None if one has none."""
        out: dict[str, tuple[int, float]] = {}
        for name, buf in self._s.items():
            # stamps increase: bisect for the last one at or before t (buffers can be long
            # when one stream runs far ahead of another, e.g. in a replay)
            i = bisect.bisect_right(buf, (t_ns, math.inf)) - 1
            if i < 0:
                return None
            out[name] = buf[i]
        return out

    def prune(self, before_ns: int) -> None:
        """Drop samples no longer needed for ticks at or after ``before_ns``, keeping the
        latest one at or before it."""
        edge = before_ns - self.keep_ns
        for buf in self._s.values():
            while len(buf) > 1 and buf[1][0] <= edge:
                buf.popleft()

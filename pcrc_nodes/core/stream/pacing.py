"""Pacing a time-stamped stream against the wall clock (players and simulators)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

__all__ = ["Pacer"]


class Pacer:
    """Which samples of a stamp-sorted stream are due after some wall time, at ``rate`` x
    real time; sim time starts at the first stamp."""

    def __init__(self, stamps_ns: Sequence[int], rate: float, tail_ns: int = 0) -> None:
        if not stamps_ns:
            raise ValueError("nothing to play: the stream is empty")
        if any(b < a for a, b in itertools.pairwise(stamps_ns)):
            raise ValueError("stream stamps must not decrease")
        if not rate > 0:
            raise ValueError(f"rate must be > 0, got {rate}")
        self.stamps = stamps_ns
        self.rate = rate
        self.tail_ns = tail_ns
        self.end_ns = stamps_ns[-1] + tail_ns
        self.next = 0

    def sim_time(self, elapsed_wall_ns: int) -> int:
        """Sim time after ``elapsed_wall_ns`` of playing (capped at the end)."""
        return min(self.stamps[0] + round(elapsed_wall_ns * self.rate), self.end_ns)

    def due(self, elapsed_wall_ns: int) -> range:
        """Indices of the samples that became due since the last call."""
        sim = self.sim_time(elapsed_wall_ns)
        start = self.next
        while self.next < len(self.stamps) and self.stamps[self.next] <= sim:
            self.next += 1
        return range(start, self.next)

    def end_at(self, end_ns: int) -> None:
        """Stop the stream early: nothing stamped after ``end_ns`` is played, the tail ends
        there plus the tail (a closed-loop simulator whose run ended sooner than its longest)."""
        keep = sum(1 for s in self.stamps[self.next :] if s <= end_ns)
        self.stamps = self.stamps[: self.next + keep]
        self.end_ns = max(end_ns, self.stamps[0]) + self.tail_ns

    def finished(self, elapsed_wall_ns: int) -> bool:
        """True once every sample is out and the tail has passed."""
        return self.next >= len(self.stamps) and self.sim_time(elapsed_wall_ns) >= self.end_ns

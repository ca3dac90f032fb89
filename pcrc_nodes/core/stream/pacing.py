"""Pacing a time-stamped stream against the wall clock (players and simulators): which
samples are due (:class:`Pacer`), and the player's wake-ups with its ``/clock`` rules
(:class:`PlayLoop`), without ROS; the node only reads the wall clock, sends and sleeps."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from typing import Protocol

__all__ = ["MIN_WAKE_GAP_NS", "Output", "Pacer", "PlayLoop", "merge_streams"]

#: ns (wall) a player waits at least between two wake-ups: a dense or fast stream is sent in
#: batches no more often than this (the fixed 2 ms timer the players used to poll on)
MIN_WAKE_GAP_NS = 2_000_000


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

    def wall_at(self, sim_ns: int) -> int:
        """The first elapsed wall ns at which :meth:`sim_time` reaches ``sim_ns``."""
        e = max(0, math.ceil((sim_ns - self.stamps[0]) / self.rate))
        while self.sim_time(e) < sim_ns:  # float rounding either way, corrected exactly
            e += 1
        while e > 0 and self.sim_time(e - 1) >= sim_ns:
            e -= 1
        return e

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


class Output(Protocol):
    """Where a :class:`PlayLoop` sends, in the order it calls."""

    def send_clock(self, sim_ns: int) -> None:
        """Publish ``/clock`` = ``sim_ns``."""

    def emit(self, i: int, stamp_ns: int) -> None:
        """Publish sample ``i`` (stamped ``stamp_ns``)."""


class PlayLoop:
    """A player's loop once it plays (elapsed wall ns from its start): each :meth:`step`
    sends what is due, :meth:`next_wake` says when anything is due next, so the player
    sleeps until a sample or a ``/clock`` is due instead of polling.

    The ``/clock`` rules: sim time starts at the first stamp (``/clock`` = first stamp - 1
    before, see :meth:`waiting_clock`); one ``/clock`` per ``clock_period_ns`` (wall) on a
    grid from the start, sent after that wake's samples; before a batch whose newest stamp
    is more than one clock period (sim) past the last ``/clock`` (the process was
    descheduled), ``/clock`` first, or receivers would see the batch stamped ahead of their
    clock and reject it as future; at the end, the final ``/clock`` (the end of the tail),
    then nothing.

    With ``streams`` (the stream number of each sample), the player may name streams that
    nobody hears (:attr:`unheard`, e.g. topics without a subscription): it does not wake for
    their samples, which go out, still due and in stamp order, with the next wake it makes
    for anything else (at most a clock period later; nobody can tell).
    """

    def __init__(
        self,
        pacer: Pacer,
        clock_period_ns: int,
        min_gap_ns: int = MIN_WAKE_GAP_NS,
        streams: Sequence[int] | None = None,
    ) -> None:
        if clock_period_ns <= 0:
            raise ValueError(f"clock period must be > 0 ns, got {clock_period_ns}")
        if streams is not None and len(streams) != len(pacer.stamps):
            raise ValueError(f"{len(streams)} stream numbers for {len(pacer.stamps)} samples")
        #: streams whose samples need no wake of their own (set by the player at any time)
        self.unheard: set[int] = set()
        self._by_stream: dict[int, list[int]] = {}
        for i, k in enumerate(streams or ()):
            self._by_stream.setdefault(k, []).append(i)
        self._cursor = dict.fromkeys(self._by_stream, 0)
        self.pacer = pacer
        self.clock_period_ns = clock_period_ns
        self.min_gap_ns = min_gap_ns
        self.clock_ns = self.waiting_clock()  # the last /clock sent
        self.done = False
        self._next_clock = 0  # elapsed wall ns of the next periodic /clock
        self._last_wake: int | None = None

    def waiting_clock(self) -> int:
        """The ``/clock`` to repeat while waiting to start: just before the first sample."""
        return self.pacer.stamps[0] - 1

    def step(self, elapsed_ns: int, out: Output) -> bool:
        """Send everything due at ``elapsed_ns`` to ``out``; True once finished (the final
        ``/clock`` sent: later steps send nothing)."""
        if self.done:
            return True
        pacer = self.pacer
        self._last_wake = elapsed_ns
        due = pacer.due(elapsed_ns)
        if due and pacer.stamps[due[-1]] - self.clock_ns > self.clock_period_ns * pacer.rate:
            self._clock(pacer.sim_time(elapsed_ns), out)
            self._next_clock = self._grid_after(elapsed_ns)
        for i in due:
            out.emit(i, pacer.stamps[i])  # may shorten the stream (Pacer.end_at)
        if elapsed_ns >= self._next_clock:
            self._clock(pacer.sim_time(elapsed_ns), out)
            self._next_clock = self._grid_after(elapsed_ns)
        if pacer.finished(elapsed_ns):
            self.done = True
            end = pacer.sim_time(elapsed_ns)
            if end != self.clock_ns:
                self._clock(end, out)
        return self.done

    def next_wake(self) -> int:
        """Elapsed wall ns of the next :meth:`step` that has anything to send: the next
        sample (of a stream heard), the next periodic ``/clock`` or the end, whichever is
        first, but at least ``min_gap_ns`` after the last step."""
        pacer = self.pacer
        i = self._next_heard()
        first = pacer.wall_at(pacer.end_ns if i is None else pacer.stamps[i])
        first = min(first, self._next_clock)
        if self._last_wake is not None:
            first = max(first, self._last_wake + self.min_gap_ns)
        return first

    def _next_heard(self) -> int | None:
        """The next sample to wake for: the next one of a stream not :attr:`unheard`."""
        pacer = self.pacer
        n, nxt = len(pacer.stamps), pacer.next
        if not self.unheard or not self._by_stream:
            return nxt if nxt < n else None
        best: int | None = None
        for k, idx in self._by_stream.items():
            c = self._cursor[k]
            while c < len(idx) and idx[c] < nxt:
                c += 1
            self._cursor[k] = c
            if k not in self.unheard and c < len(idx) and idx[c] < n:
                best = idx[c] if best is None else min(best, idx[c])
        return best

    def _clock(self, sim_ns: int, out: Output) -> None:
        self.clock_ns = sim_ns
        out.send_clock(sim_ns)

    def _grid_after(self, elapsed_ns: int) -> int:
        return (elapsed_ns // self.clock_period_ns + 1) * self.clock_period_ns


def merge_streams(stamps: Iterable[Sequence[int]]) -> list[tuple[int, int, int]]:
    """One stamp-sorted event list from several streams: ``(stamp, stream, index)``, equal
    stamps in stream order (the order a simulator publishes its tracks in)."""
    events = [(int(s), k, j) for k, st in enumerate(stamps) for j, s in enumerate(st)]
    events.sort()
    return events

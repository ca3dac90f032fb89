"""Stamp sanity per input stream: positive, not too far ahead of the clock, increasing.

Before a ROS clock has started (``use_sim_time`` and no ``/clock`` yet, so ROS time reads 0),
"ahead of the clock" is judged against the system clock instead, so one message stamped years
ahead can never become a stream's newest stamp and lock out every genuine sample after it.
A stamp accepted before the clock started is checked again once it runs: if it is ahead of
the clock by more than the tolerance, the stream forgets it, and genuine data flow again.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["StampGuard", "future_limit"]


def future_limit(
    now_ns: int, tolerance_ns: int, system_ns: Callable[[], int] = time.time_ns
) -> int:
    """The newest acceptable stamp: ROS time plus tolerance, or the system clock's when ROS
    time has not started (reads 0 or less)."""
    return (now_ns if now_ns > 0 else system_ns()) + tolerance_ns


class StampGuard:
    """Per-stream stamp checks; :meth:`check` returns None (accepted) or a rejection reason."""

    def __init__(
        self,
        tolerance_ns: int,
        *,
        ordered: bool = True,
        system_ns: Callable[[], int] = time.time_ns,
    ) -> None:
        if tolerance_ns < 0:
            raise ValueError(f"future tolerance must be >= 0 ns, got {tolerance_ns}")
        self.tolerance_ns = tolerance_ns
        self.ordered = ordered
        self.system_ns = system_ns
        self.last: dict[str, int] = {}
        self._unclocked: set[str] = set()  # streams whose last stamp predates the clock
        self.forgotten = 0

    def check(self, stream: str, stamp_ns: int, now_ns: int) -> str | None:
        """Accept (None) or reject (the reason) ``stamp_ns`` on ``stream`` at ROS time
        ``now_ns``; an accepted stamp becomes the stream's newest."""
        if stamp_ns <= 0:
            return "zero_or_negative_stamp"
        clocked = now_ns > 0
        if clocked and self._unclocked:
            self.revalidate(now_ns)
        # future_limit() inlined: this runs for every message every node takes
        if stamp_ns > (now_ns if clocked else self.system_ns()) + self.tolerance_ns:
            return "future_stamp" if clocked else "future_stamp_system_clock"
        if not self.ordered:
            return None
        last = self.last.get(stream)
        if last is not None and stamp_ns <= last:
            return "stamp_not_increasing"
        self.last[stream] = stamp_ns
        if not clocked:
            self._unclocked.add(stream)
        elif self._unclocked:
            self._unclocked.discard(stream)
        return None

    def replayed(self, stream: str, stamps: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which of ``stamps``, one stream's messages in recorded order, :meth:`check` accepts
        when each is taken at its own stamp as ROS time (a replay: nothing lies ahead of the
        clock), all at once; the newest accepted one becomes the stream's newest."""
        s = np.asarray(stamps, dtype=np.int64)
        ok = s > 0
        if not self.ordered or not len(s):
            return ok
        floor = np.iinfo(np.int64).min
        last = self.last.get(stream, floor)
        newest = np.maximum.accumulate(np.where(ok, s, floor))  # rejected ones never raise it
        before = np.empty_like(newest)
        before[0] = last
        before[1:] = np.maximum(newest[:-1], last)
        ok &= s > before
        if ok.any():
            self.last[stream] = max(last, int(s[ok].max()))
        return ok

    def revalidate(self, now_ns: int) -> list[str]:
        """Forget newest stamps accepted before the clock started that lie ahead of it now;
        returns the streams that forgot one."""
        limit = now_ns + self.tolerance_ns
        out = [s for s in self._unclocked if self.last.get(s, 0) > limit]
        for s in out:
            del self.last[s]
        self.forgotten += len(out)
        self._unclocked.clear()
        return out

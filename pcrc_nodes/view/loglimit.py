"""A bound on log volume: per client and per reason, a few lines, then one summary a period.

The Foxglove server logs one record per malformed client message (and one per failed send to a
client that vanished), so a hostile or broken client could fill the log without bound. Here
each (client, reason) key may write :attr:`LogLimit.burst` lines, then one line per
:attr:`LogLimit.period_s` carrying how many like it were held back; all keys together write at
most :attr:`LogLimit.total` lines a period. Every record is counted by reason whether or not it
is written (:meth:`LogLimit.counts`, published on ``/diagnostics`` by the bridge). Time comes
with each record (its own timestamp), so the rule ticks deterministically in tests. Plain
Python, no ROS: thread-safe, since the server logs from its own threads.
"""

from __future__ import annotations

import re
import threading
from dataclasses import dataclass

__all__ = ["LogLimit", "ReasonCount", "client_and_reason"]

_CLIENT = re.compile(r"(\[[0-9A-Fa-f:.]+\]:\d+|\d{1,3}(?:\.\d{1,3}){3}:\d+)")
_NUMBER = re.compile(r"\d+")


def client_and_reason(text: str) -> tuple[str, str]:
    """The client a server log line is about (its address, or ``"-"``) and its reason: the line
    without the address, numbers as ``#``, at most 120 characters, so that the same fault with
    another channel id or byte offset counts as one reason."""
    m = _CLIENT.search(text)
    client = m[1] if m else "-"
    rest = text.replace(client, "<client>") if m else text
    return client, _NUMBER.sub("#", rest)[:120]


@dataclass
class _Key:
    written_in_period: int = 0
    period_start: float = -1e18
    held: int = 0  # held back since the last line written for this key
    last_text: str = ""


@dataclass(frozen=True)
class ReasonCount:
    """How often one reason was logged by the server, and how many of those lines were held."""

    reason: str
    seen: int
    held: int


class LogLimit:
    """Decides which server log lines are written (:meth:`offer`) and counts them all."""

    def __init__(
        self, burst: int = 3, period_s: float = 10.0, total: int = 20, max_keys: int = 1024
    ) -> None:
        self.burst = burst
        self.period_s = period_s
        self.total = total
        self.max_keys = max_keys
        self._keys: dict[tuple[str, str], _Key] = {}
        self._seen: dict[str, int] = {}
        self._held: dict[str, int] = {}
        self._total_start = -1e18
        self._total_written = 0
        self._lock = threading.Lock()

    def offer(self, text: str, now: float) -> str | None:
        """The line to write for server log ``text`` at time ``now`` (s), or None to hold it
        back; a line written after others were held says how many."""
        client, reason = client_and_reason(text)
        with self._lock:
            self._seen[reason] = self._seen.get(reason, 0) + 1
            if len(self._seen) > self.max_keys:  # a flood of distinct reasons: fold them
                self._fold()
            key = self._keys.get((client, reason))
            if key is None:
                if len(self._keys) >= self.max_keys:
                    self._keys.pop(next(iter(self._keys)))
                key = self._keys[(client, reason)] = _Key()
            if now - key.period_start >= self.period_s:
                key.period_start, key.written_in_period = now, 0
            if now - self._total_start >= self.period_s:
                self._total_start, self._total_written = now, 0
            allowed = key.written_in_period < (self.burst if key.held == 0 else 1)
            if not allowed or self._total_written >= self.total:
                key.held += 1
                key.last_text = text
                self._held[reason] = self._held.get(reason, 0) + 1
                return None
            key.written_in_period += 1
            if key.held:  # after a burst, one line a period: from now on, one
                key.written_in_period = self.burst
            self._total_written += 1
            held, key.held = key.held, 0
        if held:
            return f"{text} ({held} more like it held back in the last {self.period_s:g} s)"
        return text

    def leave(self, client: str) -> str | None:
        """Forget ``client`` (it left); a line saying what of its lines were held, if any."""
        with self._lock:
            gone = [(k, v) for k, v in self._keys.items() if k[0] == client]
            for k, _ in gone:
                del self._keys[k]
        held = sum(v.held for _, v in gone)
        if not held:
            return None
        return f"client {client}: {held} more server lines about it were held back"

    def counts(self) -> list[ReasonCount]:
        """Every reason seen so far, most frequent first."""
        with self._lock:
            items = [ReasonCount(r, n, self._held.get(r, 0)) for r, n in self._seen.items()]
        return sorted(items, key=lambda c: (-c.seen, c.reason))

    def _fold(self) -> None:
        """Merge the rarest reasons into one, keeping the counts bounded in size."""
        keep = sorted(self._seen, key=lambda r: -self._seen[r])[: self.max_keys // 2]
        other = "(other reasons)"
        seen = sum(n for r, n in self._seen.items() if r not in keep)
        held = sum(n for r, n in self._held.items() if r not in keep)
        self._seen = {r: self._seen[r] for r in keep}
        self._held = {r: self._held[r] for r in keep if r in self._held}
        self._seen[other] = self._seen.get(other, 0) + seen
        self._held[other] = self._held.get(other, 0) + held

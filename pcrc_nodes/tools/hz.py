"""``topic hz``: the receive rate of a topic, with min/max/std dev of the gaps (like
``ros2 topic hz``). The estimator is plain Python, fed with receive times in ns."""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import NamedTuple

from pcrc_nodes.tools.graph import RosSession, adapted_qos, spin_until, wait_for_topic
from pcrc_nodes.tools.types import get_message

__all__ = ["HzEstimator", "HzStats", "format_stats", "hz"]


class HzStats(NamedTuple):
    """Rate statistics over the current window (gaps in seconds)."""

    rate: float
    min_delta: float
    max_delta: float
    std_dev: float
    #: messages in the window (one more than the gaps)
    window: int


class HzEstimator:
    """Sliding-window rate estimate from message receive times."""

    def __init__(self, window: int = 10000) -> None:
        if window < 2:
            raise ValueError(f"window must be at least 2 messages, got {window}")
        self.window = window
        self._gaps: deque[int] = deque(maxlen=window - 1)
        self._last: int | None = None
        self.received = 0

    def add(self, t_ns: int) -> None:
        """Record a message received at ``t_ns`` (monotonic ns)."""
        if self._last is not None:
            self._gaps.append(t_ns - self._last)
        self._last = t_ns
        self.received += 1

    def stats(self) -> HzStats | None:
        """The statistics, or None before two messages."""
        if not self._gaps:
            return None
        gaps = [g / 1e9 for g in self._gaps]
        mean = sum(gaps) / len(gaps)
        std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
        rate = 1.0 / mean if mean > 0 else math.inf
        return HzStats(rate, min(gaps), max(gaps), std, len(gaps) + 1)


def format_stats(s: HzStats) -> str:
    """Two lines in ``ros2 topic hz``'s format."""
    return (
        f"average rate: {s.rate:.3f}\n"
        f"\tmin: {s.min_delta:.3f}s max: {s.max_delta:.3f}s std dev: {s.std_dev:.5f}s "
        f"window: {s.window}"
    )


def hz(
    session: RosSession,
    topic: str,
    write: Callable[[str], None],
    *,
    window: int = 10000,
    count: int | None = None,
    duration: float | None = None,
    timeout: float | None = 10.0,
    report_period: float = 1.0,
    reliability: str = "auto",
    durability: str = "volatile",
    stop: threading.Event | None = None,
) -> HzStats | None:
    """Measure ``topic`` until ``count`` messages, ``duration`` seconds or ``stop``, printing the
    statistics every ``report_period`` seconds and once at the end; return the final ones.

    Subscribes raw (no deserialisation), so any type works at any rate.
    """
    stop = stop if stop is not None else threading.Event()
    found = wait_for_topic(session, topic, timeout, stop=stop)
    node = session.node
    qos = adapted_qos(
        node.get_publishers_info_by_topic(found.name),
        reliability=reliability,
        durability=durability,
        depth=100,
    )
    est = HzEstimator(window)
    sub = node.create_subscription(
        get_message(found.type),
        found.name,
        lambda _raw: est.add(time.monotonic_ns()),
        qos,
        raw=True,
    )
    end = None if duration is None else time.monotonic() + duration
    reported = 0
    try:
        while not stop.is_set():
            done = count is not None and est.received >= count
            if done or (end is not None and time.monotonic() >= end):
                break
            period = report_period if end is None else min(report_period, end - time.monotonic())
            spin_until(
                session.executor,
                lambda: count is not None and est.received >= count,
                max(0.0, period),
                stop=stop,
            )
            stats = est.stats()
            if est.received != reported and stats is not None:
                write(format_stats(stats) + "\n")
            elif est.received == reported:
                write("no new messages\n")
            reported = est.received
    finally:
        node.destroy_subscription(sub)
    return est.stats()

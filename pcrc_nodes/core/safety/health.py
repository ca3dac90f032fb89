"""What a node counts about its inputs, without ROS: accepted and rejected samples by reason,
its state, and the latest rejection (what ``/diagnostics`` and ``pcrc up`` show)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

__all__ = ["LAST_REJECTED_KEY", "HealthCounts"]

#: Diagnostics key of the latest rejection (``what.reason: detail``), shown by ``pcrc up``.
LAST_REJECTED_KEY = "last_rejected"


class HealthCounts:
    """Accepted / rejected counters and state strings; the node's ``Health`` publishes them.

    ``on_reject(what, reason, detail)`` is called for every rejection (the node logs it).
    """

    def __init__(self, on_reject: Callable[[str, str, str], None] | None = None) -> None:
        self.accepted: Counter[str] = Counter()
        self.rejected: Counter[str] = Counter()
        self.state: dict[str, str] = {}
        #: numeric state (a tracker's phi, the confidence C), set on every tick and formatted
        #: only when published (:meth:`state_items`)
        self.gauges: dict[str, float] = {}
        #: ``what.reason: detail`` of the latest rejection ("" before the first)
        self.last_rejection = ""
        self.on_reject = on_reject

    def accept(self, what: str) -> None:
        """Count one valid input."""
        self.accepted[what] += 1

    def reject(self, what: str, reason: str, detail: str = "") -> None:
        """Count one rejected input, by reason."""
        key = f"{what}.{reason}"
        self.rejected[key] += 1
        self.last_rejection = f"{key}: {detail}" if detail else key
        if self.on_reject is not None:
            self.on_reject(what, reason, detail)

    def state_items(self) -> list[tuple[str, str]]:
        """The state strings and the gauges (``%.6f``), sorted by key, as published."""
        items = dict(self.state)
        for k, v in self.gauges.items():
            items[k] = f"{v:.6f}"
        return sorted(items.items())

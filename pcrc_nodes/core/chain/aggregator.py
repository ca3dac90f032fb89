"""The confidence aggregator without ROS: joins every tracker's level at the same tick and
applies the confidence model (4.5) once all components of the case study have reported."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

from pcrc_nodes.core.safety.health import HealthCounts

__all__ = ["AggregatorCore", "Confidence"]

#: Incomplete ticks kept while waiting for slower trackers.
PENDING = 50


class Confidence(NamedTuple):
    """One tick's confidence and the levels it came from (what ``pcrc/confidence`` carries)."""

    stamp_ns: int
    C: float
    phi: tuple[float, ...]  # in the order of the case study's components


class AggregatorCore:
    """Per-component levels in, complete ticks' confidence out, in stamp order."""

    def __init__(
        self,
        model: Callable[[Mapping[str, float]], float],
        components: Sequence[str],
        health: HealthCounts | None = None,
    ) -> None:
        self.model = model
        self.components = tuple(components)
        self.pending: OrderedDict[int, dict[str, float]] = OrderedDict()
        self.last_done: int | None = None
        self.health = health if health is not None else HealthCounts()

    def performance(
        self,
        stamp_ns: int,
        names: Sequence[str],
        values: Sequence[float],
    ) -> Confidence | None:
        """One tracker's level for tick ``stamp_ns``; the tick's confidence once complete."""
        health = self.health
        if len(names) != 1 or names[0] not in self.components:
            health.reject("performance", "unknown_component", ",".join(names))
            return None
        name, phi = names[0], values[0]
        if not 0.0 <= phi <= 1.0:
            health.reject("performance", "out_of_range", f"{phi}")
            return None
        if self.last_done is not None and stamp_ns <= self.last_done:
            health.reject("performance", "late_or_repeated", str(stamp_ns))
            return None
        slot = self.pending.setdefault(stamp_ns, {})
        if name in slot:
            health.reject("performance", "duplicate", name)
            return None
        slot[name] = phi
        health.accept(name)
        out = self._emit(stamp_ns, slot) if len(slot) == len(self.components) else None
        while len(self.pending) > PENDING:
            old, _ = self.pending.popitem(last=False)
            health.reject("tick", "incomplete", str(old))
        return out

    def _emit(self, t: int, phi: dict[str, float]) -> Confidence:
        # Older incomplete ticks can no longer complete in order: drop them.
        for old in [k for k in self.pending if k < t]:
            del self.pending[old]
            self.health.reject("tick", "incomplete", str(old))
        del self.pending[t]
        self.last_done = t
        C = self.model(phi)
        self.health.gauges["C"] = C
        return Confidence(t, C, tuple(phi[c] for c in self.components))

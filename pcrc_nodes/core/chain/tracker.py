"""The performance tracker without ROS: one task component's fluid place on the tick engine.

Feed it the signal samples of each ``pcrc/signals`` message (already decoded and checked for
far-future stamps by the node's ``subscribe``) and the ROS time; it returns the performance
samples to publish. Ticks follow :class:`pcrc_nodes.core.stream.ticks.TickEngine`: a tick is computed
as soon as every signal has data up to it, or ``tick_delay`` after it on the clock.

Before the ROS clock has started (ROS time reads 0) samples are held but no tick is computed:
nothing is published with a time no clock has vouched for. When the clock starts, held samples
stamped more than ``future_tolerance`` ahead of it are dropped (counted), so one message sent
before the clock cannot lock out the genuine samples that follow.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from pcrc_nodes.core.model.fluid import FluidPlace
from pcrc_nodes.core.safety.health import HealthCounts
from pcrc_nodes.core.stream.ticks import TickEngine

__all__ = ["Performance", "TrackerCore"]

_NS = 1_000_000_000
#: Samples held per signal while the ROS clock has not started (the newest are kept).
_HELD_BEFORE_CLOCK = 1000


class Performance(NamedTuple):
    """One tick's level of the component (what ``pcrc/performance`` carries)."""

    stamp_ns: int
    phi: float
    flow: float
    enabled: bool


class TrackerCore:
    """Steps one FluidPlace at every tick with the signals held at the tick."""

    def __init__(
        self,
        place: FluidPlace,
        component: str,
        step_ns: int,
        *,
        tick_delay_ns: int,
        stale_after_ns: int,
        future_tolerance_ns: int,
        health: HealthCounts | None = None,
    ) -> None:
        self.place = place
        self.component = component
        self.stale_after_ns = stale_after_ns
        self.future_tolerance_ns = future_tolerance_ns
        self.engine: TickEngine[float] = TickEngine(
            place.signals, step_ns, delay_ns=tick_delay_ns, keep_ns=stale_after_ns
        )
        self.health = health if health is not None else HealthCounts()
        self.health.state["component"] = component
        self._clocked = False
        self._waiting = "waiting for " + ", ".join(sorted(place.signals))

    @property
    def last_tick_ns(self) -> int | None:
        """The last tick computed (None before the first)."""
        return self.engine.last_ns

    def signals(
        self, stamp_ns: int, names: Sequence[str], values: Sequence[float], now_ns: int
    ) -> list[Performance]:
        """One signals message at ROS time ``now_ns``: hold the signals this component reads
        (a stamp that does not increase per signal is rejected), then the ticks now due."""
        if now_ns > 0 and not self._clocked:
            self._clock_started(now_ns)
        held = self.engine.held
        wanted = held.names
        health = self.health
        add = held.add
        accept = health.accept
        for name, value in zip(names, values, strict=True):
            if name not in wanted:
                continue
            if add(name, stamp_ns, value):
                accept(name)
            else:
                health.reject(name, "stamp_not_increasing", str(stamp_ns))
        return self.clock(now_ns)  # ticks complete as soon as every input has data up to them

    def _clock_started(self, now_ns: int) -> None:
        self._clocked = True
        dropped = self.engine.held.drop_after(now_ns + self.future_tolerance_ns)
        if dropped:
            self.health.reject("signals", "future_stamp", f"{dropped} held before the clock")

    def clock(self, now_ns: int) -> list[Performance]:
        """The ticks due at ROS time ``now_ns`` (the node's timer calls this)."""
        health = self.health
        if now_ns <= 0:
            health.state["state"] = "waiting for the ROS clock (/clock)"
            self.engine.held.trim(_HELD_BEFORE_CLOCK)
            return []
        if not self._clocked:
            self._clock_started(now_ns)
        ticks, skipped = self.engine.due(now_ns)
        if not ticks and self.engine.held.first_common_ns() is None:
            health.state["state"] = self._waiting
            return []
        if skipped:
            health.reject("clock", "ticks_skipped", str(skipped))
        out: list[Performance] = []
        place = self.place
        state = ""
        stale_after = self.stale_after_ns
        for t_ns, held in ticks:
            values: dict[str, float] = {}
            stale: list[str] | None = None
            for n, (s, v) in held.items():  # one pass: the values, and which are stale
                if t_ns - s > stale_after:
                    stale = [n] if stale is None else [*stale, n]
                values[n] = v
            if stale:
                names = ", ".join(sorted(stale))
                health.reject("tick", "stale_input", names)
                state = "stale: " + names
                continue
            phi = place.step(t_ns / _NS, values)
            out.append(Performance(t_ns, phi, place.last_flow, place.last_enabled))
            state = "tracking"
        if state:
            health.state["state"] = state
        if out:
            health.gauges["phi"] = out[-1].phi
        return out

"""The whole model for one case study, stepped tick by tick: signals -> phi -> C -> Omega.

The live nodes split this chain across processes (trackers, aggregator, arbiter); the offline
evaluator runs it in one loop. Both use the same classes, so they agree sample for sample.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.control import Authority, ControlState, ControlValue
from pcrc_nodes.core.stream.ticks import hold_rows

__all__ = [
    "Pipeline",
    "RoleChange",
    "Summariser",
    "Summary",
    "TickResult",
    "hold_on_grid",
    "summarise",
]

_NS = 1_000_000_000


@dataclass(frozen=True, slots=True)
class TickResult:
    """The model's state after one tick."""

    t: float
    phi: Mapping[str, float]
    state: ControlState

    @property
    def authority(self) -> Authority:
        """Who holds control after this tick."""
        return self.state.authority


class Pipeline:
    """Fluid places, confidence and control value of one case study."""

    def __init__(self, case: CaseStudy) -> None:
        self.case = case
        self.places = {name: case.fluid_place(name) for name in case.components}
        self.confidence = case.confidence_model()
        self.control = ControlValue(case.role_change.params())
        self.signals = frozenset().union(*(p.signals for p in self.places.values()))

    def reset(self) -> None:
        """Back to the initial state."""
        for p in self.places.values():
            p.reset()
        self.control.reset()

    def step(self, t: float, signals: Mapping[str, float]) -> TickResult:
        """One tick at time ``t`` with every signal held at ``t``."""
        phi = {name: p.step(t, signals) for name, p in self.places.items()}
        C = self.confidence(phi)
        return TickResult(t=t, phi=phi, state=self.control.update(t, C))


def hold_on_grid(
    times: Sequence[float],
    rows: Sequence[Mapping[str, float]],
    t_step: float,
) -> Iterator[tuple[float, Mapping[str, float]]]:
    """Yield ``(t0 + k t_step, held values)`` from the first sample to the last, each value
    held at its latest sample at or before the tick. ``times`` must increase. The grid is the
    tick engine's (:func:`pcrc_nodes.core.stream.ticks.hold_rows`), in integer nanoseconds."""
    stamps = [round(t * _NS) for t in times]
    for t_ns, row in hold_rows(stamps, rows, round(t_step * _NS)):
        yield t_ns / _NS, row


@dataclass(frozen=True, slots=True)
class RoleChange:
    """A change of authority at time ``t``."""

    t: float
    to: Authority


@dataclass(frozen=True, slots=True)
class Summary:
    """What an integrator wants to know about a run."""

    duration: float
    min_confidence: float
    min_confidence_t: float
    initial_authority: Authority
    changes: tuple[RoleChange, ...]
    robot_time: float
    min_phi: Mapping[str, float]

    def lines(self) -> list[str]:
        """A short human-readable summary."""
        out = [
            f"duration            {self.duration:.1f} s",
            f"minimum confidence  {self.min_confidence:.4f} at t = {self.min_confidence_t:.1f} s",
            f"initial authority   {self.initial_authority.value}",
            f"role changes        {len(self.changes)}",
        ]
        out += [f"  t = {c.t:8.1f} s  -> {c.to.value}" for c in self.changes]
        share = 100.0 * self.robot_time / self.duration if self.duration > 0 else 0.0
        out.append(f"robot in control    {self.robot_time:.1f} s ({share:.1f} %)")
        return out


class Summariser:
    """Builds the :class:`Summary` one tick at a time (an evaluation streams its results)."""

    def __init__(self) -> None:
        self.count = 0
        self._first: TickResult | None = None
        self._prev: TickResult | None = None
        self._low: TickResult | None = None
        self._changes: list[RoleChange] = []
        self._robot = 0.0
        self._min_phi: dict[str, float] = {}

    def add(self, r: TickResult) -> None:
        """Take one tick's result."""
        prev = self._prev
        if prev is None:
            self._first = r
        else:
            if prev.authority is Authority.ROBOT:
                self._robot += r.t - prev.t
            if r.authority is not prev.authority:
                self._changes.append(RoleChange(r.t, r.authority))
        if self._low is None or r.state.C < self._low.state.C:
            self._low = r
        for n, v in r.phi.items():
            if n not in self._min_phi or v < self._min_phi[n]:
                self._min_phi[n] = v
        self._prev = r
        self.count += 1

    def observe(self, results: Iterable[TickResult]) -> Iterator[TickResult]:
        """Pass ``results`` through, taking each one."""
        for r in results:
            self.add(r)
            yield r

    def summary(self) -> Summary:
        """The summary of every result taken (at least one)."""
        if self._first is None or self._prev is None or self._low is None:
            raise ValueError("no ticks to summarise")
        return Summary(
            duration=self._prev.t - self._first.t,
            min_confidence=self._low.state.C,
            min_confidence_t=self._low.t,
            initial_authority=self._first.authority,
            changes=tuple(self._changes),
            robot_time=self._robot,
            min_phi=dict(self._min_phi),
        )


def summarise(results: Iterable[TickResult]) -> Summary:
    """Summarise a sequence of tick results (at least one)."""
    s = Summariser()
    for r in results:
        s.add(r)
    return s.summary()

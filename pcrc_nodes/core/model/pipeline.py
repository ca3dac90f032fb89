"""The whole model for one case study, stepped tick by tick: signals -> phi -> C -> Omega.

The live nodes split this chain across processes (trackers, aggregator, arbiter); the offline
evaluator runs it in one loop. Both use the same classes, so they agree sample for sample.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.control import Authority, ControlState, ControlValue
from pcrc_nodes.core.ticks import hold_rows

__all__ = ["Pipeline", "RoleChange", "Summary", "TickResult", "hold_on_grid", "summarise"]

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
    tick engine's (:func:`pcrc_nodes.core.ticks.hold_rows`), in integer nanoseconds."""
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


def summarise(results: Iterable[TickResult]) -> Summary:
    """Summarise a sequence of tick results (at least one)."""
    res = list(results)
    if not res:
        raise ValueError("no ticks to summarise")
    changes: list[RoleChange] = []
    robot = 0.0
    for prev, cur in itertools.pairwise(res):
        if prev.authority is Authority.ROBOT:
            robot += cur.t - prev.t
        if cur.authority is not prev.authority:
            changes.append(RoleChange(cur.t, cur.authority))
    low = min(res, key=lambda r: r.state.C)
    min_phi = {n: min(r.phi[n] for r in res) for n in res[0].phi}
    return Summary(
        duration=res[-1].t - res[0].t,
        min_confidence=low.state.C,
        min_confidence_t=low.t,
        initial_authority=res[0].authority,
        changes=tuple(changes),
        robot_time=robot,
        min_phi=min_phi,
    )

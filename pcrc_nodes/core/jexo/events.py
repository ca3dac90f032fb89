"""The ground truth of a simulated Jexo session: what caused a large grip increase and when.

**These timings and increases are injected, not measured.** The simulated human is given them
(:data:`pcrc_nodes.core.jexo.params.PRESETS`), and every :class:`TrueEvent` records the onsets
and increase it was given, so a detector's output can be scored against them ("injected ->
recovered"), never presented as a finding about people.
"""

from __future__ import annotations

from enum import StrEnum
from typing import NamedTuple

__all__ = ["EventKind", "TrueEvent"]


class EventKind(StrEnum):
    """What caused a large grip increase."""

    UNEXPECTED = "unexpected"  # robot misbehaved: grip leads the handlebar force
    HUMAN = "human_initiated"  # the human changed the task: handlebar force leads the grip


class TrueEvent(NamedTuple):
    """A ground-truth event: when it started (disturbance or push), its kind, its size, and the
    onsets the simulator injected (NaN when not known)."""

    t: float
    kind: EventKind
    increase_pct: float  # injected peak grip increase over the light base grip, %
    t_grip: float = float("nan")  # injected grip onset (s)
    t_force: float = float("nan")  # injected onset of the human's push on the handlebar (s)

    @property
    def lead_s(self) -> float:
        """The injected lead of the grip over F_H: t_force - t_grip (> 0: grip first)."""
        return self.t_force - self.t_grip

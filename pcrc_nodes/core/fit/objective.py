"""Agreement of the model's authority with the labels (docs/guides/fit.md gives the equation).

Per session s with ticks k = 1..N_s, labelled robot indicator y_k and the model's r_k:

    A_s = 1/N_s sum_k [r_k = y_k]                               tick agreement
    E_s = 2 m_s / (|L_s| + |M_s|)   (1 when both are empty)     event agreement

L_s are the labelled role changes, M_s the model's, m_s the pairs matched one to one, same
direction, within the tolerance; an unmatched model change (spurious) grows |M_s| and so
lowers E_s, as does a missed one. The objective is the mean over sessions of
``(1 - lam) A_s + lam E_s`` (lam = the event weight, 0.5 by default), in [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Agreement", "agreement", "match_events", "model_events", "pooled"]


@dataclass(frozen=True, slots=True)
class Agreement:
    """One session's agreement with its labels."""

    ticks: float
    events: float
    matched: int
    labelled: int
    changes: int
    score: float

    @property
    def spurious(self) -> int:
        """Model changes matched to no label."""
        return self.changes - self.matched


def model_events(t: NDArray[np.float64], robot: NDArray[np.bool_]) -> list[tuple[float, bool]]:
    """The model's role changes as ``(t, to_robot)``."""
    idx = np.flatnonzero(robot[1:] != robot[:-1]) + 1
    return [(float(t[i]), bool(robot[i])) for i in idx]


def match_events(
    labelled: Sequence[tuple[float, bool]],
    found: Sequence[tuple[float, bool]],
    tolerance: float,
) -> int:
    """Pairs matched one to one, each the closest unmatched model change of the same direction
    within ``tolerance``, labels taken in time order."""
    used = [False] * len(found)
    m = 0
    for t, to in labelled:
        best, best_d = -1, tolerance
        for j, (u, uto) in enumerate(found):
            d = abs(u - t)
            if not used[j] and uto == to and d <= best_d:
                best, best_d = j, d
        if best >= 0:
            used[best] = True
            m += 1
    return m


def agreement(
    t: NDArray[np.float64],
    robot: NDArray[np.bool_],
    labelled_robot: NDArray[np.bool_],
    labelled_events: Sequence[tuple[float, bool]],
    tolerance: float,
    event_weight: float = 0.5,
) -> Agreement:
    """The session's tick and event agreement and their weighted score."""
    if not 0.0 <= event_weight <= 1.0:
        raise ValueError(f"event weight {event_weight} is outside [0, 1]")
    ticks = float(np.mean(robot == labelled_robot)) if len(t) else 1.0
    found = model_events(t, robot)
    m = match_events(labelled_events, found, tolerance)
    total = len(labelled_events) + len(found)
    events = 1.0 if total == 0 else 2.0 * m / total
    score = (1.0 - event_weight) * ticks + event_weight * events
    return Agreement(ticks, events, m, len(labelled_events), len(found), score)


def pooled(items: Sequence[Agreement]) -> float:
    """The objective: the mean score over sessions."""
    return float(np.mean([a.score for a in items])) if items else 0.0

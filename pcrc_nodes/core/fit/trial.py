"""One trial over a set of sessions: the model chain on each session's cached signals, and what
a fit or a sweep wants to know about it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pcrc_nodes.core.fit.chain import ChainResult, Model, Signals, run_chain
from pcrc_nodes.core.fit.labels import Timeline
from pcrc_nodes.core.fit.objective import Agreement, agreement
from pcrc_nodes.core.model.casestudy import CaseStudy

__all__ = ["Outcome", "evaluate_one", "outcome_of", "scores"]


@dataclass(frozen=True, slots=True)
class Outcome:
    """One session under one candidate."""

    duration: float
    robot_time: float
    changes: int
    min_confidence: float
    agreement: Agreement | None


def outcome_of(r: ChainResult, label: Timeline | None, event_weight: float) -> Outcome:
    """The outcome of a chain result, scored against ``label`` when there is one."""
    t = r.t
    robot_time = float(np.sum((t[1:] - t[:-1])[r.robot[:-1]])) if len(t) > 1 else 0.0
    changes = int(np.count_nonzero(r.robot[1:] != r.robot[:-1]))
    agree = None
    if label is not None:
        # an interval that runs past the last tick ends with the session, not by a change
        events = [e for e in label.label.events() if e[0] <= t[-1]]
        agree = agreement(t, r.robot, label.robot_at(t), events, label.tolerance, event_weight)
    return Outcome(
        duration=float(t[-1] - t[0]) if len(t) else 0.0,
        robot_time=robot_time,
        changes=changes,
        min_confidence=float(r.C.min()) if len(t) else 1.0,
        agreement=agree,
    )


def evaluate_one(
    case: CaseStudy | Model, signals: Signals, label: Timeline | None, event_weight: float = 0.5
) -> Outcome:
    """The candidate ``case`` over one session."""
    return outcome_of(run_chain(case, signals), label, event_weight)


def scores(outcomes: Sequence[Outcome]) -> float:
    """Mean agreement score of labelled outcomes."""
    vals = [o.agreement.score for o in outcomes if o.agreement is not None]
    return float(np.mean(vals)) if vals else 0.0

"""Labels: what an expert says should have happened in each recorded session.

A YAML file (documented in docs/guides/fit.md)::

    tolerance: 1.0                 # s, default for matching role changes
    sessions:
      - session: s01.csv           # a signal CSV or a bag, relative to this file
        subject: op03              # operator / subject (cross-validation folds by it)
        robot: [[12.0, 30.5], [60.0, 70.0]]   # intervals (s) in which the robot should hold control
      - session: bags/s02
        subject: op04
        initial: HUMAN
        changes: [{t: 16.9, to: ROBOT}, {t: 46.1, to: HUMAN}]
        tolerance: 0.5

Each session gives either ``robot`` intervals or ``changes`` (exactly one). Both become one
labelled authority timeline (robot or not at every tick) and one list of labelled role changes.
Times are the session's own (its tick times, s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from pcrc_nodes.core.config.base import Finite, Positive, StrictModel, load
from pcrc_nodes.errors import ConfigError

__all__ = ["Change", "LabelFile", "SessionLabel", "Timeline", "load_labels"]


class Change(StrictModel):
    """A role change that should happen at ``t`` (s), to ``to``."""

    t: Finite
    to: Literal["HUMAN", "ROBOT"]


class SessionLabel(StrictModel):
    """The labels of one session."""

    session: Annotated[str, Field(min_length=1)]
    subject: Annotated[str, Field(min_length=1)]
    robot: list[Annotated[list[Finite], Field(min_length=2, max_length=2)]] | None = None
    initial: Literal["HUMAN", "ROBOT"] = "HUMAN"
    changes: list[Change] | None = None
    tolerance: Positive | None = None

    @model_validator(mode="after")
    def _one_form(self) -> SessionLabel:
        if (self.robot is None) == (self.changes is None):
            raise ValueError("give exactly one of 'robot' (intervals) and 'changes'")
        if self.robot is not None:
            last = -np.inf
            for i, (a, b) in enumerate(self.robot):
                if not a < b:
                    raise ValueError(f"robot[{i}]: [{a:g}, {b:g}] must have start < end")
                if a < last:
                    raise ValueError(
                        f"robot[{i}]: starts at {a:g}, before the previous interval ends"
                    )
                last = b
        if self.changes is not None:
            prev = self.initial
            for i, c in enumerate(self.changes):
                if i and not c.t > self.changes[i - 1].t:
                    raise ValueError(f"changes[{i}]: t = {c.t:g} does not follow the previous one")
                if c.to == prev:
                    raise ValueError(f"changes[{i}]: already {prev} (a change must switch)")
                prev = c.to
        return self

    def events(self) -> list[tuple[float, bool]]:
        """The labelled role changes as ``(t, to_robot)``."""
        if self.changes is not None:
            return [(c.t, c.to == "ROBOT") for c in self.changes]
        assert self.robot is not None
        out: list[tuple[float, bool]] = []
        for a, b in self.robot:
            out += [(a, True), (b, False)]
        return out

    def span(self) -> tuple[float, float]:
        """The earliest and latest time the labels name."""
        ts = [t for t, _ in self.events()]
        return (min(ts), max(ts)) if ts else (np.inf, -np.inf)


class LabelFile(StrictModel):
    """A labels file: a default tolerance and the sessions."""

    tolerance: Positive = 1.0
    sessions: Annotated[list[SessionLabel], Field(min_length=1)]

    @model_validator(mode="after")
    def _unique(self) -> LabelFile:
        seen: set[str] = set()
        for i, s in enumerate(self.sessions):
            if s.session in seen:
                raise ValueError(f"sessions[{i}].session: {s.session!r} is labelled twice")
            seen.add(s.session)
        return self


@dataclass(frozen=True, slots=True)
class Timeline:
    """One session's labels resolved: where it is, the subject, the labelled robot indicator
    at a session's ticks, the labelled changes and the matching tolerance."""

    path: Path
    subject: str
    label: SessionLabel
    tolerance: float

    def robot_at(self, t: NDArray[np.float64]) -> NDArray[np.bool_]:
        """True at the ticks ``t`` where the robot should hold control (a change at ``t_c``
        holds from ``t_c`` on; an interval [a, b) holds from a up to b)."""
        lab = self.label
        if lab.robot is not None:
            out = np.zeros(len(t), dtype=bool)
            for a, b in lab.robot:
                out |= (t >= a) & (t < b)
            return out
        out = np.full(len(t), lab.initial == "ROBOT")
        for c in lab.changes or []:
            out[t >= c.t] = c.to == "ROBOT"
        return out

    def check_span(self, t0: float, t1: float, source: str, index: int, slack: float = 0.0) -> None:
        """ConfigError when a label lies outside the session's ticks ``t0 .. t1`` (an interval
        may end up to ``slack``, one tick, after the last tick: its end is exclusive)."""
        lo, hi = self.label.span()
        if lo < t0 or hi > t1 + slack:
            bad = lo if lo < t0 else hi
            raise ConfigError(
                f"{source}: sessions[{index}]: label at t = {bad:g} s is outside the session"
                f" {self.label.session} ({t0:g} .. {t1:g} s)"
            )


def load_labels(path: Path) -> tuple[LabelFile, list[Timeline]]:
    """Read and validate a labels file; sessions resolved relative to it."""
    lf = load(path, LabelFile, what="labels")
    out = []
    for s in lf.sessions:
        p = Path(s.session)
        p = p if p.is_absolute() else path.parent / p
        out.append(Timeline(p, s.subject, s, s.tolerance or lf.tolerance))
    return lf, out


def by_session(timelines: Sequence[Timeline]) -> dict[Path, Timeline]:
    """Timelines keyed by their resolved session path."""
    return {t.path.resolve(): t for t in timelines}

"""The inputs of `pcrc fit` and `pcrc sweep` resolved and checked: sessions matched to their
labels, each label inside its session, signals from the cache."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pcrc_nodes.core.fit.chain import Signals
from pcrc_nodes.core.fit.labels import Timeline, load_labels
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.errors import ConfigError, InputError
from pcrc_nodes.fit.sessions import cached_signals, find_sessions, is_bag

__all__ = ["Study", "input_files", "load_study"]


@dataclass(frozen=True, slots=True)
class Study:
    """Sessions in order, their signals and (with labels) their timelines."""

    paths: list[Path]
    signals: list[Signals]
    labels: list[Timeline] | None


def load_study(
    case: CaseStudy,
    sessions: Sequence[Path],
    labels_file: Path | None,
    cache_dir: Path | None,
) -> Study:
    """Resolve ``--sessions`` (and ``--labels``), extract or read every session's signals."""
    paths = find_sessions(sessions)
    timelines: list[Timeline] | None = None
    if labels_file is not None:
        _, tl = load_labels(labels_file)
        for i, t in enumerate(tl):
            if not t.path.exists():
                raise ConfigError(
                    f"{labels_file}: sessions[{i}].session: {t.label.session} not found"
                    f" (looked for {t.path})"
                )
        by_path = {t.path.resolve(): (i, t) for i, t in enumerate(tl)}
        timelines = []
        for p in paths:
            hit = by_path.get(p.resolve())
            if hit is None:
                raise InputError(f"--sessions: {p} has no labels in {labels_file}")
            timelines.append(hit[1])
    signals = [cached_signals(p, case, cache_dir) for p in paths]
    if timelines is not None and labels_file is not None:
        by_path = {t.path.resolve(): (i, t) for i, t in enumerate(load_labels(labels_file)[1])}
        for p, s, t in zip(paths, signals, timelines, strict=True):
            index = by_path[p.resolve()][0]
            t.check_span(
                float(s.times[0]),
                float(s.times[-1]),
                str(labels_file),
                index,
                slack=case.role_change.t_step,
            )
    return Study(paths, signals, timelines)


def input_files(paths: Sequence[Path]) -> list[Path]:
    """Every file of the given sessions and files (bag directories with their contents)."""
    out: list[Path] = []
    for p in paths:
        out.append(p)
        if p.is_dir() and is_bag(p):
            out += [q for q in p.iterdir() if q.is_file()]
    return out

"""The search behind `pcrc fit`: Optuna TPE over the space, each trial scored by the engine over
the training sessions, cross-validated by subject."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pcrc_nodes.core.fit.labels import Timeline
from pcrc_nodes.core.fit.space import SearchSpace, apply
from pcrc_nodes.core.fit.trial import Outcome, scores
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.fit.engine import Engine

__all__ = ["Fold", "SearchResult", "folds_by_subject", "search"]

Progress = Callable[[int, int, float | None], None]


@dataclass(frozen=True, slots=True)
class Fold:
    """Held-out subjects and the session indices on each side."""

    name: str
    held_out: tuple[str, ...]
    train: tuple[int, ...]
    test: tuple[int, ...]


def folds_by_subject(labels: Sequence[Timeline], k: int) -> list[Fold]:
    """Folds of whole subjects: leave-one-subject-out when ``k`` is 0 or at least the number of
    subjects, else ``k`` folds (subjects dealt round-robin in sorted order). No folds with one
    subject."""
    subjects = sorted({t.subject for t in labels})
    if len(subjects) < 2:
        return []
    n = len(subjects) if k <= 0 or k >= len(subjects) else k
    groups = [subjects[i::n] for i in range(n)]
    out = []
    for i, g in enumerate(groups):
        test = tuple(j for j, t in enumerate(labels) if t.subject in g)
        train = tuple(j for j in range(len(labels)) if j not in test)
        out.append(Fold(f"fold{i + 1}", tuple(g), train, test))
    return out


@dataclass
class SearchResult:
    """The best candidate of one study."""

    best_value: float
    best_params: dict[str, float]
    best_trial: int
    trials: int
    pruned: int
    study: Any = field(repr=False, default=None)


def search(
    engine: Engine,
    case: CaseStudy,
    space: SearchSpace,
    indices: Sequence[int],
    *,
    trials: int,
    seed: int,
    storage: str,
    study_name: str,
    progress: Progress | None = None,
    baseline: Mapping[str, float] | None = None,
) -> SearchResult:
    """Maximise the mean agreement over ``indices`` with TPE (seeded), stored in ``storage``
    under ``study_name`` (a second call resumes: trials already complete count). A candidate
    the schema rejects (a constraint broken inside the range) is pruned. ``baseline`` (the
    original values, when inside the space) is the first trial."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=min(10, max(2, trials // 4)))
    study = optuna.create_study(
        study_name=study_name,
        storage=open_storage(storage),
        direction="maximize",
        sampler=sampler,
        load_if_exists=True,
    )
    done = [t for t in study.trials if t.state.is_finished()]
    if not done and baseline is not None:
        study.enqueue_trial(dict(baseline))

    def objective(trial: optuna.Trial) -> float:
        values = {
            name: trial.suggest_float(name, p.low, p.high, log=p.log)
            for name, p in space.parameters.items()
        }
        try:
            cand = apply(case, values)
        except ConfigError as e:
            trial.set_user_attr("rejected", str(e).splitlines()[0])
            raise optuna.TrialPruned() from None
        outcomes: list[Outcome] = engine.run(cand, indices)
        return scores(outcomes)

    remaining = max(0, trials - len(done))
    for i in range(remaining):
        study.optimize(objective, n_trials=1, catch=())
        if progress is not None:
            progress(len(done) + i + 1, trials, _best(study))
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not complete:
        raise ConfigError(f"study {study_name}: every trial was rejected by the schema")
    best = study.best_trial
    return SearchResult(
        best_value=float(best.value or 0.0),
        best_params={k: float(v) for k, v in best.params.items()},
        best_trial=best.number,
        trials=len(study.trials),
        pruned=sum(t.state == optuna.trial.TrialState.PRUNED for t in study.trials),
        study=study,
    )


def _best(study: Any) -> float | None:
    try:
        return float(study.best_value)
    except ValueError:
        return None


def baseline_values(case: CaseStudy, space: SearchSpace) -> dict[str, float] | None:
    """The case study's own values of the space's parameters, when every one is set and in
    range (the first trial then scores the original)."""
    from pcrc_nodes.core.fit.space import parse_path

    data: Any = case.model_dump(mode="json", exclude_none=True)
    out: dict[str, float] = {}
    for path, p in space.parameters.items():
        node = data
        for k in parse_path(path):
            try:
                node = node[k]
            except (KeyError, IndexError, TypeError):
                return None
        if not isinstance(node, (int, float)) or not p.low <= node <= p.high:
            return None
        out[path] = float(node)
    return out


def eta_text(start: float, done: int, total: int) -> str:
    """Remaining time at the mean pace so far."""
    if done == 0:
        return "?"
    left = (time.monotonic() - start) / done * (total - done)
    return f"{left:.0f} s" if math.isfinite(left) else "?"


def open_storage(url: str) -> Any:
    """Optuna's SQLite storage at ``url`` in WAL mode with ``synchronous=NORMAL``: a commit per
    trial without an fsync each (which made a fit wait on the disk four fifths of its time);
    a crash loses at most the last trials, and a rerun resumes from what was stored."""
    import optuna
    from sqlalchemy import event

    def pragmas(conn: Any, _record: Any) -> None:
        cur = conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    storage = optuna.storages.RDBStorage(url)
    event.listen(storage.engine, "connect", pragmas)
    storage.engine.dispose()  # connections opened before the listener get the pragmas too
    return storage


def storage_url(path: Path) -> str:
    """Optuna's SQLite URL of ``path``."""
    return f"sqlite:///{path.resolve()}"

"""`pcrc fit CASE_STUDY --sessions ... --labels FILE --space SPACE.yaml -o FITTED.yaml` and
`pcrc fit-study OUT` (a generated C4 study to try it on)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from pcrc_nodes.cli.evaluate import refuse_overwriting
from pcrc_nodes.core.fit.chain import run_chain
from pcrc_nodes.core.fit.space import SearchSpace, apply, load_space
from pcrc_nodes.core.fit.trial import Outcome, outcome_of, scores
from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.errors import InputError

if TYPE_CHECKING:
    from pcrc_nodes.fit.engine import Work
    from pcrc_nodes.fit.fitting import SearchResult

__all__ = ["engine_options", "fit", "fit_study"]


def engine_options(f: click.decorators.FC) -> click.decorators.FC:
    """--engine, --workers, --address."""
    f = click.option(
        "--address",
        default=None,
        help="HOST:PORT of an existing Ray cluster's head (with --engine ray); default: start"
        " a local Ray with --workers CPUs (2 unless given).",
    )(f)
    f = click.option(
        "--workers",
        type=click.IntRange(min=1),
        default=None,
        help="Worker processes (default: every core).",
    )(f)
    f = click.option(
        "--engine",
        type=click.Choice(["local", "ray"]),
        default="local",
        show_default=True,
        help="Where session evaluations run.",
    )(f)
    return f  # noqa: RET504 - one option per statement


@click.command()
@click.argument("case_study", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--sessions",
    "sessions",
    multiple=True,
    required=True,
    type=click.Path(path_type=Path),
    help="A directory of sessions (bags, .csv), a list file (.txt) or a session; repeatable.",
)
@click.option("--labels", type=click.Path(path_type=Path), required=True, help="Labels YAML.")
@click.option("--space", type=click.Path(path_type=Path), required=True, help="Search space YAML.")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True)
@click.option("--trials", type=click.IntRange(min=1), default=60, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True, help="TPE sampler seed.")
@click.option(
    "--folds",
    type=click.IntRange(min=0),
    default=5,
    show_default=True,
    help="Cross-validation folds of whole subjects (0: leave one subject out).",
)
@click.option(
    "--event-weight",
    type=click.FloatRange(0.0, 1.0),
    default=0.5,
    show_default=True,
    help="lambda of the objective: weight of role-change events against tick agreement.",
)
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("out/fit"),
    show_default=True,
    help="Study database (SQLite, resumable), signal cache and report.",
)
@click.option("--name", default=None, help="Study name (default: the output's stem).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@engine_options
def fit(
    case_study: Path,
    sessions: tuple[Path, ...],
    labels: Path,
    space: Path,
    output: Path,
    trials: int,
    seed: int,
    folds: int,
    event_weight: float,
    out_dir: Path,
    name: str | None,
    quiet: bool,
    engine: str,
    workers: int | None,
    address: str | None,
) -> None:
    """Tune CASE_STUDY's free parameters (SPACE) to the LABELS of recorded SESSIONS: Optuna TPE
    on the agreement of the authority with the labels, cross-validated by subject; writes the
    fitted case study (-o, never an input) and a report under --out-dir."""
    from pcrc_nodes.fit.engine import make_engine
    from pcrc_nodes.fit.fitting import (
        baseline_values,
        folds_by_subject,
        search,
        storage_url,
    )
    from pcrc_nodes.fit.inputs import input_files, load_study
    from pcrc_nodes.fit.report import CvRow, SessionView, write_report

    for what, p in (("--labels", labels), ("--space", space)):
        if not p.is_file():
            raise InputError(f"{what} {p}: not found")
    case = load_case_study(case_study)
    sp = load_space(str(space), case)
    from pcrc_nodes.fit.sessions import find_sessions

    refuse_overwriting(
        output, [case_study, labels, space, *input_files(find_sessions(list(sessions)))]
    )
    study = load_study(case, list(sessions), labels, out_dir / "cache")
    assert study.labels is not None
    work = list(zip(study.signals, study.labels, strict=True))
    n = len(work)
    name = name or output.stem
    out_dir.mkdir(parents=True, exist_ok=True)
    storage = storage_url(out_dir / f"{name}.db")
    base = baseline_values(case, sp)
    cv_folds = folds_by_subject(study.labels, folds)
    ticks = sum(len(s) for s in study.signals)
    click.echo(
        f"{n} session(s), {len({t.subject for t in study.labels})} subject(s), {ticks} ticks;"
        f" {len(sp.parameters)} parameter(s); {len(cv_folds)} fold(s) + the final fit,"
        f" {trials} trials each; engine {engine}"
    )
    eng = make_engine(engine, work, event_weight, workers, address)
    try:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        columns = (
            TextColumn("{task.description:>8}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("best {task.fields[best]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
        )
        cv: list[CvRow] = []
        t0 = time.monotonic()
        with Progress(*columns, disable=quiet, transient=False) as bar:

            def run(label: str, indices: list[int]) -> SearchResult:
                task = bar.add_task(label, total=trials, best="-")

                def tick(done: int, total: int, best: float | None) -> None:
                    bar.update(task, completed=done, best="-" if best is None else f"{best:.4f}")

                res = search(
                    eng,
                    case,
                    sp,
                    indices,
                    trials=trials,
                    seed=seed,
                    storage=storage,
                    study_name=f"{name}-{label}",
                    progress=tick,
                    baseline=base,
                )
                bar.update(task, completed=trials)
                return res

            for f in cv_folds:
                res = run(f.name, list(f.train))
                best = apply(case, res.best_params)
                test = scores(eng.run(best, list(f.test)))
                orig = scores(eng.run(case, list(f.test)))
                cv.append(CvRow(f.name, f.held_out, res.best_value, test, orig, res.best_params))
            final = run("all", list(range(n)))
        elapsed = time.monotonic() - t0
        fitted_params: dict[str, float] = final.best_params
        fitted = apply(case, fitted_params)
    finally:
        eng.close()
    _write_fitted(output, case_study, case, fitted, fitted_params, sp, final, name, storage, seed)
    views = []
    for s, t in zip(study.signals, study.labels, strict=True):
        rf, ro = run_chain(fitted, s), run_chain(case, s)
        of, oo = outcome_of(rf, t, event_weight), outcome_of(ro, t, event_weight)
        assert of.agreement is not None and oo.agreement is not None
        views.append(SessionView(t, rf, ro, of.agreement.score, oo.agreement.score))
    page = write_report(
        out_dir / f"{name}.report",
        title=f"pcrc fit {case.name}: {name}",
        study=final.study,
        fitted=fitted_params,
        original=base,
        cv=cv,
        sessions=views,
        notes=[
            f"{n} sessions, {ticks} ticks; {trials} trials per study, TPE seed {seed};"
            f" event weight {event_weight}; engine {engine}; {elapsed:.1f} s.",
            f"Study database {storage} (rerun the same command to resume).",
        ],
    )
    click.echo(f"agreement (all sessions): fitted {final.best_value:.4f}")
    if base is not None:
        click.echo(
            f"agreement (all sessions): original {scores(_run_all(case, work, event_weight)):.4f}"
        )
    for r in cv:
        click.echo(
            f"  {r.fold}: held out {', '.join(r.held_out)}: training {r.train:.4f},"
            f" held-out {r.test:.4f} (original {r.original_test:.4f})"
        )
    if cv:
        import numpy as np

        click.echo(
            f"  mean: training {np.mean([r.train for r in cv]):.4f},"
            f" held-out {np.mean([r.test for r in cv]):.4f}"
        )
    for k, v in fitted_params.items():
        click.echo(f"  {k} = {v:.6g}")
    click.echo(f"fitted case study -> {output}; report -> {page}")


def _run_all(case: CaseStudy, work: Sequence[Work], event_weight: float) -> list[Outcome]:
    from pcrc_nodes.core.fit.trial import evaluate_one

    return [evaluate_one(case, s, t, event_weight) for s, t in work]


def _write_fitted(
    output: Path,
    source: Path,
    case: CaseStudy,
    fitted: CaseStudy,
    params: dict[str, float],
    sp: SearchSpace,
    final: SearchResult,
    name: str,
    storage: str,
    seed: int,
) -> None:
    from pcrc_nodes.core.fit.space import parse_path
    from pcrc_nodes.fit.emit import emit_yaml

    notes: dict[str, str] = {}
    orig = case.model_dump(mode="json", exclude_none=True)
    for path in params:
        p = sp.parameters[path]
        node: Any = orig
        try:
            for k in parse_path(path):
                node = node[k]
            was = f"was {node!r}"
        except (KeyError, IndexError, TypeError):
            was = "not set before"
        notes[path] = (
            f"fitted: study {name}-all trial {final.best_trial}, searched {p.low:g}..{p.high:g}"
            f" ({'log' if p.log else 'linear'}), {was}"
        )
        leaf = path.rsplit(".", 1)
        if leaf[-1] in ("zero_at", "max_at", "width") and len(leaf) == 2:
            notes[leaf[0]] = "printed c/s (or h) dropped: derived from the fitted boundaries"
    notes["role_change"] = "kA, kB derived from c_thresh (5.24)"
    header = [
        f"{case.name}, fitted by pcrc fit from {source} (study {name}-all in {storage}, seed {seed}).",
        f"Every value without a comment is as in {source}; fitted values say so beside them.",
        f"Agreement with the labels over all sessions: {final.best_value:.4f}.",
        "",
    ]
    text = emit_yaml(fitted.model_dump(mode="json", exclude_none=True), notes, header)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(output)


@click.command("fit-study")
@click.argument("out", type=click.Path(file_okay=False, path_type=Path))
@click.option("--operators", type=click.IntRange(min=1), default=4, show_default=True)
@click.option("--per-operator", type=click.IntRange(min=1), default=2, show_default=True)
@click.option("--duration", type=click.FloatRange(min=20.0), default=90.0, show_default=True)
@click.option("--rate", type=click.FloatRange(min=1.0, max=1000.0), default=20.0, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--case-study",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="The C4 case study (default: config/anbot_role_change.yaml).",
)
def fit_study(
    out: Path,
    operators: int,
    per_operator: int,
    duration: float,
    rate: float,
    seed: int,
    case_study: Path | None,
) -> None:
    """Generate a C4 study in OUT: signal CSVs of operators of different skill, labels made by
    hidden true parameters (truth.yaml), a search space. E.g. 40 operators x 10 sessions x
    300 s is 33 h of recordings."""
    from pcrc_nodes.fit.study import write_study
    from pcrc_nodes.launch.cell import ROOT

    case = load_case_study(case_study or ROOT / "config" / "anbot_role_change.yaml")
    n = write_study(out, case, operators, per_operator, duration, rate, seed)
    click.echo(f"{n} sessions ({n * duration / 3600:.2f} h) -> {out}")

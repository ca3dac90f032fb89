"""`pcrc sweep CASE_STUDY --sessions ... --param NAME=LO:HI:N [--param ...]`."""

from __future__ import annotations

from pathlib import Path

import click

from pcrc_nodes.cli.fit import engine_options
from pcrc_nodes.core.model.casestudy import load_case_study

__all__ = ["sweep"]


@click.command()
@click.argument("case_study", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--sessions",
    multiple=True,
    required=True,
    type=click.Path(path_type=Path),
    help="A directory of sessions (bags, .csv), a list file (.txt) or a session.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    required=True,
    help="NAME=LO:HI:N (or NAME=LO:HI:N:log): a case-study path and its grid.",
)
@click.option(
    "--labels",
    type=click.Path(path_type=Path),
    default=None,
    help="Labels YAML: adds the agreement with them.",
)
@click.option("--event-weight", type=click.FloatRange(0.0, 1.0), default=0.5, show_default=True)
@click.option(
    "-o",
    "--output",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Directory for the tables and figures (default out/sweep/CASE).",
)
@click.option(
    "--cache-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("out/fit/cache"),
    show_default=True,
)
@click.option("--quiet", is_flag=True, help="No progress bar.")
@engine_options
def sweep(
    case_study: Path,
    sessions: tuple[Path, ...],
    params: tuple[str, ...],
    labels: Path | None,
    event_weight: float,
    output: Path | None,
    cache_dir: Path,
    quiet: bool,
    engine: str,
    workers: int | None,
    address: str | None,
) -> None:
    """What-if tables and heatmaps over a grid of CASE_STUDY parameters: per session and
    pooled, the time under robot control, the number of role changes, the minimum confidence
    and, with --labels, the agreement."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn
    from rich.table import Table

    from pcrc_nodes.core.fit.labels import Timeline
    from pcrc_nodes.errors import InputError
    from pcrc_nodes.fit.engine import make_engine
    from pcrc_nodes.fit.inputs import input_files, load_study
    from pcrc_nodes.fit.sessions import find_sessions
    from pcrc_nodes.fit.sweep import axes_of, run_sweep, write_sweep

    if labels is not None and not labels.is_file():
        raise InputError(f"--labels {labels}: not found")
    case = load_case_study(case_study)
    axes = axes_of(params, case)
    out = output or Path("out/sweep") / case.name
    inputs = [
        case_study,
        *([labels] if labels else []),
        *input_files(find_sessions(list(sessions))),
    ]
    real = {p.resolve() for p in inputs}
    if out.resolve() in real or any(out.resolve() in p.parents for p in real if p.is_file()):
        raise InputError(f"-o {out}: holds an input; choose another directory")
    study = load_study(case, list(sessions), labels, cache_dir)
    tl: list[Timeline | None] = list(study.labels) if study.labels else [None] * len(study.paths)
    work = list(zip(study.signals, tl, strict=True))
    total = 1
    for a in axes:
        total *= len(a.values)
    eng = make_engine(engine, work, event_weight, workers, address)
    try:
        with Progress(
            BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), disable=quiet
        ) as bar:
            task = bar.add_task("sweep", total=total)
            points = run_sweep(eng, case, axes, len(work), lambda: bar.advance(task))
    finally:
        eng.close()
    files = write_sweep(out, axes, points, [p.name for p in study.paths])
    table = Table(title=f"{case.name}: pooled over {len(work)} session(s)")
    for a in axes:
        table.add_column(a.path)
    metrics = ["robot %", "changes/session", "min C"] + (["agreement"] if labels else [])
    for col in metrics:
        table.add_column(col, justify="right")
    from pcrc_nodes.fit.sweep import pooled_metrics

    rejected: list[str] = []
    for p in points:
        if p.outcomes is None:
            table.add_row(*(f"{v:.4g}" for v in p.values), *(["rejected"] * len(metrics)))
            rejected.append(f"{', '.join(f'{v:.4g}' for v in p.values)}: {p.rejected}")
            continue
        m = pooled_metrics(p.outcomes)
        cells = [
            f"{100 * m['robot_share']:.1f}",
            f"{m['changes_per_session']:.2f}",
            f"{m['min_confidence']:.3f}",
        ]
        if labels:
            cells.append(f"{m['agreement']:.4f}")
        table.add_row(*(f"{v:.4g}" for v in p.values), *cells)
    Console(width=120).print(table)
    for line in rejected:
        click.echo(f"rejected by the schema: {line}")
    click.echo(f"{len(files)} file(s) -> {out}")

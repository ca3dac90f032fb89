"""`pcrc orientation train|evaluate`: hand-orientation classifiers on TMMAS frames (thesis 3.2).

The data are synthetic: the TMMAS sensor model and seeded subjects of ``pcrc_nodes.core.grip``
(or an array file of frames you recorded).
"""

from __future__ import annotations

import time
from pathlib import Path

import click
import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from pcrc_nodes.core.grip.dataset import OrientationSet, make_study, sample_per_position
from pcrc_nodes.core.grip.evaluate import (
    THESIS,
    Result,
    Scenario,
    Variant,
    build,
    summarise,
    time_per_classification,
)
from pcrc_nodes.core.grip.evaluate import evaluate as run_protocol
from pcrc_nodes.core.grip.persist import load_model, save_model
from pcrc_nodes.errors import InputError

__all__ = ["orientation"]

_VARIANTS = [v.value for v in Variant]


def _progress(console: Console) -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    )


@click.group()
def orientation() -> None:
    """Train and evaluate hand-orientation classifiers (SVM, Bayes; with/without PCA)."""


def _read_arrays(path: Path) -> OrientationSet:
    """An .npz with X (n, 160) or (n, 10, 16) and y (marks 1..17); optional grasp groups."""
    try:
        with np.load(path) as f:
            X = np.asarray(f["X"])
            y = np.asarray(f["y"], dtype=np.int64)
            grasp = np.asarray(f["grasp"], dtype=np.int64) if "grasp" in f else None
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: cannot read arrays: {e}") from None
    except KeyError as e:
        raise InputError(f"{path}: missing array {e} (need 'X' and 'y')") from None
    X = X.reshape(len(X), -1)
    if X.shape[1] != 160 or len(y) != len(X):
        raise InputError(f"{path}: X must be (n, 160) and y (n,), got {X.shape} and {y.shape}")
    if not np.all((y >= 1) & (y <= 17)):
        raise InputError(f"{path}: y must hold marks 1..17")
    n = len(y)
    groups = grasp if grasp is not None else np.arange(n) * 3 // max(n, 1)
    return OrientationSet(
        X.astype(np.uint8), y, np.asarray(y - 1, dtype=float), groups, np.zeros(n, np.int64)
    )


@orientation.command()
@click.option("--variant", type=click.Choice(_VARIANTS), default="svm+pca", show_default=True)
@click.option(
    "--data",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Train on an .npz (X, y[, grasp]) instead of generated LF data.",
)
@click.option(
    "--subjects", default="1", show_default=True, help="Generated LF-S… subjects, e.g. 1 or 2-10."
)
@click.option(
    "--n-subjects", default=10, show_default=True, help="Subjects in the generated study."
)
@click.option("--seed", default=0, show_default=True)
@click.option("--per-position", default=200, show_default=True, help="Training frames per mark.")
@click.option("--no-tune", is_flag=True, help="Skip the cross-validated C/gamma search (SVM).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True)
def train(
    variant: str,
    data: Path | None,
    subjects: str,
    n_subjects: int,
    seed: int,
    per_position: int,
    no_tune: bool,
    output: Path,
) -> None:
    """Train one classifier and save it with its metadata."""
    console = Console(stderr=True)
    v = Variant(variant)
    with _progress(console) as bar:
        task = bar.add_task("generating / reading data", total=3)
        if data is not None:
            pool = _read_arrays(data)
            source = str(data)
            groups_of = "grasp"
        else:
            chosen = _parse_subjects(subjects, n_subjects)
            study = make_study(n_subjects, seed)
            pool = study.lf_of(chosen)
            source = f"generated LF-S{''.join(map(str, chosen))} (seed {seed})"
            groups_of = "subject" if len(chosen) > 1 else "grasp"
        bar.advance(task)
        train_set = sample_per_position(pool, per_position, np.random.default_rng(seed))
        groups = train_set.subject if groups_of == "subject" else train_set.grasp
        bar.update(task, description=f"fitting {v.value}")
        t0 = time.perf_counter()
        model, params = build(v, train_set, groups, tune=not no_tune)
        fit_s = time.perf_counter() - t0
        bar.advance(task)
        bar.update(task, description="timing")
        ms, p99 = time_per_classification(model, train_set.X.astype(np.float64))
        bar.advance(task)
    meta = save_model(
        output,
        model,
        {
            "variant": v.value,
            "source": source,
            "frames": train_set.n,
            "params": params,
            "inputs": model.n_components_,
            "support_vectors": int(getattr(model, "n_support_vectors_", 0)),
            "fit_s": round(fit_s, 3),
            "ms_single": round(ms, 4),
        },
    )
    click.echo(
        f"{v.value}: {train_set.n} frames from {source}; {params or 'no hyperparameters'};"
        f" {meta['inputs']} inputs, {meta['support_vectors']} support vectors;"
        f" fit {fit_s:.2f} s; {ms:.4f} ms/classification (p99 {p99:.4f}) -> {output}"
    )


@orientation.command()
@click.argument("model", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--subject", default=1, show_default=True, help="Generated LR-S… test subject.")
@click.option("--n-subjects", default=10, show_default=True)
@click.option("--seed", default=0, show_default=True)
def test(model: Path, subject: int, n_subjects: int, seed: int) -> None:
    """Classify a generated LR set with a saved MODEL (refused on version mismatch)."""
    from pcrc_nodes.core.grip.classify import OrientationBayes, exact_accuracy, within1_accuracy

    m, meta = load_model(model)
    study = make_study(n_subjects, seed)
    te = study.lr[subject]
    X = te.X.astype(np.float64)
    y = m.predict_sequence(X, te.grasp) if isinstance(m, OrientationBayes) else m.predict_fast(X)
    click.echo(
        f"{meta['variant']} ({meta['source']}) on LR-S{subject}: exact"
        f" {exact_accuracy(te.y, y):.2%}, within-1 {within1_accuracy(te.y, y):.2%}"
    )


def _parse_subjects(text: str, n: int) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.strip().partition("-")
        try:
            a, b = int(lo), int(hi or lo)
        except ValueError:
            raise click.BadParameter(f"{text!r}: expected e.g. '1', '2-10' or '1,3,5'") from None
        out += list(range(a, b + 1))
    if not out or min(out) < 1 or max(out) > n:
        raise click.BadParameter(f"{text!r}: subjects must lie in 1..{n}")
    return sorted(set(out))


@orientation.command()
@click.option(
    "--subjects", "n_subjects", default=10, show_default=True, help="Subjects (test each)."
)
@click.option("--quick", is_flag=True, help="4 subjects, 100 frames a grasp, no C/gamma search.")
@click.option(
    "--scenario", type=click.Choice(["1", "2", "both"]), default="both", show_default=True
)
@click.option("--seed", default=0, show_default=True)
@click.option("--no-tune", is_flag=True, help="Skip the cross-validated C/gamma search.")
@click.option("--frames", default=200, show_default=True, help="Frames per recorded grasp.")
@click.option("--per-position", default=200, show_default=True, help="Training frames per mark.")
@click.option("--per-subject/--no-per-subject", default=True, show_default=True)
def evaluate(
    n_subjects: int,
    quick: bool,
    scenario: str,
    seed: int,
    no_tune: bool,
    frames: int,
    per_position: int,
    per_subject: bool,
) -> None:
    """Scenario 1 (LF-Sx -> LR-Sx) and 2 (leave one subject out) tables beside the thesis's."""
    console = Console()
    if quick:
        n_subjects, no_tune = min(n_subjects, 4), True
        frames, per_position = min(frames, 100), min(per_position, 100)
    if n_subjects < 2 and scenario != "1":
        raise click.BadParameter("scenario 2 needs at least 2 subjects", param_hint="--subjects")
    scenarios = [Scenario.S1, Scenario.S2] if scenario == "both" else [Scenario(scenario)]
    t0 = time.perf_counter()
    study = make_study(n_subjects, seed, frames=frames)
    total = len(scenarios) * n_subjects * len(Variant)
    with _progress(Console(stderr=True)) as bar:
        task = bar.add_task("evaluating", total=total)
        results = run_protocol(
            study,
            scenarios,
            per_position=per_position,
            tune=not no_tune,
            seed=seed,
            progress=lambda msg: bar.update(task, advance=1, description=msg),
        )
    console.print(
        f"Synthetic TMMAS data (pcrc sensor model, seed {seed}): {n_subjects} subjects,"
        f" LF {3 * 17} grasps x {frames} frames, LR 17 random grasps x {frames} frames;"
        f" {per_position} training frames per mark; SVM C/gamma "
        + ("fixed (C=10, gamma=scale)" if no_tune else "by grouped 3-fold CV on the training set")
        + f"; {time.perf_counter() - t0:.0f} s."
    )
    for sc in scenarios:
        console.print(_summary_table(sc, results))
    if per_subject:
        for sc in scenarios:
            console.print(_subject_table(sc, results))


def _summary_table(sc: Scenario, results: list[Result]) -> Table:
    title = (
        "Scenario 1: train LF-Sx, test LR-Sx"
        if sc is Scenario.S1
        else "Scenario 2: train LF of all other subjects, test LR-Sx"
    )
    t = Table(title=title + " (mean over subjects; thesis in brackets; p99: median of subjects)")
    cols = ("classifier", "exact %", "within-1 %", "ms single", "p99", "ms batch", "inputs", "SVs")
    for col in cols:
        t.add_column(col, justify="left" if col == "classifier" else "right")
    for s in summarise(r for r in results if r.scenario is sc):
        e, w, ms = THESIS[sc][s.variant]
        t.add_row(
            s.variant.value,
            f"{s.exact * 100:.2f} ±{s.exact_sd * 100:.1f} [{e:.2f}]",
            f"{s.within1 * 100:.2f} ±{s.within1_sd * 100:.1f} [{w:.2f}]",
            f"{s.ms_single:.4f} [{ms:.2f}]",
            f"{s.ms_p99:.3f}",
            f"{s.ms_batch:.4f}",
            f"{s.n_inputs:.0f}",
            f"{s.n_support:.0f}" if s.variant.is_svm else "-",
        )
    return t


def _subject_table(sc: Scenario, results: list[Result]) -> Table:
    t = Table(title=f"Scenario {sc.value} per subject: exact % / within-1 %")
    t.add_column("subject", justify="right")
    for v in Variant:
        t.add_column(v.value, justify="right")
    t.add_column("SVM | SVM+PCA params", no_wrap=True)
    subjects = sorted({r.subject for r in results if r.scenario is sc})
    for sx in subjects:
        rows = {r.variant: r for r in results if r.scenario is sc and r.subject == sx}
        cells = [
            f"{rows[v].exact * 100:.1f} / {rows[v].within1 * 100:.1f}" if v in rows else "-"
            for v in Variant
        ]
        params = " | ".join(rows[v].params for v in (Variant.SVM, Variant.SVM_PCA) if v in rows)
        t.add_row(f"S{sx}", *cells, params)
    return t


@orientation.command()
@click.option(
    "--sessions", default=20, show_default=True, help="Seeded Jexo sessions (seeds 0..N-1)."
)
@click.option("--duration", default=60.0, show_default=True, help="Seconds per session.")
@click.option(
    "--kind",
    type=click.Choice(["mixed", "unexpected", "switching"]),
    default="mixed",
    show_default=True,
    help="Experiment 1 disturbances, experiment 2 path switches, or both.",
)
def reactions(sessions: int, duration: float, kind: str) -> None:
    """Grip-reaction detection on simulated Jexo sessions: precision, recall, lead/lag, increase."""
    from pcrc_nodes.core.grip.jexo import EventKind
    from pcrc_nodes.core.grip.reaction import evaluate_sessions

    console = Console()
    sc, found, truth = evaluate_sessions(range(sessions), duration=duration, kind=kind)
    console.print(
        f"{sessions} simulated Jexo sessions x {duration:g} s ({kind}); {sc.n_true} true events,"
        f" {sc.n_detected} detected."
    )
    t = Table(title="Grip-reaction detection (kind must match)")
    for col in ("", "precision", "recall", "detection precision", "detection recall"):
        t.add_column(col, justify="right")
    t.add_row(
        "all",
        f"{sc.precision:.3f}",
        f"{sc.recall:.3f}",
        f"{sc.detection_precision:.3f}",
        f"{sc.detection_recall:.3f}",
    )
    console.print(t)
    t = Table(
        title="Per kind (thesis: F_G leads by ~200 ms / lags by ~300 ms; 737.63 % / 443.02 %)"
    )
    for col in (
        "kind",
        "true",
        "detected as",
        "mean lead ms (F_H - F_G)",
        "increase % mean ±sd [min, max]",
    ):
        t.add_column(col, justify="right")
    for k in EventKind:
        mine = [e for e in found if e.kind is k]
        inc = np.array([e.increase_pct for e in mine]) if mine else np.zeros(1)
        lead = [e.lead_s * 1e3 for e in mine if e.lead_s is not None]
        t.add_row(
            k.value,
            str(sum(te.kind is k for te in truth)),
            str(len(mine)),
            f"{np.mean(lead):+.0f}" if lead else "-",
            f"{inc.mean():.1f} ±{inc.std():.1f} [{inc.min():.1f}, {inc.max():.1f}]",
        )
    t.add_row("unclassified", "-", str(sum(e.kind is None for e in found)), "-", "-")
    console.print(t)

"""`pcrc orientation`: hand-orientation classifiers on TMMAS frames (thesis 3.2), and grip reactions.

Every command runs on your own frames (``--data FILE.npz``, the manual's schema, cut from a bag
with ``extract``) or, without it, on the synthetic TMMAS sensor model's seeded subjects, which
each output says.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import click
import numpy as np
from numpy.typing import NDArray
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from pcrc_nodes.core.grip.classify import exact_accuracy, within1_accuracy
from pcrc_nodes.core.grip.data import LF, LR, LabDataset, constant_frames, read_npz, write_npz
from pcrc_nodes.core.grip.dataset import make_study, sample_per_position
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.evaluate import (
    THESIS,
    Result,
    Scenario,
    Variant,
    build,
    confusion,
    evaluate_lab,
    per_class,
    summarise,
    time_per_classification,
)
from pcrc_nodes.core.grip.evaluate import evaluate as run_protocol
from pcrc_nodes.core.grip.persist import load_model, save_model
from pcrc_nodes.core.jexo.params import PRESETS, JexoParams, preset

if TYPE_CHECKING:
    from click.decorators import FC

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


def _read_lab(path: Path, scale: float | None) -> LabDataset:
    """A lab's .npz (the manual's schema), validated; warnings go to stderr."""
    ds = read_npz(path, scale)
    for w in ds.warnings:
        click.echo(f"warning: {w}", err=True)
    return ds


_DATA = click.option(
    "--data",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Your frames: an .npz with X, y, grasp, subject[, set] (the manual's schema).",
)
_SCALE = click.option(
    "--scale",
    type=float,
    default=None,
    help="Convert X explicitly: P = round(X * SCALE) must be integers 0..127 (default: X is raw P).",
)


def _confusion_option(default: str) -> Callable[[FC], FC]:
    """The --confusion PNG option of `test` and `evaluate`, written to ``default`` unless given."""
    return click.option(
        "--confusion",
        "confusion_png",
        type=click.Path(dir_okay=False, path_type=Path),
        default=Path(default),
        show_default=True,
        help="confusion matrix PNG (row: true mark, column: predicted; rows normalised)",
    )


@orientation.command()
@click.option("--variant", type=click.Choice(_VARIANTS), default="svm+pca", show_default=True)
@_DATA
@_SCALE
@click.option(
    "--subjects",
    default=None,
    help="Subjects to train on, e.g. 1 or 2-10 (generated: default 1; --data: default all).",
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
    scale: float | None,
    subjects: str | None,
    n_subjects: int,
    seed: int,
    per_position: int,
    no_tune: bool,
    output: Path,
) -> None:
    """Train one classifier and save it (arrays + JSON, no pickle).

    With --data: the file's LF frames when it has a `set` array, else all its frames."""
    console = Console(stderr=True)
    v = Variant(variant)
    with _progress(console) as bar:
        task = bar.add_task("generating / reading data", total=3)
        if data is not None:
            lab = _read_lab(data, scale)
            pool = lab.part(LF)
            if subjects is not None:
                have = sorted(int(x) for x in np.unique(pool.subject))
                chosen = _parse_subject_ids(subjects, have)
                pool = pool.take(np.isin(pool.subject, chosen))
            source = str(data) + (f" (scale {scale:g})" if scale is not None else "")
            if np.unique(pool.y).size < 2:
                raise DataError(f"{data}: the training frames hold fewer than 2 marks")
        else:
            chosen = _parse_subjects(subjects or "1", n_subjects)
            study = make_study(n_subjects, seed)
            pool = study.lf_of(chosen)
            source = f"generated LF-S{''.join(map(str, chosen))} (seed {seed}, synthetic)"
        bar.advance(task)
        train_set = sample_per_position(pool, per_position, np.random.default_rng(seed))
        by_subject = np.unique(train_set.subject).size > 1
        groups = train_set.subject if by_subject else train_set.grasp
        tune = not no_tune and np.unique(groups).size >= 2
        bar.update(task, description=f"fitting {v.value}")
        t0 = time.perf_counter()
        model, params = build(v, train_set, groups, tune=tune)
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
            "synthetic": data is None,
            "frames": train_set.n,
            "subjects": sorted(int(x) for x in np.unique(train_set.subject)),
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
@click.argument(
    "model_arg",
    metavar="[MODEL]",
    required=False,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
)
@click.option(
    "--model", type=click.Path(exists=True, dir_okay=False, path_type=Path), help="Model file."
)
@_DATA
@_SCALE
@click.option("--subject", default=1, show_default=True, help="Generated LR-S… test subject.")
@click.option("--n-subjects", default=10, show_default=True)
@click.option("--seed", default=0, show_default=True)
@_confusion_option("out/orientation/test_confusion.png")
def test(
    model_arg: Path | None,
    model: Path | None,
    data: Path | None,
    scale: float | None,
    subject: int,
    n_subjects: int,
    seed: int,
    confusion_png: Path,
) -> None:
    """Classify frames with a saved model: exact and within-1, per class and per subject.

    With --data: the file's LR frames when it has a `set` array, else all its frames."""
    from pcrc_nodes.core.grip.classify import OrientationBayes

    path = model or model_arg
    if path is None:
        raise click.UsageError("give the model file: --model MODEL")
    m, meta = load_model(path)
    if data is not None:
        te = _read_lab(data, scale).part(LR)
        what = str(data)
    else:
        te = make_study(n_subjects, seed).lr[subject]
        what = f"generated LR-S{subject} (synthetic)"
    X = te.X.astype(np.float64)
    y = m.predict_sequence(X, te.grasp) if isinstance(m, OrientationBayes) else m.predict_fast(X)
    click.echo(
        f"{meta.get('variant', '?')} ({meta.get('source', '?')}) on {what}, {te.n} frames: exact"
        f" {exact_accuracy(te.y, y):.2%}, within-1 {within1_accuracy(te.y, y):.2%}"
    )
    console = Console()
    console.print(_class_table([(str(meta.get("variant", "?")), te.y, y)], "Per class (true mark)"))
    t = Table(title="Per subject")
    for col in ("subject", "frames", "exact %", "within-1 %"):
        t.add_column(col, justify="right")
    for sx in np.unique(te.subject):
        k = te.subject == sx
        t.add_row(
            f"S{sx}",
            str(int(k.sum())),
            f"{exact_accuracy(te.y[k], y[k]) * 100:.1f}",
            f"{within1_accuracy(te.y[k], y[k]) * 100:.1f}",
        )
    console.print(t)
    _confusion_png(confusion_png, [[(f"{meta.get('variant', '?')} on {what}", te.y, y)]])
    click.echo(f"confusion matrix -> {confusion_png}")


def _class_table(
    cols: Sequence[tuple[str, NDArray[np.int64], NDArray[np.int64]]], title: str
) -> Table:
    t = Table(title=title + ": exact % / within-1 % (frames)")
    t.add_column("mark", justify="right")
    for name, *_ in cols:
        t.add_column(name, justify="right")
    marks = sorted({int(k) for _, yt, _ in cols for k in np.unique(yt)})
    scores = [{c.mark: c for c in per_class(yt, yp)} for _, yt, yp in cols]
    for k in marks:
        cells = [
            f"{s[k].exact * 100:.1f} / {s[k].within1 * 100:.1f} ({s[k].n})" if k in s else "-"
            for s in scores
        ]
        t.add_row(str(k), *cells)
    return t


def _confusion_png(
    path: Path, grid: Sequence[Sequence[tuple[str, NDArray[np.int64], NDArray[np.int64]]]]
) -> None:
    """Confusion matrices, one panel per (row, column) of ``grid``, rows normalised."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = len(grid), max(len(r) for r in grid)
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.2 * cols + 1.0, 3.6 * rows), squeeze=False, layout="constrained"
    )
    for i, row in enumerate(grid):
        for j in range(cols):
            ax = axes[i][j]
            if j >= len(row):
                ax.axis("off")
                continue
            name, yt, yp = row[j]
            c = confusion(yt, yp).astype(float)
            n = c.sum(axis=1, keepdims=True)
            frac = np.divide(c, n, out=np.zeros_like(c), where=n > 0)
            im = ax.imshow(frac, vmin=0.0, vmax=1.0, cmap="viridis")
            ax.set_title(
                f"{name}\nexact {exact_accuracy(yt, yp):.0%}, within-1"
                f" {within1_accuracy(yt, yp):.0%}",
                fontsize=8,
            )
            ticks = np.arange(0, 17, 2)
            ax.set_xticks(ticks, [str(k + 1) for k in ticks], fontsize=6)
            ax.set_yticks(ticks, [str(k + 1) for k in ticks], fontsize=6)
            ax.set_xlabel("predicted mark", fontsize=7)
            ax.set_ylabel("true mark", fontsize=7)
    fig.colorbar(im, ax=axes, shrink=0.6, label="fraction of the true mark's frames")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _parse_subject_ids(text: str, have: Sequence[int]) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.strip().partition("-")
        try:
            a, b = int(lo), int(hi or lo)
        except ValueError:
            raise click.BadParameter(f"{text!r}: expected e.g. '1', '2-10' or '1,3,5'") from None
        out += [s for s in range(a, b + 1) if s in have]
    if not out:
        raise click.BadParameter(f"{text!r}: none of the file's subjects {list(have)}")
    return sorted(set(out))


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
@_DATA
@_SCALE
@click.option("--subjects", "n_subjects", default=10, show_default=True, help="Generated subjects.")
@click.option("--quick", is_flag=True, help="4 subjects, 100 frames a grasp, no C/gamma search.")
@click.option(
    "--scenario", type=click.Choice(["1", "2", "both"]), default="both", show_default=True
)
@click.option(
    "--variant",
    "variants",
    type=click.Choice(_VARIANTS),
    multiple=True,
    help="Classifiers to run (repeatable; default all four).",
)
@click.option("--seed", default=0, show_default=True)
@click.option("--no-tune", is_flag=True, help="Skip the cross-validated C/gamma search.")
@click.option("--frames", default=200, show_default=True, help="Generated frames per grasp.")
@click.option("--per-position", default=200, show_default=True, help="Training frames per mark.")
@click.option("--per-subject/--no-per-subject", default=True, show_default=True)
@click.option("--per-class/--no-per-class", default=True, show_default=True)
@_confusion_option("out/orientation/evaluate_confusion.png")
def evaluate(
    data: Path | None,
    scale: float | None,
    n_subjects: int,
    quick: bool,
    scenario: str,
    variants: tuple[str, ...],
    seed: int,
    no_tune: bool,
    frames: int,
    per_position: int,
    per_subject: bool,
    per_class: bool,
    confusion_png: Path,
) -> None:
    """Scenario 1 (same subject) and 2 (leave one subject out) beside the thesis's tables.

    With --data: LF frames train and LR frames test when the file has a `set` array; without
    it, scenario 1 holds out whole grasps (3 folds) and scenario 2 whole subjects."""
    console = Console()
    chosen = [Variant(v) for v in variants] or list(Variant)
    if quick:
        n_subjects, no_tune = min(n_subjects, 4), True
        frames, per_position = min(frames, 100), min(per_position, 100)
    scenarios = [Scenario.S1, Scenario.S2] if scenario == "both" else [Scenario(scenario)]
    t0 = time.perf_counter()
    if data is not None:
        lab = _read_lab(data, scale)
        lf, lr = lab.part(LF), lab.part(LR)
        if lab.set_ is None:
            lr = lf
        n_subj = int(np.unique(lab.data.subject).size)
        if Scenario.S2 in scenarios and n_subj < 2:
            raise click.BadParameter(
                f"{data} holds 1 subject: scenario 2 needs 2 or more", param_hint="--scenario"
            )
        total = len(scenarios) * int(np.unique(lr.subject).size) * len(chosen)
    else:
        if n_subjects < 2 and scenario != "1":
            raise click.BadParameter(
                "scenario 2 needs at least 2 subjects", param_hint="--subjects"
            )
        study = make_study(n_subjects, seed, frames=frames)
        total = len(scenarios) * n_subjects * len(chosen)
    with _progress(Console(stderr=True)) as bar:
        task = bar.add_task("evaluating", total=total)

        def step(msg: str) -> None:
            bar.update(task, advance=1, description=msg)

        if data is not None:
            results = evaluate_lab(
                lf,
                lr,
                scenarios,
                chosen,
                per_position,
                tune=not no_tune,
                seed=seed,
                progress=step,
            )
        else:
            results = run_protocol(
                study,
                scenarios,
                chosen,
                per_position=per_position,
                tune=not no_tune,
                seed=seed,
                progress=step,
            )
    tuning = "fixed (C=10, gamma=scale)" if no_tune else "by grouped 3-fold CV on the training set"
    if data is not None:
        split = (
            "LF frames train, LR frames test"
            if lab.set_ is not None
            else "no LF/LR sets: scenario 1 holds out whole grasps (3 folds)"
        )
        console.print(
            f"Your data {data}: {lab.data.n} frames, {n_subj} subjects,"
            f" {np.unique(lab.data.grasp).size} grasps, {np.unique(lab.data.y).size} marks;"
            f" {split}; {per_position} training frames per mark; SVM C/gamma {tuning};"
            f" {time.perf_counter() - t0:.0f} s."
        )
    else:
        console.print(
            f"Synthetic TMMAS data (pcrc sensor model, seed {seed}): {n_subjects} subjects,"
            f" LF {3 * 17} grasps x {frames} frames, LR 17 random grasps x {frames} frames;"
            f" {per_position} training frames per mark; SVM C/gamma {tuning};"
            f" {time.perf_counter() - t0:.0f} s."
        )
    for sc in scenarios:
        console.print(_summary_table(sc, results))
    if per_subject:
        for sc in scenarios:
            console.print(_subject_table(sc, results))
    pooled = {
        (sc, v): _pool([r for r in results if r.scenario is sc and r.variant is v])
        for sc in scenarios
        for v in chosen
    }
    if per_class:
        for sc in scenarios:
            cols = [(v.value, *pooled[sc, v]) for v in chosen]
            console.print(_class_table(cols, f"Scenario {sc.value} per class, all subjects"))
    grid = [[(f"S{sc.value} {v.value}", *pooled[sc, v]) for v in chosen] for sc in scenarios]
    _confusion_png(confusion_png, grid)
    click.echo(f"confusion matrices -> {confusion_png}")


def _pool(rows: list[Result]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    yt = np.concatenate([r.y_true for r in rows if r.y_true is not None])
    yp = np.concatenate([r.y_pred for r in rows if r.y_pred is not None])
    return yt, yp


@orientation.command()
@click.argument("bag", type=click.Path(exists=True, path_type=Path))
@click.option(
    "--labels",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="CSV: start_s,end_s,position,grasp,subject[,set] (seconds from the first frame).",
)
@click.option("--topic", default=None, help="Image topic (default: the one ending in grip/frame).")
@click.option(
    "--suggest",
    is_flag=True,
    help="Print a labels CSV skeleton: the detected grasps' time ranges, to fill in.",
)
@click.option(
    "--min-grasp-s", default=0.5, show_default=True, help="--suggest: shortest grasp kept (s)."
)
@click.option(
    "--trim-s", default=0.1, show_default=True, help="--suggest: cut from each end of a grasp (s)."
)
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path))
def extract(
    bag: Path,
    labels: Path | None,
    topic: str | None,
    suggest: bool,
    min_grasp_s: float,
    trim_s: float,
    output: Path | None,
) -> None:
    """Cut labelled frames from a recorded bag of grip/frame into an .npz (the manual's schema)."""
    from pcrc_nodes.bags.grip import extract_bag as cut
    from pcrc_nodes.bags.grip import read_frames
    from pcrc_nodes.core.grip.extract import suggest_ranges

    if suggest:
        stamps, frames, _, name = read_frames(bag, topic)
        ranges = suggest_ranges(stamps, frames, min_s=min_grasp_s, trim_s=trim_s)
        span = (stamps[-1] - stamps[0]) * 1e-9
        click.echo(f"# {bag} {name}: {len(frames)} frames over {span:.2f} s; {len(ranges)} grasps")
        click.echo(
            "# fill in position (1..17), subject and set (LF/LR); delete what is not a grasp"
        )
        click.echo("start_s,end_s,position,grasp,subject,set")
        for k, (a, b) in enumerate(ranges, 1):
            click.echo(f"{a:.3f},{b:.3f},,{k},,")
        return
    if labels is None or output is None:
        raise click.UsageError("give --labels LABELS.csv and -o FILE.npz (or --suggest)")
    ex = cut(bag, labels, topic)
    for reason, v in sorted(ex.rejected.items()):
        click.echo(f"warning: {bag}: {v} malformed frames rejected ({reason})", err=True)
    flat = int(constant_frames(ex.data.X).sum())
    if flat:
        click.echo(f"warning: {flat} labelled frames are constant (dead sensor?)", err=True)
    write_npz(output, ex.data, ex.set_)
    ds = ex.data
    sets = (
        ""
        if ex.set_ is None
        else f", LF {int((ex.set_ == LF).sum())} / LR {int((ex.set_ == LR).sum())}"
    )
    click.echo(
        f"{ds.n} of {ex.frames_in_bag} frames labelled ({len(ex.per_row)} ranges, frames per"
        f" range {min(ex.per_row)}..{max(ex.per_row)}): {np.unique(ds.y).size} marks,"
        f" {np.unique(ds.grasp).size} grasps, {np.unique(ds.subject).size} subjects{sets}"
        f" -> {output}"
    )


@orientation.command()
@click.option("--subjects", "n_subjects", default=3, show_default=True)
@click.option("--frames", default=50, show_default=True, help="Frames per grasp.")
@click.option("--seed", default=0, show_default=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True)
def generate(n_subjects: int, frames: int, seed: int, output: Path) -> None:
    """Write a synthetic study (sensor model) in the manual's .npz schema, LF and LR sets."""
    from pcrc_nodes.core.grip.dataset import concat

    study = make_study(n_subjects, seed, frames=frames)
    lf = study.lf_of(range(1, n_subjects + 1))
    lr = concat(study.lr[s] for s in range(1, n_subjects + 1))
    sets = np.concatenate([np.full(lf.n, LF), np.full(lr.n, LR)]).astype(np.int64)
    write_npz(output, concat([lf, lr]), sets)
    click.echo(f"synthetic: {lf.n} LF + {lr.n} LR frames, {n_subjects} subjects -> {output}")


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
@click.option(
    "--preset",
    "preset_name",
    type=click.Choice(sorted(PRESETS)),
    default="thesis",
    show_default=True,
    help="The injected human timings and grip increases of the simulator.",
)
@click.option(
    "--sweep",
    "do_sweep",
    is_flag=True,
    help="Vary the injected lead/lag and increases; print injected -> recovered per setting.",
)
def reactions(sessions: int, duration: float, kind: str, preset_name: str, do_sweep: bool) -> None:
    """Grip-reaction detection on simulated Jexo sessions, scored against what was injected."""
    from pcrc_nodes.core.grip.reaction import evaluate_sessions, recover, summarise_recovery
    from pcrc_nodes.core.jexo.events import EventKind

    console = Console()
    params = preset(preset_name)
    if do_sweep:
        _sweep(console, params, sessions, duration)
        return
    sc, found, truth = evaluate_sessions(
        range(sessions), duration=duration, kind=kind, params=params
    )
    console.print(
        f"{sessions} SIMULATED Jexo sessions x {duration:g} s ({kind}), preset {preset_name!r}:"
        f" the lead/lag and increases below are INJECTED into the simulated human"
        f" (unexpected: reflex {params.reflex_s[0] * 1e3:.0f} ms, push"
        f" {params.voluntary_s[0] * 1e3:.0f} ms after the disturbance; human-initiated: grip"
        f" {params.follow_s[0] * 1e3:.0f} ms after the push; increases"
        f" {params.unexpected_pct[0]:g} / {params.human_pct[0]:g} %), and recovered by the"
        f" detector. {sc.n_true} true events, {sc.n_detected} detected."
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
    t = Table(title="Injected -> recovered, per kind (means over the correctly classified events)")
    for col in (
        "kind",
        "true",
        "detected as",
        "lead ms injected -> recovered",
        "lead error ms mean ±sd (mean |e|)",
        "increase % injected -> recovered",
        "increase error pp mean ±sd",
    ):
        t.add_column(col, justify="right")
    summ = {r.kind: r for r in summarise_recovery(recover(found, truth))}
    for k in EventKind:
        r = summ.get(k)
        t.add_row(
            k.value,
            str(sum(te.kind is k for te in truth)),
            str(sum(e.kind is k for e in found)),
            f"{r.injected_lead_ms:+.0f} -> {r.recovered_lead_ms:+.0f}" if r else "-",
            f"{r.lead_error_ms:+.0f} ±{r.lead_error_sd_ms:.0f} ({r.lead_abs_error_ms:.0f})"
            if r
            else "-",
            f"{r.injected_pct:.0f} -> {r.recovered_pct:.0f}" if r else "-",
            f"{r.pct_error:+.0f} ±{r.pct_error_sd:.0f}" if r else "-",
        )
    t.add_row("unclassified", "-", str(sum(e.kind is None for e in found)), "-", "-", "-", "-")
    console.print(t)


#: The sweep: lead of the grip over F_H for unexpected events (s), lag of the grip behind F_H for
#: human-initiated ones (s), and a factor on both increase distributions.
SWEEP = [
    (0.1, 0.2, 0.5),
    (0.1, 0.2, 1.0),
    (0.2, 0.3, 0.5),
    (0.2, 0.3, 1.0),
    (0.3, 0.4, 0.5),
    (0.3, 0.4, 1.0),
]


def _scaled(pct: tuple[float, float, float, float], k: float) -> tuple[float, float, float, float]:
    """A Jexo increase distribution's four parameters, each times ``k``."""
    a, b, c, d = pct
    return a * k, b * k, c * k, d * k


def _sweep(console: Console, base: JexoParams, sessions: int, duration: float) -> None:
    from pcrc_nodes.core.grip.reaction import RecoverySummary, sweep
    from pcrc_nodes.core.jexo.events import EventKind

    settings = []
    for lead, lag, scale in SWEEP:
        settings.append(
            base._replace(
                voluntary_s=(base.reflex_s[0] + lead, base.voluntary_s[1]),
                follow_s=(lag, base.follow_s[1]),
                unexpected_pct=_scaled(base.unexpected_pct, scale),
                human_pct=_scaled(base.human_pct, scale),
            )
        )
    with _progress(Console(stderr=True)) as bar:
        task = bar.add_task("sweep", total=len(settings))
        rows = sweep(
            settings,
            range(sessions),
            duration,
            progress=lambda m: bar.update(task, advance=1, description=m),
        )
    console.print(
        f"Sweep of the INJECTED parameters: {sessions} simulated mixed sessions x {duration:g} s"
        " per setting (seeds 0..N-1); recovered = the detector's output, error = recovered -"
        " injected (mean ±sd over correctly classified events)."
    )
    t = Table(title="Injected -> recovered")
    for col in (
        "setting",
        "recall",
        "unexpected lead ms",
        "error",
        "human lead ms",
        "error",
        "unexpected incr. %",
        "error pp",
        "human incr. %",
        "error pp",
    ):
        t.add_column(col, justify="right")
    for (lead, lag, scale), row in zip(SWEEP, rows, strict=True):
        by = {r.kind: r for r in row.summaries}
        u, h = by.get(EventKind.UNEXPECTED), by.get(EventKind.HUMAN)

        def cells(r: RecoverySummary | None, which: str) -> list[str]:
            if r is None:
                return ["-", "-"]
            if which == "lead":
                return [
                    f"{r.injected_lead_ms:+.0f} -> {r.recovered_lead_ms:+.0f}",
                    f"{r.lead_error_ms:+.0f} ±{r.lead_error_sd_ms:.0f}",
                ]
            return [
                f"{r.injected_pct:.0f} -> {r.recovered_pct:.0f}",
                f"{r.pct_error:+.0f} ±{r.pct_error_sd:.0f}",
            ]

        t.add_row(
            f"lead {lead * 1e3:.0f} / lag {lag * 1e3:.0f} ms, x{scale:g}",
            f"{row.score.recall:.3f}",
            *cells(u, "lead"),
            *cells(h, "lead"),
            *cells(u, "pct"),
            *cells(h, "pct"),
        )
    console.print(t)

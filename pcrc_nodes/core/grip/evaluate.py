"""The thesis's evaluation protocol for hand orientation (3.2.3), on any :class:`Study`.

Scenario 1: train on LF-Sx, test on LR-Sx. Scenario 2: train on the LF of every other subject,
test on LR-Sx. Training sets draw 200 frames per mark (thesis 3.2.2). SVM hyperparameters are
chosen by grouped cross-validation on the training set only (grasps in scenario 1, subjects in
scenario 2). Bayes runs the recursive update (3.1) through each test grasp.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from enum import StrEnum
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcrc_nodes.core.grip.classify import (
    OrientationBayes,
    OrientationSVM,
    exact_accuracy,
    select_svm,
    within1_accuracy,
)
from pcrc_nodes.core.grip.dataset import OrientationSet, Study, sample_per_position
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.sensor import N_POSITIONS

__all__ = [
    "THESIS",
    "ClassScore",
    "Result",
    "Scenario",
    "Variant",
    "build",
    "confusion",
    "evaluate",
    "evaluate_lab",
    "per_class",
    "summarise",
    "time_per_classification",
]


class Variant(StrEnum):
    """The four classifiers of the thesis's tables."""

    SVM = "svm"
    SVM_PCA = "svm+pca"
    BAYES = "bayes"
    BAYES_PCA = "bayes+pca"

    @property
    def pca(self) -> bool:
        """Whether the variant projects onto the PCA components first."""
        return self in (Variant.SVM_PCA, Variant.BAYES_PCA)

    @property
    def is_svm(self) -> bool:
        """Whether the variant is an SVM."""
        return self in (Variant.SVM, Variant.SVM_PCA)


class Scenario(StrEnum):
    """Scenario 1 (same subject) and scenario 2 (leave one subject out)."""

    S1 = "1"
    S2 = "2"


#: Thesis tables 3.3 and 3.6: (exact %, within-1 %, ms per classification).
THESIS: dict[Scenario, dict[Variant, tuple[float, float, float]]] = {
    Scenario.S1: {
        Variant.SVM: (69.83, 93.79, 0.32),
        Variant.SVM_PCA: (70.06, 93.67, 0.05),
        Variant.BAYES: (49.56, 77.35, 0.78),
        Variant.BAYES_PCA: (48.04, 67.80, 0.15),
    },
    Scenario.S2: {
        Variant.SVM: (62.00, 89.13, 1.49),
        Variant.SVM_PCA: (61.68, 89.21, 0.37),
        Variant.BAYES: (33.52, 63.79, 1.44),
        Variant.BAYES_PCA: (7.59, 20.16, 0.26),
    },
}


class Result(NamedTuple):
    """One classifier on one test subject."""

    scenario: Scenario
    subject: int
    variant: Variant
    exact: float  # fraction
    within1: float  # fraction
    ms_single: float  # mean time of one single-frame classification
    ms_p99: float  # 99th percentile of the single-frame times
    ms_batch: float  # amortised time per frame when classifying the whole test set at once
    n_inputs: int  # inputs the classifier sees (160, or PCA components)
    n_support: int  # support vectors (0 for Bayes)
    params: str  # chosen hyperparameters
    y_true: NDArray[np.int64] | None = None  # the test frames' marks
    y_pred: NDArray[np.int64] | None = None  # what the classifier said


Model = OrientationSVM | OrientationBayes


def build(
    variant: Variant, train: OrientationSet, groups: NDArray[Any], tune: bool = True
) -> tuple[Model, str]:
    """Fit ``variant`` on ``train``; SVMs choose C and gamma by grouped CV when ``tune``."""
    X = train.X.astype(np.float64)
    if not variant.is_svm:
        return OrientationBayes(pca=variant.pca).fit(X, train.y), ""
    if not tune:
        return OrientationSVM(pca=variant.pca).fit(X, train.y), "C=10 g=1"
    model, best = select_svm(X, train.y, groups, pca=variant.pca)
    return model, f"C={best['C']:g} g={best['gamma_scale']:g}"


def time_per_classification(
    model: Model,
    X: NDArray[np.float64],
    n: int = 200,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[float, float]:
    """Mean ms of ``n`` single-frame classifications, and p99 ms."""
    rows = X[np.linspace(0, len(X) - 1, min(n, len(X))).astype(int)]
    times = np.empty(len(rows))
    if isinstance(model, OrientationBayes):
        phi = model.prior()
        for i, x in enumerate(rows):
            t0 = clock()
            phi = model.update(phi, x)
            times[i] = clock() - t0
    else:
        for i, x in enumerate(rows):
            one = x[None, :]
            t0 = clock()
            model.predict_fast(one)
            times[i] = clock() - t0
    return float(times.mean() * 1e3), float(np.percentile(times, 99) * 1e3)


def _run(
    scenario: Scenario,
    subject: int,
    variant: Variant,
    train: OrientationSet,
    groups: NDArray[Any],
    test: OrientationSet,
    tune: bool,
    clock: Callable[[], float],
) -> Result:
    model, params = build(variant, train, groups, tune)
    Xt = test.X.astype(np.float64)
    t0 = clock()
    if isinstance(model, OrientationBayes):
        y = model.predict_sequence(Xt, test.grasp)
    else:
        y = model.predict_fast(Xt)
    batch = (clock() - t0) / len(Xt) * 1e3
    single, p99 = time_per_classification(model, Xt, clock=clock)
    return Result(
        scenario,
        subject,
        variant,
        exact_accuracy(test.y, y),
        within1_accuracy(test.y, y),
        single,
        p99,
        batch,
        model.n_components_,
        int(getattr(model, "n_support_vectors_", 0)),
        params,
        np.asarray(test.y, dtype=np.int64),
        np.asarray(y, dtype=np.int64),
    )


def evaluate(
    study: Study,
    scenarios: Iterable[Scenario] = (Scenario.S1, Scenario.S2),
    variants: Sequence[Variant] = tuple(Variant),
    subjects: Sequence[int] | None = None,
    per_position: int = 200,
    tune: bool = True,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> list[Result]:
    """Run the protocol; ``subjects`` are the test subjects (all by default)."""
    everyone = [s.number for s in study.subjects]
    tests = list(subjects) if subjects is not None else everyone
    out: list[Result] = []
    for scenario in scenarios:
        for sx in tests:
            rng = np.random.default_rng([seed, int(scenario.value), sx])
            pool = (
                study.lf[sx]
                if scenario is Scenario.S1
                else study.lf_of(s for s in everyone if s != sx)
            )
            train = sample_per_position(pool, per_position, rng)
            groups = train.grasp if scenario is Scenario.S1 else train.subject
            for v in variants:
                out.append(_run(scenario, sx, v, train, groups, study.lr[sx], tune, clock))
                if progress is not None:
                    progress(f"scenario {scenario.value} S{sx} {v.value}")
    return out


class Summary(NamedTuple):
    """Mean and standard deviation over subjects of one scenario and variant."""

    scenario: Scenario
    variant: Variant
    exact: float
    exact_sd: float
    within1: float
    within1_sd: float
    ms_single: float
    ms_p99: float
    ms_batch: float
    n_inputs: float
    n_support: float


def summarise(results: Iterable[Result]) -> list[Summary]:
    """One row per (scenario, variant), in table order."""
    rows = list(results)
    out = []
    for sc in Scenario:
        for v in Variant:
            r = [x for x in rows if x.scenario is sc and x.variant is v]
            if not r:
                continue
            e = np.array([x.exact for x in r])
            w = np.array([x.within1 for x in r])
            out.append(
                Summary(
                    sc,
                    v,
                    float(e.mean()),
                    float(e.std()),
                    float(w.mean()),
                    float(w.std()),
                    float(np.mean([x.ms_single for x in r])),
                    float(np.percentile([x.ms_p99 for x in r], 50)),
                    float(np.mean([x.ms_batch for x in r])),
                    float(np.mean([x.n_inputs for x in r])),
                    float(np.mean([x.n_support for x in r])),
                )
            )
    return out


# -- a lab's own data --------------------------------------------------------------------------


def _cv_groups(train: OrientationSet, by_subject: bool) -> NDArray[Any]:
    """CV groups for the C/gamma search: subjects when there are several, else grasps."""
    if by_subject and np.unique(train.subject).size >= 2:
        return train.subject
    return train.grasp


def _can_tune(groups: NDArray[Any]) -> bool:
    return int(np.unique(groups).size) >= 2


def _merge(parts: list[Result]) -> Result:
    """Pool the folds of one subject into one result (times averaged, frames pooled)."""
    yt = np.concatenate([r.y_true for r in parts if r.y_true is not None])
    yp = np.concatenate([r.y_pred for r in parts if r.y_pred is not None])
    first = parts[0]
    return first._replace(
        exact=exact_accuracy(yt, yp),
        within1=within1_accuracy(yt, yp),
        ms_single=float(np.mean([r.ms_single for r in parts])),
        ms_p99=float(np.max([r.ms_p99 for r in parts])),
        ms_batch=float(np.mean([r.ms_batch for r in parts])),
        n_inputs=round(float(np.mean([r.n_inputs for r in parts]))),
        n_support=round(float(np.mean([r.n_support for r in parts]))),
        params=" ".join(sorted({r.params for r in parts})),
        y_true=yt,
        y_pred=yp,
    )


def evaluate_lab(
    lf: OrientationSet,
    lr: OrientationSet,
    scenarios: Iterable[Scenario] = (Scenario.S1, Scenario.S2),
    variants: Sequence[Variant] = tuple(Variant),
    per_position: int = 200,
    tune: bool = True,
    seed: int = 0,
    folds: int = 3,
    progress: Callable[[str], None] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> list[Result]:
    """The protocol on recorded data: ``lf`` frames train, ``lr`` frames test, per subject.

    When ``lf`` and ``lr`` are the same frames (a file without LF/LR sets), scenario 1 holds out
    whole grasps instead: each of ``folds`` grasp folds of subject Sx is tested by a model
    trained on Sx's other grasps. Scenario 2 trains on every other subject, tests on Sx."""
    same = lf is lr
    subjects = sorted(int(s) for s in np.unique(lr.subject))
    out: list[Result] = []
    for scenario in scenarios:
        if scenario is Scenario.S2 and np.unique(lf.subject).size < 2:
            raise DataError("scenario 2 (leave one subject out) needs frames of 2 or more subjects")
        for sx in subjects:
            rng = np.random.default_rng([seed, int(scenario.value), sx])
            test_all = lr.take(lr.subject == sx)
            if scenario is Scenario.S2:
                splits = [(lf.take(lf.subject != sx), test_all)]
            elif not same:
                splits = [(lf.take(lf.subject == sx), test_all)]
            else:
                grasps = np.unique(test_all.grasp)
                if grasps.size < 2:
                    raise DataError(
                        f"scenario 1 on subject {sx}: {grasps.size} grasp, need 2 or more"
                        " (whole grasps are held out)"
                    )
                k = min(folds, grasps.size)
                fold_of = {g: i % k for i, g in enumerate(rng.permutation(grasps))}
                f = np.array([fold_of[g] for g in test_all.grasp])
                splits = [(test_all.take(f != i), test_all.take(f == i)) for i in range(k)]
            for v in variants:
                parts = []
                for pool, test in splits:
                    if pool.n == 0:
                        raise DataError(
                            f"scenario {scenario.value}, subject {sx}: no training frames"
                        )
                    if np.unique(pool.y).size < 2:
                        raise DataError(
                            f"scenario {scenario.value}, subject {sx}: the training frames hold"
                            f" one mark only ({int(pool.y[0])})"
                        )
                    train = sample_per_position(pool, per_position, rng)
                    groups = _cv_groups(train, scenario is Scenario.S2)
                    t = tune and _can_tune(groups)
                    parts.append(_run(scenario, sx, v, train, groups, test, t, clock))
                out.append(_merge(parts))
                if progress is not None:
                    progress(f"scenario {scenario.value} S{sx} {v.value}")
    return out


class ClassScore(NamedTuple):
    """Exact and within-1 accuracy of the frames of one true mark."""

    mark: int
    n: int
    exact: float
    within1: float


def per_class(y_true: ArrayLike, y_pred: ArrayLike) -> list[ClassScore]:
    """Accuracy per true mark (marks that occur in ``y_true``)."""
    yt, yp = np.asarray(y_true), np.asarray(y_pred)
    out = []
    for k in np.unique(yt):
        m = yt == k
        out.append(
            ClassScore(
                int(k), int(m.sum()), exact_accuracy(yt[m], yp[m]), within1_accuracy(yt[m], yp[m])
            )
        )
    return out


def confusion(y_true: ArrayLike, y_pred: ArrayLike, n: int = N_POSITIONS) -> NDArray[np.int64]:
    """Counts (n, n): row = true mark, column = predicted mark (marks 1..n)."""
    c = np.zeros((n, n), dtype=np.int64)
    np.add.at(c, (np.asarray(y_true) - 1, np.asarray(y_pred) - 1), 1)
    return c

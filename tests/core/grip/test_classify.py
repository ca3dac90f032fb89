"""Orientation classifiers: estimator contract, lean predict path, Bayes update, metrics."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from pcrc_nodes.core.grip.classify import (
    OrientationBayes,
    OrientationSVM,
    circular_distance,
    exact_accuracy,
    select_svm,
    within1_accuracy,
)
from pcrc_nodes.core.grip.dataset import make_study, sample_per_position


@parametrize_with_checks(
    [
        OrientationSVM(),
        OrientationSVM(pca=True),
        OrientationBayes(),
        OrientationBayes(likelihood="gaussian", pca=True),
    ]
)
def test_sklearn_contract(estimator, check):  # type: ignore[no-untyped-def]
    """Each classifier passes scikit-learn's estimator checks."""
    check(estimator)


@pytest.fixture(scope="module")
def small() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two subjects' LF (train) and subject 1's LR (test), 40 frames a grasp."""
    study = make_study(2, seed=3, frames=40)
    tr = sample_per_position(study.lf_of([1, 2]), 40, np.random.default_rng(0))
    te = study.lr[1]
    return tr.X.astype(float), tr.y, tr.grasp, te.X.astype(float), te.y


@pytest.mark.parametrize("pca", [False, True])
def test_svm_lean_path_matches_libsvm(small, pca):  # type: ignore[no-untyped-def]
    """The compiled predict path gives SVC(break_ties=True)'s labels, batch and single-frame."""
    X, y, _, Xt, _ = small
    m = OrientationSVM(pca=pca).fit(X, y)
    m.svc_.break_ties = True
    ref = m.classes_[m.svc_.predict(m._project(Xt))]
    assert np.array_equal(m.predict(Xt), ref)
    assert np.array_equal(m.predict_fast(Xt), ref)
    single = np.array([m.predict_fast(Xt[i : i + 1])[0] for i in range(0, len(Xt), 13)])
    assert np.array_equal(single, ref[::13])
    assert np.allclose(m.predict_proba(Xt[:5]).sum(axis=1), 1.0)


def test_pca_keeps_95_percent_with_fewer_inputs(small):  # type: ignore[no-untyped-def]
    """PCA keeps 95 % of the variance with far fewer than 160 inputs and fewer SVs."""
    X, y, _, _, _ = small
    raw = OrientationSVM().fit(X, y)
    pca = OrientationSVM(pca=True).fit(X, y)
    assert raw.n_components_ == 160
    assert pca.n_components_ < 60
    assert pca.pca_.explained_variance_ratio_.sum() >= 0.95
    assert pca.n_support_vectors_ <= raw.n_support_vectors_


def test_bayes_recursive_update(small):  # type: ignore[no-untyped-def]
    """(3.1): phi stays a distribution, sharpens with repeated evidence, never hits zero."""
    X, y, _, Xt, _ = small
    m = OrientationBayes().fit(X, y)
    phi = m.prior()
    assert np.allclose(phi, 1 / 17)
    x = X[y == 5][0]
    for _ in range(3):
        phi = m.update(phi, x)
        assert phi.sum() == pytest.approx(1.0)
        assert phi.min() >= m.floor / (1 + 17 * m.floor)
    assert m.classes_[np.argmax(phi)] == 5
    seq = m.predict_sequence(Xt[:50])
    assert seq.shape == (50,)


def test_select_svm_uses_training_groups(small):  # type: ignore[no-untyped-def]
    """Grouped CV picks C and gamma from the grid and refits on all training data."""
    X, y, groups, _, _ = small
    m, best = select_svm(X, y, groups, pca=True, C_grid=(1.0, 10.0), gamma_scale=(1.0,), n_jobs=1)
    assert best["C"] in (1.0, 10.0)
    assert best["gamma_scale"] == 1.0
    assert m.n_features_in_ == 160


def test_circular_metrics():
    """Within-1 wraps: 17 touches 16 and 1; 15 vs 17 is two steps."""
    assert list(circular_distance([17, 17, 17, 1, 8], [16, 1, 15, 16, 8])) == [1, 1, 2, 2, 0]
    assert within1_accuracy([17, 17, 17], [16, 1, 15]) == pytest.approx(2 / 3)
    assert exact_accuracy([1, 2, 3], [1, 2, 4]) == pytest.approx(2 / 3)

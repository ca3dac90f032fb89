"""The thesis's qualitative hand-orientation findings (3.2.3) hold on generated data."""

from __future__ import annotations

import pytest

from pcrc_nodes.core.grip.dataset import make_study
from pcrc_nodes.core.grip.evaluate import Scenario, Summary, Variant, evaluate, summarise


@pytest.fixture(scope="module")
def table() -> dict[tuple[Scenario, Variant], Summary]:
    """Both scenarios, four variants, test subjects 1-4 of 8, 30 frames a grasp (small, fast)."""
    study = make_study(8, seed=0, frames=30)
    rows = summarise(evaluate(study, subjects=[1, 2, 3, 4], per_position=30, tune=False))
    return {(r.scenario, r.variant): r for r in rows}


@pytest.mark.slow  # trains every classifier on every scenario
@pytest.mark.parametrize("sc", list(Scenario))
def test_svm_beats_bayes(table, sc):  # type: ignore[no-untyped-def]
    """SVM is more accurate than Bayesian inference, exact and within 1, with or without PCA."""
    for svm, bayes in ((Variant.SVM, Variant.BAYES), (Variant.SVM_PCA, Variant.BAYES_PCA)):
        assert table[sc, svm].exact > table[sc, bayes].exact + 0.05
        assert table[sc, svm].within1 > table[sc, bayes].within1


@pytest.mark.parametrize("sc", list(Scenario))
def test_pca_barely_changes_svm_but_shrinks_it(table, sc):  # type: ignore[no-untyped-def]
    """PCA changes SVM accuracy by a few points at most, with far fewer inputs and SVs."""
    raw, pca = table[sc, Variant.SVM], table[sc, Variant.SVM_PCA]
    assert abs(raw.exact - pca.exact) < 0.05
    assert abs(raw.within1 - pca.within1) < 0.03
    assert pca.n_inputs < raw.n_inputs / 2
    assert pca.n_support < raw.n_support


def test_within1_far_above_exact(table):  # type: ignore[no-untyped-def]
    """Most exact misses are the adjacent mark."""
    for r in table.values():
        assert r.within1 > r.exact + 0.2


def test_scenario2_below_scenario1(table):  # type: ignore[no-untyped-def]
    """Other subjects' training data identifies the hand less well (SVMs, and on average)."""
    for v in (Variant.SVM, Variant.SVM_PCA):
        assert table[Scenario.S2, v].exact < table[Scenario.S1, v].exact
    s1 = sum(table[Scenario.S1, v].exact for v in Variant)
    s2 = sum(table[Scenario.S2, v].exact for v in Variant)
    assert s2 < s1

"""AggregatorCore: levels joined by tick, confidence once every component reported, late and
stray levels counted."""

from __future__ import annotations

from pathlib import Path

import pytest

from pcrc_nodes.core.chain.aggregator import AggregatorCore
from pcrc_nodes.core.model.casestudy import load_case_study

C1 = load_case_study(Path(__file__).resolve().parents[3] / "config" / "anbot_grit_blasting.yaml")
T = 100_000_000


def _core() -> AggregatorCore:
    return AggregatorCore(C1.confidence_model(), C1.components)


def test_a_tick_completes_when_every_component_reported() -> None:
    """Step by step: nothing until the fourth level of tick T, then C1 (4.38)."""
    a = _core()
    assert a.performance(T, ("w",), (1.0,)) is None  # 1 of 4
    assert a.performance(T, ("theta",), (0.5,)) is None  # 2 of 4
    assert a.performance(T, ("p",), (1.0,)) is None  # 3 of 4
    c = a.performance(T, ("F",), (1.0,))  # 4 of 4: confidence
    assert c is not None and c.stamp_ns == T
    confidence = c.C
    assert confidence == pytest.approx(1.0 * (0.3 + 0.7 * (0.4 * 0.5 + 0.4 + 0.2)))
    assert c.phi == (1.0, 0.5, 1.0, 1.0)


def test_late_duplicate_unknown_and_out_of_range_are_counted() -> None:
    """Each bad level has its reason; an older incomplete tick is dropped when a newer
    completes."""
    a = _core()
    a.performance(T, ("w",), (1.0,))  # tick T stays incomplete
    for n in C1.components:
        a.performance(2 * T, (n,), (1.0,))  # tick 2T completes: T is dropped
    assert a.performance(2 * T, ("w",), (1.0,)) is None  # late_or_repeated
    assert a.performance(3 * T, ("w",), (1.0,)) is None
    assert a.performance(3 * T, ("w",), (0.9,)) is None  # duplicate
    assert a.performance(3 * T, ("x",), (1.0,)) is None  # unknown_component
    assert a.performance(3 * T, ("p",), (1.5,)) is None  # out_of_range
    assert dict(a.health.rejected) == {
        "tick.incomplete": 1,
        "performance.late_or_repeated": 1,
        "performance.duplicate": 1,
        "performance.unknown_component": 1,
        "performance.out_of_range": 1,
    }

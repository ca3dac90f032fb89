"""Invariants of the grip core, property-tested."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.grip.classify import OrientationBayes, circular_distance
from pcrc_nodes.core.grip.dataset import make_study
from pcrc_nodes.core.grip.sensor import Grasp, Hand, Sensor, nearest_mark

marks = st.integers(1, 17)
_STUDY = make_study(1, seed=1, frames=10)
_BAYES = OrientationBayes().fit(_STUDY.lf[1].X.astype(float), _STUDY.lf[1].y)


@given(marks, marks)
def test_circular_distance_is_a_ring_metric(a: int, b: int) -> None:
    """Symmetric, zero only on the diagonal, at most 8 steps on a ring of 17."""
    d = int(circular_distance(a, b))
    assert d == int(circular_distance(b, a))
    assert 0 <= d <= 8
    assert (d == 0) == (a == b)


@given(st.floats(-100.0, 100.0, allow_nan=False))
def test_nearest_mark_is_within_half_a_pitch(u: float) -> None:
    """The nearest mark is at most half a mark away, around the ring."""
    k = int(nearest_mark(u))
    assert 1 <= k <= 17
    d = abs((u - (k - 1) + 8.5) % 17 - 8.5)
    assert d <= 0.5 + 1e-9


@settings(max_examples=50, deadline=None)
@given(st.integers(0, len(_STUDY.lr[1].X) - 1), st.integers(1, 5))
def test_bayes_update_keeps_a_distribution(row: int, steps: int) -> None:
    """(3.1) keeps phi a probability vector above the floor, whatever the frames."""
    phi = _BAYES.prior()
    for _ in range(steps):
        phi = _BAYES.update(phi, _STUDY.lr[1].X[row].astype(float))
    assert abs(phi.sum() - 1.0) < 1e-9
    assert phi.min() > 0.0


@settings(max_examples=30, deadline=None)
@given(st.floats(0.0, 16.99), st.floats(0.0, 30.0), st.integers(0, 2**16))
def test_frames_are_valid_readings(u: float, force: float, seed: int) -> None:
    """Any orientation and force gives integer cells in 0..127."""
    f = Sensor(0).frames(Hand(185, 86), Grasp(u), np.full(3, force), np.random.default_rng(seed))
    assert f.dtype == np.uint8 and f.shape == (3, 10, 16) and int(f.max()) <= 127

"""TMMAS sensor model and data-set protocol (SPEC 1.1-1.2)."""

from __future__ import annotations

import numpy as np

from pcrc_nodes.core.grip.dataset import make_study, make_subjects, record_lf, record_lr
from pcrc_nodes.core.grip.sensor import (
    COLS,
    GRASP_LEVEL,
    ROWS,
    Grasp,
    Hand,
    Sensor,
    force_profile,
    grasp_cells,
    nearest_mark,
)


def test_unloaded_bar_bias():
    """Wrapping bias: every cell below 25, the bare bar sums to under 800 (about 5 a cell)."""
    s = Sensor(0)
    frames = s.unloaded(200, np.random.default_rng(0))
    assert frames.shape == (200, ROWS, COLS)
    assert frames.dtype == np.uint8
    assert frames.max() < GRASP_LEVEL
    sums = frames.reshape(200, -1).sum(axis=1)
    assert sums.max() < 800
    assert 3.5 < sums.mean() / 160 < 5.5


def test_grasp_rises_then_relaxes_with_few_cells_over_25():
    """At grasp the sum rises, then relaxes slightly; fewer than 17 cells exceed 25."""
    s = Sensor(0)
    rng = np.random.default_rng(1)
    counts, relaxed = [], []
    for subject in make_subjects(10, seed=0):
        t = np.arange(250) / 50.0
        force = force_profile(t, onset=0.5, overshoot=0.2)
        fr = s.frames(subject.hand, Grasp.random(rng, rng.uniform(0, 17)), force, rng)
        total = fr.reshape(len(fr), -1).sum(axis=1)
        assert total[:20].max() < 800 < total[60]
        peak = total[40:60].mean()
        relaxed.append(total[-50:].mean() < peak)
        counts.append(np.median(grasp_cells(fr[-100:])))
    assert np.mean(relaxed) >= 0.8
    assert np.median(counts) < 17


def test_saturation_and_quantisation():
    """Values are integers 0..127; a crushing grip saturates at 127."""
    s = Sensor(0)
    hand = Hand(length_mm=185, width_mm=86)
    fr = s.frames(hand, Grasp(orientation=3.0), np.full(10, 20.0), np.random.default_rng(0))
    assert fr.max() == 127
    assert fr.min() >= 0


def test_hands_within_thesis_range():
    """Hand length 167-202 mm, width 77-94 mm."""
    for sub in make_subjects(50, seed=1):
        assert 167 <= sub.hand.length_mm <= 202
        assert 77 <= sub.hand.width_mm <= 94


def test_nearest_mark_is_circular():
    """Mark 17 sits between 16 and 1: u = 16.4 -> 17, u = 16.6 -> 1."""
    assert list(nearest_mark(np.array([0.0, 0.4, 15.6, 16.0, 16.4, 16.6]))) == [1, 1, 17, 17, 17, 1]


def test_protocol_sizes_and_labels():
    """LF: 3 regrasps x 17 marks x frames; LR labels are the nearest mark (within alignment)."""
    s = Sensor(0)
    sub = make_subjects(1, seed=0)[0]
    lf = record_lf(s, sub, frames=20)
    assert lf.X.shape == (3 * 17 * 20, 160)
    assert sorted(set(lf.y.tolist())) == list(range(1, 18))
    assert len(set(lf.grasp.tolist())) == 51
    lr = record_lr(s, sub, grasps=17, frames=20)
    d = np.abs(nearest_mark(lr.position) - lr.y) % 17
    assert np.all(np.minimum(d, 17 - d) <= 1)


def test_study_is_seeded():
    """Same seed, same frames; another seed, other frames."""
    a = make_study(2, seed=5, frames=10)
    b = make_study(2, seed=5, frames=10)
    c = make_study(2, seed=6, frames=10)
    assert np.array_equal(a.lr[2].X, b.lr[2].X)
    assert not np.array_equal(a.lr[2].X, c.lr[2].X)

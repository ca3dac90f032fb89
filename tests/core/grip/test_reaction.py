"""Jexo simulator (3.2-3.4) and grip-reaction detection (SPEC 1.3)."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.grip.reaction import ReactionDetector, detect, evaluate_sessions
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.guidance import PATH_A, guidance_force
from pcrc_nodes.core.jexo.params import JexoParams
from pcrc_nodes.core.jexo.plant import simulate


def test_guidance_force_is_5n_on_the_path():
    """On the path D = 0 and |F_R| = K_T = 5 N, toward the next corner; off it K_N D pulls back."""
    params = JexoParams()
    fr, D = guidance_force(np.array([0.3, 0.0]), PATH_A, params, standoff=params.standoff)
    assert np.allclose(D, 0.0)
    assert np.linalg.norm(fr) == pytest.approx(5.0)
    assert fr[0] == pytest.approx(5.0)  # clockwise: along +x to corner (1, 0)
    fr, D = guidance_force(np.array([0.3, 0.02]), PATH_A, params, standoff=params.standoff + 0.01)
    assert np.allclose(D, [0.0, -0.02])
    assert fr[1] == pytest.approx(params.k_n * -0.02 + params.k_t * -0.02 / np.hypot(0.7, 0.02))
    assert fr[2] == pytest.approx(params.k_p * -0.01)  # (3.4)


def test_session_is_seeded_and_grip_rises_at_events():
    """Same seed, same session; F_G rises several-fold after each event."""
    a = simulate(3, duration=20.0)
    b = simulate(3, duration=20.0)
    assert np.array_equal(a.f_g, b.f_g) and a.events == b.events
    assert a.frames.shape == (1000, 10, 16)
    for e in a.events:
        pre = a.f_g[(a.t_grip > e.t - 1.0) & (a.t_grip < e.t)].mean()
        post = a.f_g[(a.t_grip > e.t) & (a.t_grip < e.t + 1.2)].max()
        assert post > 2.0 * pre


def _streams(grip_onset: float, force_onset: float) -> tuple[np.ndarray, ...]:
    tg = np.arange(0, 8, 0.02)
    g = 100.0 + 600.0 * np.clip((tg - grip_onset) / 0.1, 0, 1) * np.exp(
        -np.maximum(tg - grip_onset - 0.3, 0) / 0.8
    )
    th = np.arange(0, 8, 0.01)
    h = np.zeros((len(th), 3))
    h[:, 0] = 3.0 + 20.0 * np.clip((th - force_onset) / 0.15, 0, 1)
    return tg, g, th, h


@pytest.mark.parametrize(
    ("grip", "force", "kind"),
    [(4.0, 4.2, EventKind.UNEXPECTED), (4.3, 4.0, EventKind.HUMAN)],
)
def test_lead_decides_the_kind(grip, force, kind):  # type: ignore[no-untyped-def]
    """Grip first: unexpected robot behaviour; force first: human-initiated."""
    events = detect(*_streams(grip, force))
    assert len(events) == 1
    e = events[0]
    assert e.kind is kind
    assert e.lead_s == pytest.approx(force - grip, abs=0.05)
    assert e.increase_pct == pytest.approx(600.0, rel=0.1)


def test_small_grip_changes_are_not_events():
    """A 40 % squeeze is an adjustment, not a reaction."""
    tg = np.arange(0, 8, 0.02)
    g = 100.0 + 40.0 * np.exp(-0.5 * ((tg - 4.0) / 0.3) ** 2)
    assert detect(tg, g, tg, np.zeros((len(tg), 3))) == []


def test_detector_rejects_bad_samples():
    """Stamps must increase; NaN is refused."""
    d = ReactionDetector()
    d.push_grip(1.0, 10.0)
    with pytest.raises(ValueError, match="increase"):
        d.push_grip(1.0, 10.0)
    with pytest.raises(ValueError, match="F_G"):
        d.push_grip(2.0, float("nan"))
    with pytest.raises(ValueError, match="F_H"):
        d.push_force(2.0, (0.0, float("nan"), 0.0))


def test_precision_recall_on_seeded_sessions():
    """8 mixed sessions of 40 s: pinned counts (P 35/39, R 35/40), leads near +200 / -300 ms."""
    sc, found, _ = evaluate_sessions(range(8), duration=40.0)
    assert (sc.n_true, sc.n_detected, sc.matched, sc.correct) == (40, 39, 39, 35)
    assert sc.precision == pytest.approx(35 / 39)
    assert sc.recall == pytest.approx(35 / 40)
    assert 150 < sc.lead_unexpected_ms < 300
    assert -350 < sc.lead_human_ms < -200
    inc = {k: np.mean([e.increase_pct for e in found if e.kind is k]) for k in EventKind}
    assert inc[EventKind.UNEXPECTED] > inc[EventKind.HUMAN]

"""Grasp state, grip signals and the C1 + grip case study (extension beyond the thesis)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.grip.reaction import ReactionEvent
from pcrc_nodes.core.grip.sensor import Grasp, Hand, Sensor, force_profile
from pcrc_nodes.core.grip.signal import GraspDetector, GripSignals
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline

CONFIG = Path(__file__).resolve().parents[3] / "config"


def test_grasp_detector_on_and_off():
    """Off while unloaded, on after the grasp onset, off again after the release."""
    s = Sensor(0)
    t = np.arange(300) / 50.0
    force = force_profile(t, onset=1.0, release=4.0)
    frames = s.frames(Hand(185, 86), Grasp(5.0), force, np.random.default_rng(0))
    det = GraspDetector()
    state = np.array([det.update(f, float(s.bias.sum())) for f in frames])
    assert not state[:50].any()
    assert state[80:190].all()
    assert not state[230:].any()


def _event(t: float, kind: EventKind) -> ReactionEvent:
    return ReactionEvent(t, t + 0.2, kind, 0.2, 500.0, 100.0, 600.0)


def test_reflex_rate_counts_unexpected_only():
    """Only reactions to unexpected robot behaviour raise the rate; old ones age out."""
    g = GripSignals(window_s=60.0)
    for t in (1.0, 2.0, 3.0):
        g.add_event(_event(t, EventKind.UNEXPECTED))
    g.add_event(_event(4.0, EventKind.HUMAN))
    assert g.values(10.0).reflex_rate == pytest.approx(3.0)
    assert g.values(62.5).reflex_rate == pytest.approx(1.0)


def test_grasp_lost_needs_switch_and_time():
    """grasp_lost only while Bm is held and the hand has been off for 0.3 s."""
    g = GripSignals(lost_after_s=0.3)
    g.set_grasp(0.0, True)
    g.set_switch(True)
    g.set_grasp(1.0, False)
    assert g.values(1.2).grasp_lost == 0.0
    assert g.values(1.31).grasp_lost == 1.0
    g.set_switch(False)
    assert g.values(1.5).grasp_lost == 0.0


def test_case_study_loads_and_keeps_c1():
    """The grip config loads; w, theta, p and F are C1's components unchanged."""
    grip = load_case_study(CONFIG / "anbot_grit_blasting_grip.yaml")
    c1 = load_case_study(CONFIG / "anbot_grit_blasting.yaml")
    for name in ("w", "theta", "p", "F"):
        assert grip.components[name] == c1.components[name]
    assert grip.critical == ("w",)
    assert sum(grip.confidence.weights.values()) == pytest.approx(1.0)
    assert grip.component_signals("grip") == {"bm", "reflex_rate", "grasp_lost"}


def _run(reflex_rate: float, grasp_lost: float, seconds: float = 20.0) -> dict[str, float]:
    pipe = Pipeline(load_case_study(CONFIG / "anbot_grit_blasting_grip.yaml"))
    sig = {
        "manipulability": 0.2,
        "force": 20.0,
        "blasting_angle": 60.0,
        "path_variation": 5.0,
        "bm": 1.0,
        "bb": 1.0,
        "reflex_rate": reflex_rate,
        "grasp_lost": grasp_lost,
    }
    r = None
    for k in range(round(seconds / 0.1) + 1):
        r = pipe.step(k * 0.1, sig)
    assert r is not None
    return dict(r.phi)


def test_grip_component_drains_on_reflexes_and_lost_grasp():
    """Calm grip keeps phi_grip at 1; 3 reflexes a minute drain it; a lost grasp empties it."""
    assert _run(0.0, 0.0)["grip"] == pytest.approx(1.0)
    assert _run(0.0, 0.0)["w"] == pytest.approx(1.0)
    assert _run(3.0, 0.0)["grip"] < 0.2
    assert _run(0.0, 1.0, seconds=1.5)["grip"] < 0.2

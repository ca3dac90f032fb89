"""Teleoperated maze simulator: the model signals of an expert and a novice."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline, summarise
from pcrc_nodes.core.sim import maze

C3 = Path(__file__).resolve().parents[3] / "config" / "teleop_maze.yaml"


def _run(name: str) -> tuple[np.ndarray, list[dict[str, float]], list[float], dict[str, float]]:
    sc = maze.simulate(name, 0)
    times, rows = maze.maze_signals(sc)
    pipe = Pipeline(load_case_study(C3))
    res = [pipe.step(float(t), r) for t, r in zip(times, rows, strict=True)]
    s = summarise(res)
    return times, [dict(r) for r in rows], [r.state.C for r in res], dict(s.min_phi)


def test_signals_track_is_50_hz_with_the_c3_inputs() -> None:
    """One 50 Hz track carrying exactly the C3 signals."""
    sc = maze.simulate("expert", 0)
    tr = sc.tracks["signals"]
    assert tr.rate == pytest.approx(50.0)
    assert set(tr.values) == set(load_case_study(C3).signals)


def test_expert_beats_the_expert_times_and_keeps_full_confidence() -> None:
    """The expert finishes each section inside 8 s and 16.5 s and is never penalised."""
    _, rows, C, min_phi = _run("expert")
    t1 = max(r["section_time"] for r in rows if r["section"] == 1)
    t2 = max(r["section_time"] for r in rows if r["section"] == 2)
    assert t1 < maze.EXPERT_TIMES[0]
    assert t2 < maze.EXPERT_TIMES[1]
    assert min_phi == {"D": 1.0, "f": 1.0, "p": 1.0}
    assert min(C) == 1.0


def test_novice_is_slow_hits_walls_and_loses_confidence() -> None:
    """The novice overruns both expert times, pushes into the walls, and C3 falls."""
    _, rows, C, min_phi = _run("novice")
    assert max(r["section_time"] for r in rows if r["section"] == 1) > maze.EXPERT_TIMES[0]
    assert max(r["section_time"] for r in rows if r["section"] == 2) > maze.EXPERT_TIMES[1]
    assert max(r["feedback_force"] for r in rows) > 6.0
    assert min_phi["p"] < 1.0
    assert min_phi["f"] < 1.0
    assert min(C) < 0.8


def test_outside_the_environment_nothing_is_observed() -> None:
    """Before entering and after leaving, error and force are 0."""
    _, rows, _, _ = _run("expert")
    outside = [r for r in rows if not r["in_environment"]]
    assert outside
    assert all(r["control_error"] == 0.0 and r["feedback_force"] == 0.0 for r in outside)

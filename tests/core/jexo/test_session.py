"""The exoskeleton cell closed in one process: handovers, resumption and bad grip input."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.session import outcomes, run_session, summarise
from pcrc_nodes.core.model.control import Authority

#: Stated bound: the handover comes before the human pushes this hard against the guidance.
OPPOSING_BOUND_N = 20.0


@pytest.fixture(scope="module")
def mixed() -> list:  # type: ignore[type-arg]
    """Three seeded 60 s mixed sessions, gated by the cell."""
    return [run_session("mixed", seed, 60.0) for seed in (11, 12, 13)]


@pytest.mark.slow  # seeded sessions of the whole Jexo cell
def test_detections_hand_over_within_one_tick_and_before_the_bound(mixed: list) -> None:  # type: ignore[type-arg]
    """Every correctly detected event hands over at its report tick; the guidance pushes at
    most one tick after a human-started change is reported, and the human's push against it
    stays under the bound."""
    rows = [o for lg in mixed for o in outcomes(lg) if o.detected is o.truth.kind]
    assert len(rows) >= 15
    for o in rows:
        assert o.handover_s is not None and o.reported_s is not None
        assert o.handover_s - o.reported_s <= 0.01 + 1e-9
        assert o.pushes_after <= 1
        if o.truth.kind is EventKind.HUMAN:
            assert o.opposing_max_n < OPPOSING_BOUND_N
    by = {s.kind: s for s in summarise(mixed)}
    assert by[EventKind.HUMAN].recall >= 0.8 and by[EventKind.UNEXPECTED].recall >= 0.8


def test_without_the_cell_the_guidance_keeps_pushing() -> None:
    """The ungated baseline (guide always on) pushes through the whole hold after a report."""
    lg = run_session("path_change", 11, 30.0, gated=False)
    pushed = [o.pushes_after for o in outcomes(lg) if o.detected is EventKind.HUMAN]
    assert pushed and min(pushed) > 50


def test_guidance_resumes_on_the_path_the_human_chose(mixed: list) -> None:  # type: ignore[type-arg]
    """A1 after A2's yield: the guide locks the path nearest the settled point; in these
    sessions that is the path the human chose in all but at most one resume (the simulated
    human can still sit on the old loop's edge when the hold ends)."""
    from pcrc_nodes.core.jexo.controller import Guide

    checked, chose = 0, 0
    for lg in mixed:
        g = Guide(lg.sim.params)
        yielded = False
        for i in range(1, len(lg.t)):
            r = lg.reason[i]
            yielded = (yielded or r.startswith("A2")) and not r.startswith("A3")
            if yielded and r.startswith("A1: resume"):
                yielded = False
                assert lg.guide_path[i] == g.nearest(lg.point[i - 1])  # the rule
                chose += lg.guide_path[i] == lg.intended_path[i]
                checked += 1
    print(f"resumes after A2: {checked}, on the human's path: {chose}")
    assert checked >= 5 and chose >= checked - 1


def _dead(t: float, f: NDArray[np.uint8]) -> NDArray[np.uint8] | None:
    return np.zeros_like(f) if t >= 20.0 else f


def _saturated(t: float, f: NDArray[np.uint8]) -> NDArray[np.uint8] | None:
    if t < 20.0:
        return f
    g = f.copy()
    g.reshape(-1)[:60] = 127
    return g


def _stopped(t: float, f: NDArray[np.uint8]) -> NDArray[np.uint8] | None:
    return None if t >= 20.0 else f


@pytest.mark.parametrize(
    ("fault", "within_s"), [(_dead, 0.52), (_saturated, 0.22), (_stopped, 0.12)]
)
def test_bad_grip_input_goes_safe_and_hands_nothing_over(fault, within_s: float) -> None:  # type: ignore[no-untyped-def]
    """A4 live: from 20 s the grip input is dead / saturated / stopped; within the budget the
    authority is HUMAN (no guidance) for good, and no detection is acted on after it."""
    lg = run_session("mixed", 14, 30.0, fault=fault)
    t = np.asarray(lg.t)
    after = t > 20.0 + within_s
    assert all(a is Authority.HUMAN for a, x in zip(lg.authority, after, strict=True) if x)
    assert all(np.allclose(f, 0.0) for f, x in zip(lg.f_r, after, strict=True) if x)
    assert any(a is Authority.ROBOT for a, x in zip(lg.authority, t < 20.0, strict=True) if x)
    assert not any(r.startswith(("A2", "A3")) for r, x in zip(lg.reason, after, strict=True) if x)

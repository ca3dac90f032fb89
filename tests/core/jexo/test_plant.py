"""The closed-loop Jexo simulator: physics, scenarios, transparency and determinism."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.jexo.controller import Guide
from pcrc_nodes.core.jexo.guidance import PATHS, guidance_force
from pcrc_nodes.core.jexo.plant import SCENARIOS, JexoSim
from pcrc_nodes.core.jexo.pointing import JOINT_NAMES


def _run(sim: JexoSim, active: bool = True) -> list:  # type: ignore[type-arg]
    g = Guide(sim.params, sim.paths)
    return [sim.step(g.command(sim.p, sim.standoff, active)) for _ in range(sim.n_steps)]


def test_guidance_is_five_newton_on_the_path() -> None:
    """On the path D = 0, so |F_R| in the wall plane is K_T = 5 N (eqs 3.2-3.4)."""
    sim = JexoSim("guided", 0, duration=8.0)
    fr = Guide(sim.params).command(np.array([0.5, 0.0]), sim.params.standoff, True)
    assert fr is not None
    assert np.linalg.norm(fr[:2]) == pytest.approx(5.0)
    _, d = guidance_force(np.array([0.5, 0.0]), PATHS[0], sim.params)
    assert np.allclose(d, 0.0)


def test_scenarios_draw_their_kinds_and_are_seeded() -> None:
    """Each scenario injects only its kinds (disturbances as they start, guided throughout
    here); one seed gives one session."""
    for name, kinds in SCENARIOS.items():
        sim = JexoSim(name, 3, duration=16.0)
        _run(sim)
        assert {e.kind for e in sim.events} <= set(kinds)
        assert bool(sim.events) == bool(kinds)
    a, b = JexoSim("mixed", 5, duration=20.0), JexoSim("mixed", 5, duration=20.0)
    ra, rb = _run(a), _run(b)
    assert np.array_equal(a.frames, b.frames)
    assert np.allclose([s.point for s in ra], [s.point for s in rb])
    with pytest.raises(ValueError, match="scenario 'nope'"):
        JexoSim("nope", 0)


def test_guided_session_stays_on_the_path() -> None:
    """With guidance and no events the laser point stays within 8 cm of loop A (corners overshoot)."""
    sim = JexoSim("guided", 1, duration=20.0)
    steps = _run(sim)
    d = [np.linalg.norm(guidance_force(s.point, PATHS[0], sim.params)[1]) for s in steps]
    assert max(d) < 0.08
    assert all(s.actuated for s in steps)
    assert len(steps[0].joints) == len(JOINT_NAMES)


def test_a_stop_is_transparent_and_cuts_the_disturbance() -> None:
    """A stop (None) applies no F_R and no injected disturbance; actuated steps apply both."""
    sim = JexoSim("disturbance", 2, duration=20.0)
    d0 = sim._dist[0].start  # scheduled; guided throughout it starts then
    g = Guide(sim.params)
    for _ in range(round((d0 + 0.05) / sim.params.dt)):
        st = sim.step(g.command(sim.p, sim.standoff, True))
    assert st.actuated and np.linalg.norm(st.f_dist) >= 25.0  # inside the disturbance
    st = sim.step(None)
    assert not st.actuated
    assert np.allclose(st.f_r, 0.0) and np.allclose(st.f_dist, 0.0)


def test_guidance_opposes_a_path_change_and_the_human_pushes_harder() -> None:
    """Guided throughout, a human-started change meets resistance (opposing force > 0);
    transparent throughout, it meets none."""
    guided = _run(JexoSim("path_change", 4, duration=15.0), active=True)
    free = _run(JexoSim("path_change", 4, duration=15.0), active=False)
    assert max(s.opposing_n for s in guided) > 5.0
    assert max(s.opposing_n for s in free) == 0.0
    assert {s.intended_path for s in free} == {0, 1}  # the human reached the other loop


def test_grip_frames_follow_the_injected_onsets() -> None:
    """The tared grip sum rises after each injected grip onset, 50 Hz frames on the step grid."""
    sim = JexoSim("mixed", 6, duration=30.0)
    _run(sim)
    fg = np.array([sim.f_g(k) for k in range(len(sim.t_grip))])
    for e in sim.events:
        before = fg[(sim.t_grip > e.t_grip - 0.6) & (sim.t_grip < e.t_grip - 0.1)].mean()
        after = fg[(sim.t_grip > e.t_grip) & (sim.t_grip < e.t_grip + 0.4)].max()
        assert after > 1.5 * before
    assert len(sim.grip_due(0.02)) == 1 and len(sim.grip_due(0.01)) == 0
    assert len(sim.events) >= 3


def test_a_disturbance_waits_for_actuation_or_is_dropped() -> None:
    """The exoskeleton misbehaves only while it actuates: transparent throughout, no
    disturbance is injected (none in the truth, none applied); guided from 1 s after a
    scheduled start, it starts then, with its reflex after it."""
    free = JexoSim("disturbance", 2, duration=20.0)
    steps = _run(free, active=False)
    assert free.events == () and all(np.allclose(s.f_dist, 0.0) for s in steps)
    sim = JexoSim("disturbance", 2, duration=20.0)
    s0 = sim._dist[0].start
    g = Guide(sim.params)
    while sim.i * sim.params.dt < s0 + 1.0:
        sim.step(None)
    st = sim.step(g.command(sim.p, sim.standoff, True))
    assert np.linalg.norm(st.f_dist) >= 25.0
    e = sim.events[0]
    assert e.t == pytest.approx(s0 + 1.0, abs=0.011) and e.t_grip > e.t

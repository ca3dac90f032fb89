"""The whole chain for one case study: signals -> phi -> C -> Omega, and the run summary."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.control import Authority, ControlParams, ControlValue
from pcrc_nodes.core.model.pipeline import (
    Pipeline,
    RoleChange,
    TickResult,
    hold_on_grid,
    summarise,
)

CONFIG = Path(__file__).resolve().parents[3] / "config"


def _case(name: str) -> CaseStudy:
    return load_case_study(CONFIG / f"{name}.yaml")


def _c4(t: float, e: float, bm: float = 1.0, bb: float = 1.0) -> dict[str, float]:
    return {"path_error": e, "bm": bm, "bb": bb}


def test_hold_on_grid_ticks_from_first_to_last_sample() -> None:
    """Ticks are t0 + k t_step, from the first sample up to and including the last."""
    times = [2.0, 2.05, 2.33, 2.5]
    ticks = [t for t, _ in hold_on_grid(times, [{"x": float(i)} for i in range(4)], 0.1)]
    assert ticks == pytest.approx([2.0, 2.1, 2.2, 2.3, 2.4, 2.5])


def test_hold_on_grid_holds_latest_sample_at_or_before_tick() -> None:
    """Each tick sees the latest sample stamped at or before it (zero-order hold)."""
    times = [0.0, 0.05, 0.1, 0.27, 0.31]
    rows = [{"x": float(i)} for i in range(len(times))]
    held = [(round(t, 3), r["x"]) for t, r in hold_on_grid(times, rows, 0.1)]
    assert held == [(0.0, 0.0), (0.1, 2.0), (0.2, 2.0), (0.3, 3.0)]


def test_hold_on_grid_counts_sample_on_a_tick_despite_rounding() -> None:
    """A sample stamped 0.3 is at tick 0 + 3 * 0.1 = 0.30000000000000004."""
    rows = [{"x": 0.0}, {"x": 1.0}]
    assert [r["x"] for _, r in hold_on_grid([0.0, 0.3], rows, 0.1)] == [0.0, 0.0, 0.0, 1.0]


def test_hold_on_grid_empty_and_single() -> None:
    """No samples give no ticks; one sample gives one tick."""
    assert list(hold_on_grid([], [], 0.1)) == []
    assert [t for t, _ in hold_on_grid([5.0], [{"x": 1.0}], 0.1)] == [5.0]


def test_pipeline_c4_confidence_is_phi_a() -> None:
    """C4 = phi_a, and Omega comes from ControlValue on that C."""
    pipe = Pipeline(_case("anbot_role_change"))
    cv = ControlValue(_case("anbot_role_change").role_change.params())
    for k in range(40):
        e = 0.1 if 10 <= k < 20 else 0.0
        r = pipe.step(k * 0.1, _c4(k * 0.1, e))
        confidence = r.state.C
        assert confidence == r.phi["a"]
        assert r.state == cv.update(k * 0.1, r.phi["a"])


def test_pipeline_c1_confidence_is_equation_4_38() -> None:
    """C1 through the pipeline equals phi_w (0.3 + 0.7 (0.4 phi_theta + 0.4 phi_p + 0.2 phi_F))."""
    pipe = Pipeline(_case("anbot_grit_blasting"))
    for k in range(60):
        sig = {
            "manipulability": 0.2 - 0.002 * k,
            "force": 40 + k,
            "blasting_angle": 60 + 0.5 * k,
            "path_variation": 30 + k,
            "bm": 1.0,
            "bb": 1.0,
        }
        r = pipe.step(k * 0.1, sig)
        p = r.phi
        expected = p["w"] * (0.3 + 0.7 * (0.4 * p["theta"] + 0.4 * p["p"] + 0.2 * p["F"]))
        confidence = r.state.C
        assert confidence == pytest.approx(expected)
    assert min(r.phi.values()) < 1.0


def test_experiment_1_following_the_path() -> None:
    """Exp. 1: errors within 0.03 m keep phi at 1 and Omega at a constant 100: no role change."""
    pipe = Pipeline(_case("anbot_role_change"))
    res = [pipe.step(k * 0.1, _c4(k * 0.1, 0.03 * abs(math.sin(0.05 * k)))) for k in range(600)]
    assert all(r.phi["a"] == 1.0 for r in res)
    assert all(r.state.Omega == pytest.approx(100.0) for r in res)
    assert summarise(res).changes == ()


def test_drift_hands_control_to_robot_and_back() -> None:
    """A drifting path error with both switches held gives the robot control; a return gives it back."""
    pipe = Pipeline(_case("anbot_role_change"))
    res = []
    for k in range(250):
        t = k * 0.1
        e = 0.0 if t < 3 else (min(0.12, (t - 3) * 0.03) if t < 10 else 0.0)
        res.append(pipe.step(t, _c4(t, e)))
    auth = [r.authority for r in res]
    assert auth[0] is Authority.HUMAN
    s = summarise(res)
    assert [c.to for c in s.changes] == [Authority.ROBOT, Authority.HUMAN]
    to_robot, to_human = (c.t for c in s.changes)
    assert 3.0 < to_robot < 10.0 < to_human
    assert auth[-1] is Authority.HUMAN
    assert s.min_confidence == 0.0
    assert s.robot_time == pytest.approx(to_human - to_robot)


def test_released_switch_freezes_phi() -> None:
    """With Bm released, a large path error changes nothing (G = Bm Bb = 0)."""
    pipe = Pipeline(_case("anbot_role_change"))
    res = [pipe.step(k * 0.1, _c4(k * 0.1, 0.2, bm=0.0)) for k in range(50)]
    assert all(r.phi["a"] == 1.0 for r in res)
    assert all(r.authority is Authority.HUMAN for r in res)


def test_c2_impact_empties_in_one_step() -> None:
    """C2: one triggered impact empties phi_i in one step and C drops to 0 (no reward after)."""
    pipe = Pipeline(_case("smart_hoist"))
    quiet = {
        "velocity": 0.5,
        "acceleration": 0.2,
        "handle_force": 5.0,
        "distance_left": 1.0,
        "distance_right": 1.0,
        "impact": 0.0,
    }
    pipe.step(0.0, quiet)
    confidence = pipe.step(0.1, quiet).state.C
    assert confidence == pytest.approx(1.0)
    r = pipe.step(0.2, {**quiet, "impact": 1.0})
    assert r.phi["i"] == 0.0
    assert r.state.C == 0.0
    for k in range(3, 50):
        r = pipe.step(k * 0.1, quiet)
    assert r.phi["i"] == 0.0
    assert r.authority is Authority.ROBOT


def test_c2_delta_enabled_only_with_handle_force() -> None:
    """C2 delta flows only while handle_force > 1.0."""
    pipe = Pipeline(_case("smart_hoist"))
    sig = {
        "velocity": 0.0,
        "acceleration": 0.0,
        "handle_force": 0.5,
        "distance_left": 0.0,
        "distance_right": 0.0,
        "impact": 0.0,
    }
    for k in range(10):
        r = pipe.step(k * 0.1, sig)
    assert r.phi["delta"] == 1.0
    r = pipe.step(1.0, {**sig, "handle_force": 2.0})
    assert r.phi["delta"] == pytest.approx(1.0 + 0.01 - 2 * 0.05 / (1 + math.exp(-11.78 * 0.25)))


def test_c3_one_shot_on_entering_section_two() -> None:
    """C3: slow progress drains phi_p 0.005 a step; entering section 2 pays 0.6 once."""
    pipe = Pipeline(_case("teleop_maze"))
    base = {"control_error": 0.0, "feedback_force": 0.0, "in_environment": 1.0}
    r = pipe.step(0.0, {**base, "section": 1, "section_time": 0.0})
    for k in range(1, 251):  # 25 s in section 1: 17 s (170 steps) over the expert's 8 s
        r = pipe.step(k * 0.1, {**base, "section": 1, "section_time": k * 0.1})
    assert r.phi["p"] == pytest.approx(1.0 - 0.005 * 170)
    r = pipe.step(25.1, {**base, "section": 2, "section_time": 0.0})
    assert r.phi["p"] == pytest.approx(1.0 - 0.005 * 170 + 0.6)
    r = pipe.step(25.2, {**base, "section": 2, "section_time": 0.1})
    assert r.phi["p"] == pytest.approx(1.0 - 0.005 * 170 + 0.6)
    confidence = r.state.C
    assert confidence == pytest.approx(0.5 + 0.3 + 0.2 * r.phi["p"])


def test_reset_replays_identically() -> None:
    """After reset() the same input gives the same results."""
    pipe = Pipeline(_case("anbot_role_change"))

    def run() -> list[TickResult]:
        return [pipe.step(k * 0.1, _c4(k * 0.1, 0.001 * k)) for k in range(120)]

    first = run()
    pipe.reset()
    assert run() == first


def test_missing_signal_is_a_key_error() -> None:
    """Stepping without a signal the case study reads raises KeyError."""
    with pytest.raises(KeyError):
        Pipeline(_case("anbot_role_change")).step(0.0, {"path_error": 0.0, "bm": 1.0})


# --- summary ---


def _tick(t: float, omega: float, c: float) -> TickResult:
    from pcrc_nodes.core.model.control import ControlState

    state = ControlState(t, c, c, 0.0, 0.0, 0.0, 0.0, omega, omega)
    return TickResult(t=t, phi={"a": c}, state=state)


def test_summary_by_hand() -> None:
    """Duration, minimum confidence, each role change with its time, time under robot control."""
    res = [
        _tick(10.0, 50, 1.0),
        _tick(10.1, -5, 0.6),
        _tick(10.2, -9, 0.4),
        _tick(10.3, 1, 0.7),
        _tick(10.4, -1, 0.65),
    ]
    s = summarise(res)
    assert s.duration == pytest.approx(0.4)
    assert s.min_confidence == 0.4
    assert s.initial_authority is Authority.HUMAN
    assert s.changes == (
        RoleChange(10.1, Authority.ROBOT),
        RoleChange(10.3, Authority.HUMAN),
        RoleChange(10.4, Authority.ROBOT),
    )
    assert s.robot_time == pytest.approx(0.2)
    assert s.min_phi == {"a": 0.4}


def test_summary_times_share_one_clock() -> None:
    """The minimum-confidence time and the role-change times are both on the input's clock."""
    res = [_tick(100.0, 50, 1.0), _tick(100.1, -5, 0.2), _tick(100.2, 5, 0.8)]
    s = summarise(res)
    assert [c.t for c in s.changes] == [100.1, 100.2]
    assert s.min_confidence_t == pytest.approx(100.1)
    text = "\n".join(s.lines())
    assert "at t = 100.1 s" in text
    assert "t =    100.1 s  -> ROBOT" in text


def test_summary_lines() -> None:
    """The printed summary names duration, minimum confidence, changes and robot time."""
    s = summarise([_tick(0.0, 50, 1.0), _tick(0.1, -5, 0.3), _tick(0.2, -5, 0.3)])
    lines = s.lines()
    assert lines[0] == "duration            0.2 s"
    assert lines[1] == "minimum confidence  0.3000 at t = 0.1 s"
    assert "role changes        1" in lines
    assert "  t =      0.1 s  -> ROBOT" in lines
    assert lines[-1] == "robot in control    0.1 s (50.0 %)"


def test_summary_needs_a_tick() -> None:
    """Summarising nothing is an error."""
    with pytest.raises(ValueError, match="no ticks"):
        summarise([])


def test_control_value_is_shared_with_pipeline() -> None:
    """The pipeline's control parameters are the case study's role-change parameters."""
    case = _case("smart_hoist")
    assert Pipeline(case).control.params == case.role_change.params()
    assert Pipeline(case).control.params == ControlParams(c_thresh=0.8)

"""The minimum dwell between changes of the model's decision (``role_change.min_dwell``)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.model.casestudy import load_case_study, parse_case_study
from pcrc_nodes.core.model.control import (
    Authority,
    ControlParams,
    ControlState,
    ControlValue,
    MinimumDwell,
)
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult, summarise
from pcrc_nodes.core.sim import anbot
from pcrc_nodes.errors import ConfigError
from tests.core.sim.cache import anbot_scenario

H, R = Authority.HUMAN, Authority.ROBOT
CONFIG = Path(__file__).resolve().parents[3] / "config"
PROPS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def run(dwell: float, steps: list[tuple[float, Authority, Authority]]) -> None:
    d = MinimumDwell(dwell)
    for t, wanted, expected in steps:
        assert d.decide(t, wanted) is expected, f"t = {t}: wanted {wanted}"


def test_dwell_zero_follows_every_flip() -> None:
    """With min_dwell 0 the decision is Omega's sign at every tick."""
    run(
        0.0,
        [
            (0.0, H, H),
            (0.1, R, R),  # a single-tick flip is taken
            (0.2, H, H),
            (0.3, R, R),
        ],
    )


def test_dwell_holds_a_single_tick_flip() -> None:
    """A 0.1 s flip inside the dwell never reaches the decision."""
    run(
        0.5,
        [
            (0.0, H, H),  # first decision: free
            (0.1, R, R),  # first change: nothing to dwell on yet
            (0.2, H, R),  # 0.1 s after the change: held
            (0.3, R, R),
            (0.4, H, R),  # 0.3 s: held
            (0.5, H, R),  # 0.4 s: held
            (0.6, H, H),  # 0.5 s since the change at 0.1: taken
            (0.7, R, H),  # held again for 0.5 s
            (1.0, R, H),
            (1.1, R, R),  # 0.5 s since 0.6 (within 1 ns on the 0.1 grid)
        ],
    )


def test_dwell_drops_a_flip_that_ends_inside_it() -> None:
    """A change wanted only while the dwell runs is never taken."""
    run(
        0.3,
        [
            (0.0, R, R),
            (0.1, H, H),  # change at 0.1
            (0.2, R, H),  # held
            (0.3, R, H),  # held
            (0.4, H, H),  # the wish is gone before the dwell ended: no change
            (0.5, R, R),  # 0.4 s since 0.1: taken
        ],
    )


def test_dwell_is_measured_in_model_time_not_ticks() -> None:
    """Uneven stamps: the dwell counts seconds of sample time."""
    run(
        1.0,
        [
            (10.0, H, H),
            (10.05, R, R),  # change at 10.05
            (10.9, H, R),  # 0.85 s
            (11.05, H, H),  # 1.0 s
        ],
    )


def test_reset_forgets_the_last_change() -> None:
    """After reset() the next decision is free again."""
    d = MinimumDwell(5.0)
    d.decide(0.0, H)
    d.decide(0.1, R)
    assert d.decide(0.2, H) is R
    d.reset()
    assert d.decide(0.3, H) is H
    assert d.decide(0.4, R) is R  # the first change after a reset is free


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_dwell_must_be_finite_and_not_negative(bad: float) -> None:
    """min_dwell is seconds >= 0."""
    with pytest.raises(ValueError, match="min_dwell"):
        MinimumDwell(bad)
    with pytest.raises(ValueError, match="min_dwell"):
        ControlParams(min_dwell=bad)


def _raw(config: str) -> dict[str, object]:
    data = yaml.safe_load((CONFIG / f"{config}.yaml").read_text())
    assert isinstance(data, dict)
    return data


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "soon"])
def test_case_study_rejects_a_bad_min_dwell(bad: object) -> None:
    """role_change.min_dwell is validated like the other keys: the error names key and value."""
    data = _raw("anbot_role_change")
    role = data["role_change"]
    assert isinstance(role, dict)
    role["min_dwell"] = bad
    with pytest.raises(ConfigError, match=r"role_change\.min_dwell"):
        parse_case_study(data, "dwell.yaml")


def test_case_study_default_dwell_is_zero() -> None:
    """Every shipped case study keeps the printed model (no dwell) by default."""
    for name in ("anbot_role_change", "anbot_grit_blasting", "smart_hoist", "teleop_maze"):
        assert load_case_study(CONFIG / f"{name}.yaml").role_change.params().min_dwell == 0.0


def test_case_study_dwell_reaches_the_control_value() -> None:
    """A case study's min_dwell is what its ControlValue applies."""
    data = _raw("anbot_role_change")
    role = data["role_change"]
    assert isinstance(role, dict)
    role["min_dwell"] = 1.5
    case = parse_case_study(data)
    assert Pipeline(case).control.dwell.min_dwell == 1.5


def test_held_state_reports_omega_and_the_held_decision() -> None:
    """A held state keeps Omega's sign visible beside the decision."""
    s = ControlState(0.0, 0.7, 0.7, 0.0, 0.0, 0.0, 0.0, -3.0, -3.0, held=H)
    assert (s.omega_authority, s.authority) == (R, H)


confidences = st.lists(st.floats(0.0, 1.0), min_size=1, max_size=120)
gaps = st.floats(0.02, 0.5)


def _states(dwell: float, cs: list[float], dts: list[float]) -> list[ControlState]:
    cv = ControlValue(ControlParams(min_dwell=dwell))
    t, out = 0.0, []
    for c, dt in zip(cs, itertools.cycle(dts), strict=False):
        out.append(cv.update(t, c))
        t += dt
    return out


@PROPS
@given(st.floats(0.0, 3.0), confidences, st.lists(gaps, min_size=1, max_size=5))
def test_no_two_model_changes_closer_than_the_dwell(
    dwell: float, cs: list[float], dts: list[float]
) -> None:
    """With dwell D, no two changes of the model's decision come closer than D."""
    states = _states(dwell, cs, dts)
    changes = [b.t for a, b in itertools.pairwise(states) if a.authority is not b.authority]
    for t0, t1 in itertools.pairwise(changes):
        assert t1 - t0 >= dwell - 1e-9
    # the dwell only ever holds the previous decision, never invents one
    for a, b in itertools.pairwise(states):
        assert b.authority in (a.authority, b.omega_authority)


@PROPS
@given(confidences, st.lists(gaps, min_size=1, max_size=5))
def test_zero_dwell_is_the_undwelled_model(cs: list[float], dts: list[float]) -> None:
    """With D = 0 every state equals the undwelled one (Omega's sign, nothing held)."""
    for s in _states(0.0, cs, dts):
        assert s.held is None
        assert s.authority is (H if s.Omega >= 0.0 else R)


def _exp2(dwell: float) -> list[TickResult]:
    times, rows = anbot.anbot_signals(anbot_scenario("exp2"))
    data = _raw("anbot_role_change")
    role = data["role_change"]
    assert isinstance(role, dict)
    role["min_dwell"] = dwell
    pipe = Pipeline(parse_case_study(data))
    return [pipe.step(float(t), r) for t, r in zip(times, rows, strict=True)]


def test_c4_exp2_dwell_delays_only_the_change_inside_it() -> None:
    """exp2 through C4: dwell 0 is the printed model; a 10 s dwell holds the robot's control
    in section 4 until 10 s after it took it, then hands back; the other changes stay put."""
    plain = _exp2(0.0)
    undwelled = [r.state.omega_authority for r in plain]
    assert [r.authority for r in plain] == undwelled
    before = summarise(plain).changes
    after = summarise(_exp2(10.0)).changes
    assert [c.to for c in before] == [R, H, R, H]
    assert [c.to for c in after] == [R, H, R, H]
    assert [c.t for c in after[:3]] == [c.t for c in before[:3]]
    assert before[3].t - before[2].t < 10.0  # the printed model's last change comes too soon
    assert after[3].t == pytest.approx(before[2].t + 10.0, abs=0.05)

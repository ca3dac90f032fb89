"""Labels, the agreement objective and the search space: validation and arithmetic."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.fit.labels import load_labels
from pcrc_nodes.core.fit.objective import agreement, match_events
from pcrc_nodes.core.fit.space import SearchSpace, apply, check_space, parse_path
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError

ROOT = Path(__file__).resolve().parents[3]
C4 = ROOT / "config" / "anbot_role_change.yaml"


def _labels(tmp_path: Path, body: str) -> Path:
    f = tmp_path / "labels.yaml"
    f.write_text(body, encoding="utf-8")
    return f


def test_labels_both_forms_give_one_timeline(tmp_path: Path) -> None:
    """Intervals and role changes describe the same authority and events."""
    f = _labels(
        tmp_path,
        "sessions:\n"
        "  - {session: a.csv, subject: s1, robot: [[2.0, 5.0]]}\n"
        "  - {session: b.csv, subject: s2, changes: [{t: 2.0, to: ROBOT}, {t: 5.0, to: HUMAN}],"
        " tolerance: 0.5}\n",
    )
    _, (a, b) = load_labels(f)
    t = np.arange(0.0, 8.0, 0.5)
    assert a.robot_at(t).tolist() == b.robot_at(t).tolist()
    assert a.label.events() == b.label.events() == [(2.0, True), (5.0, False)]
    assert (a.tolerance, b.tolerance) == (1.0, 0.5)
    assert a.path == tmp_path / "a.csv"


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("{session: a.csv, subject: s1}", "give exactly one of 'robot'"),
        ("{session: a.csv, subject: s1, robot: [[5, 2]]}", "start < end"),
        ("{session: a.csv, subject: s1, robot: [[1, 4], [3, 6]]}", "before the previous"),
        ("{session: a.csv, subject: s1, changes: [{t: 1, to: HUMAN}]}", "already HUMAN"),
        ("{session: a.csv, subject: s1, robot: [[1, 2]], skill: 3}", "unknown key"),
        ("{session: a.csv, robot: [[1, 2]]}", "subject"),
    ],
)
def test_bad_labels_are_one_located_line(tmp_path: Path, entry: str, message: str) -> None:
    """Each problem is one line naming the file and the session entry."""
    f = _labels(tmp_path, f"sessions:\n  - {entry}\n")
    with pytest.raises(ConfigError) as e:
        load_labels(f)
    text = str(e.value)
    assert len(text.splitlines()) == 1 and text.startswith(f"{f}: sessions[0]")
    assert message in text


def test_label_outside_its_session(tmp_path: Path) -> None:
    """A label past the session's last tick is refused with its time and the session span."""
    f = _labels(tmp_path, "sessions:\n  - {session: a.csv, subject: s1, robot: [[2, 95]]}\n")
    _, (a,) = load_labels(f)
    with pytest.raises(ConfigError, match=r"t = 95 s is outside the session a.csv \(0 .. 60 s\)"):
        a.check_span(0.0, 60.0, str(f), 0, slack=0.1)
    a.check_span(0.0, 94.95, str(f), 0, slack=0.1)  # an interval may end one tick after


def test_agreement_counts_ticks_events_and_spurious_changes() -> None:
    """Tick agreement, one-to-one event matching within the tolerance, spurious changes cost."""
    t = np.arange(0.0, 10.0, 0.1)
    label = (t >= 3.0) & (t < 6.0)
    events = [(3.0, True), (6.0, False)]
    exact = agreement(t, label, label, events, 0.5)
    assert (exact.ticks, exact.events, exact.score) == (1.0, 1.0, 1.0)
    late = agreement(t, (t >= 3.4) & (t < 6.0), label, events, 0.5)
    assert late.matched == 2 and late.ticks == pytest.approx(0.96)
    flicker = label.copy()
    flicker[80:82] = True  # a spurious change to ROBOT and back
    a = agreement(t, flicker, label, events, 0.5)
    assert (a.matched, a.changes, a.spurious) == (2, 4, 2)
    assert a.events == pytest.approx(2 * 2 / 6)
    assert match_events([(3.0, True)], [(3.0, False)], 1.0) == 0  # direction matters


def test_space_paths_and_candidates() -> None:
    """A boundary drops the printed c/s so it takes effect; kA/kB follow c_thresh."""
    case = load_case_study(C4)
    assert parse_path("components.a.penalties[0].zero_at") == [
        "components",
        "a",
        "penalties",
        0,
        "zero_at",
    ]
    cand = apply(case, {"components.a.penalties[0].zero_at": 0.04, "role_change.c_thresh": 0.8})
    term = cand.components["a"].penalties[0]
    assert term.c is None and term.s is None
    shape = term.build_shape()
    assert shape(0.04) == pytest.approx(0.05 * 0.2)  # 5 % of tau at the new boundary
    assert cand.role_change.params().k != case.role_change.params().k


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"role_change.kA": {"low": 1, "high": 2}}, "not a numeric parameter of the case-study"),
        ({"components.b.initial": {"low": 0, "high": 1}}, "no key 'b'"),
        ({"role_change.t_step": {"low": 0.05, "high": 0.2}}, "may not be searched"),
        ({"role_change.c_thresh": {"low": 0.6, "high": 1.2}}, "1.2 breaks a case-study"),
        ({"components.a.penalties[0].tau": {"low": -1, "high": 1}}, "-1 breaks"),
    ],
)
def test_bad_space_is_one_line_each(params: dict[str, dict[str, float]], message: str) -> None:
    """A path not in the schema or a range whose end breaks a constraint: one line."""
    case = load_case_study(C4)
    with pytest.raises(ConfigError) as e:
        check_space(SearchSpace.model_validate(params and {"parameters": params}), case, "s.yaml")
    assert len(str(e.value).splitlines()) == 1 and message in str(e.value)

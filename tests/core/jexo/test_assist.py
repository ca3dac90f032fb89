"""The exoskeleton cell's rules A1-A4, tick by tick (expected outcome beside each step)."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.jexo.assist import (
    SAFE_AUTHORITY,
    AssistParams,
    AssistRules,
    AssistState,
    GripFault,
    GripHealth,
    confidence_decision,
)
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.model.control import Authority

H, R = Authority.HUMAN, Authority.ROBOT
OK = GripFault.OK
P = AssistParams(recover_s=1.0, resume_settle_s=0.3, human_hold_s=0.5, unexpected_hold_s=1.0)


def _guiding(rules: AssistRules) -> float:
    """Tick a healthy, settled cell whose confidence gives ROBOT until it guides; returns the
    time reached."""
    t = 0.0
    while rules.tick(t, OK, 0.0, (), R).authority is not R:
        t = round(t + 0.1, 6)
        assert t < 5.0
    return t


def test_start_is_safe_until_healthy_settled_and_decided() -> None:
    """A1: SAFE (HUMAN) at start; then the confidence decision, once recover_s healthy,
    resume_settle_s near and a decision present."""
    r = AssistRules(P)
    assert r.tick(0.0, GripFault.NONE_YET, 0.0, (), R).authority is SAFE_AUTHORITY  # no frame
    assert r.tick(0.1, OK, 0.2, (), R).authority is H  # healthy from 0.1; far from the path
    assert r.tick(1.2, OK, 0.01, (), R).reason == "safe: point not settled on a path"
    assert r.tick(1.4, OK, 0.01, (), R).authority is H  # 0.2 s < 0.3 s settled
    assert r.tick(1.5, OK, 0.01, (), None).reason == "safe: no confidence decision"
    d = r.tick(1.6, OK, 0.01, (), R)
    assert d.authority is R and d.changed and d.reason == "A1: resume, confidence gives ROBOT"


def test_confidence_decides_between_guiding_and_yielding() -> None:
    """A1: once following, ROBOT guides and HUMAN yields (HUMAN_LEADS) tick by tick; losing the
    decision is SAFE."""
    r = AssistRules(P)
    t = _guiding(r)
    d = r.tick(t + 0.1, OK, 0.0, (), H)
    assert d.authority is H and d.state is AssistState.HUMAN_LEADS and d.changed
    assert r.tick(t + 0.2, OK, 0.08, (), R).authority is R  # far off the path: guide
    d = r.tick(t + 0.3, OK, 0.0, (), None)
    assert d.authority is H and d.state is AssistState.SAFE
    assert d.reason == "A1: no confidence decision"


def test_human_started_change_hands_over_at_once_then_resumes() -> None:
    """A2: HUMAN at the tick the event is reported, though the confidence says ROBOT; the
    deviation is not accountable; ROBOT again after the hold, once settled."""
    r = AssistRules(P)
    t = _guiding(r)
    assert r.accountable
    d = r.tick(t + 0.1, OK, 0.2, (EventKind.HUMAN,), R)
    assert d.authority is H and d.changed and d.state is AssistState.YIELD_HUMAN
    assert not r.accountable  # the tracker neither gains nor loses
    assert r.tick(t + 0.2, OK, 0.3, (), R).authority is H  # deviating: still HUMAN
    assert r.tick(t + 0.7, OK, 0.01, (), R).authority is H  # hold over, settling starts
    assert r.tick(t + 0.9, OK, 0.01, (), R).authority is H  # 0.2 s settled < 0.3 s
    assert r.tick(t + 1.0, OK, 0.01, (), R).authority is R  # settled 0.3 s: guide again
    assert r.accountable
    assert r.counts.handovers_human == 1 and r.counts.resumes == 2


def test_human_started_change_during_a_yield_extends_the_hold() -> None:
    """A2 in an A3 hold: no guidance for human_hold_s from the report, even past A3's hold."""
    r = AssistRules(P)
    t = _guiding(r)
    r.tick(t + 0.1, OK, 0.0, (EventKind.UNEXPECTED,), R)  # A3 hold to t + 1.1
    r.tick(t + 0.9, OK, 0.0, (EventKind.HUMAN,), R)  # A2 report: hold to t + 1.4
    assert r.tick(t + 1.2, OK, 0.0, (), R).authority is H  # past A3's hold, within A2's
    assert r.tick(t + 1.4, OK, 0.0, (), R).authority is R


def test_unexpected_event_hands_over_and_wins_over_human() -> None:
    """A3: an unexpected event gives HUMAN at once and holds unexpected_hold_s; A3 beats A2."""
    r = AssistRules(P)
    t = _guiding(r)
    d = r.tick(t + 0.1, OK, 0.0, (EventKind.HUMAN, EventKind.UNEXPECTED), R)
    assert d.authority is H and d.state is AssistState.YIELD_UNEXPECTED
    assert r.tick(t + 0.6, OK, 0.0, (), R).authority is H  # within the 1.0 s hold
    assert r.tick(t + 1.1, OK, 0.0, (), R).authority is R  # hold over, settled throughout
    assert r.counts.handovers_unexpected == 1


def test_unclassified_event_changes_nothing() -> None:
    """An event without a kind (no F_H onset, or a tie) neither hands over nor resumes."""
    r = AssistRules(P)
    t = _guiding(r)
    assert r.tick(t + 0.1, OK, 0.0, (None,), R).authority is R


@pytest.mark.parametrize("fault", [GripFault.DEAD, GripFault.SATURATED, GripFault.STALE])
def test_bad_grip_input_goes_safe_and_discards_events(fault: GripFault) -> None:
    """A4: a grip fault gives SAFE (HUMAN) at once, whatever the confidence says; events then
    and while recovering are discarded (no handover counted); ROBOT again only after
    recover_s healthy."""
    r = AssistRules(P)
    t = _guiding(r)
    d = r.tick(t + 0.1, fault, 0.0, (EventKind.UNEXPECTED,), R)
    assert d.authority is H and d.state is AssistState.SAFE and d.reason.startswith("A4")
    assert r.tick(t + 0.2, fault, 0.0, (EventKind.HUMAN,), R).state is AssistState.SAFE
    assert r.tick(t + 0.3, OK, 0.0, (EventKind.UNEXPECTED,), R).reason == "A4: recovering"
    assert r.tick(t + 1.2, OK, 0.0, (), R).authority is H  # 0.9 s healthy < 1.0 s
    assert r.tick(t + 1.3, OK, 0.0, (), R).authority is R  # recovered and settled
    assert r.counts.handovers_human == 0 and r.counts.handovers_unexpected == 0
    assert r.counts.faults == 1
    assert sum(r.counts.discarded_events.values()) == 3


def test_confidence_decision_only_from_the_model() -> None:
    """The arbiter's authority counts only when its model decided it, not its safety gate."""
    assert confidence_decision("ROBOT", "model: Omega < 0") is R
    assert confidence_decision("HUMAN", "model: Omega >= 0") is H
    assert confidence_decision("ROBOT", "stale: confidence") is None
    assert confidence_decision("ROBOT", "latched after start-up: call ~/rearm") is None
    assert confidence_decision("BOGUS", "model: Omega < 0") is None


def test_grip_health_saturation_and_staleness() -> None:
    """GripHealth: saturated after saturated_s of full-scale frames; stale after stale_s."""
    h = GripHealth(AssistParams(saturated_cells=40, saturated_s=0.2, stale_s=0.1))
    live = np.full(160, 10, dtype=np.uint8)
    sat = live.copy()
    sat[:40] = 127
    assert h.fault(0.0) is GripFault.NONE_YET
    h.frame(0.00, live)
    assert h.fault(0.05) is OK
    assert h.fault(0.10) is GripFault.STALE  # no frame for 0.1 s
    for k in range(11):  # saturated frames from 0.10 to 0.30
        h.frame(0.10 + 0.02 * k, sat)
    assert h.fault(0.30) is GripFault.SATURATED
    h.frame(0.32, live)
    assert h.fault(0.33) is OK
    h.frame(0.34, live, alive=False)  # the publisher's dead-sensor verdict
    assert h.fault(0.35) is GripFault.DEAD


def test_parameters_are_checked() -> None:
    """Non-positive or non-finite parameters are refused by name."""
    with pytest.raises(ValueError, match="recover_s"):
        AssistParams(recover_s=0.0)
    with pytest.raises(ValueError, match="saturated_cells"):
        AssistParams(saturated_cells=0)

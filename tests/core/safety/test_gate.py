"""The safety gate: fail-safe start, staleness, three-position switch, latching."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.safety.gate import AuthorityGate, EnablingSwitch, SwitchPosition

MS = 1_000_000
R, E, P = SwitchPosition.RELEASED, SwitchPosition.ENABLE, SwitchPosition.PANIC


def _gate(require_switch: bool = True) -> AuthorityGate:
    budgets = {"confidence": 500 * MS}
    if require_switch:
        budgets["switch"] = 250 * MS
    return AuthorityGate(budgets, require_switch)


def test_starts_with_robot_until_inputs_and_release_and_press() -> None:
    """No data yet -> ROBOT; fresh data but switch held from before start -> still ROBOT."""
    g = _gate()
    assert g.decide(Authority.HUMAN, 0).authority is Authority.ROBOT
    g.arrived("confidence", 10 * MS)
    g.switch_position(E, 10 * MS)  # held through the restart: not a release-and-press
    assert g.decide(Authority.HUMAN, 20 * MS).authority is Authority.ROBOT
    g.switch_position(R, 30 * MS)
    g.switch_position(E, 40 * MS)
    g.arrived("confidence", 40 * MS)
    d = g.decide(Authority.HUMAN, 50 * MS)
    assert d.authority is Authority.HUMAN, d.reason


def _armed_gate() -> AuthorityGate:
    g = _gate()
    g.arrived("confidence", 0)
    g.switch_position(R, 0)
    g.switch_position(E, 0)
    assert g.decide(Authority.HUMAN, 1).authority is Authority.HUMAN
    return g


def test_stale_input_restricts_within_budget_and_latches() -> None:
    """Silence past the budget gives ROBOT; fresh data alone does not give control back."""
    g = _armed_gate()
    g.switch_position(E, 400 * MS)
    assert g.decide(Authority.HUMAN, 500 * MS).authority is Authority.HUMAN
    d = g.decide(Authority.HUMAN, 501 * MS)
    assert d.authority is Authority.ROBOT and "confidence" in d.reason
    g.arrived("confidence", 600 * MS)
    g.switch_position(E, 600 * MS)
    assert g.decide(Authority.HUMAN, 601 * MS).authority is Authority.ROBOT
    g.switch_position(R, 610 * MS)
    g.switch_position(E, 620 * MS)
    assert g.decide(Authority.HUMAN, 630 * MS).authority is Authority.HUMAN


def test_panic_then_middle_never_enables_without_release() -> None:
    """Squeezed -> middle stays ROBOT; only release -> middle re-arms."""
    g = _armed_gate()
    g.switch_position(P, 10 * MS)
    g.arrived("confidence", 10 * MS)
    assert g.decide(Authority.HUMAN, 11 * MS).authority is Authority.ROBOT
    g.switch_position(E, 20 * MS)
    g.arrived("confidence", 20 * MS)
    assert g.decide(Authority.HUMAN, 21 * MS).authority is Authority.ROBOT
    g.switch_position(R, 30 * MS)
    g.switch_position(E, 40 * MS)
    g.arrived("confidence", 40 * MS)
    assert g.decide(Authority.HUMAN, 41 * MS).authority is Authority.HUMAN


def test_released_switch_disables() -> None:
    """Released is not enabling, whatever the model says."""
    g = _armed_gate()
    g.switch_position(R, 5 * MS)
    assert g.decide(Authority.HUMAN, 6 * MS).authority is Authority.ROBOT


def test_model_robot_is_obeyed() -> None:
    """The gate never turns the model's ROBOT into HUMAN."""
    g = _armed_gate()
    assert g.decide(Authority.ROBOT, 2).authority is Authority.ROBOT


def test_cell_without_switch_rearms_by_service_after_fail_safe() -> None:
    """Without a switch: start-up clears on fresh data; a stale latch needs rearm()."""
    g = _gate(require_switch=False)
    g.arrived("confidence", 0)
    assert g.decide(Authority.HUMAN, 1).authority is Authority.HUMAN
    assert g.decide(Authority.HUMAN, 600 * MS).authority is Authority.ROBOT
    g.arrived("confidence", 700 * MS)
    assert g.decide(Authority.HUMAN, 701 * MS).authority is Authority.ROBOT
    g.rearm()
    assert g.decide(Authority.HUMAN, 702 * MS).authority is Authority.HUMAN


def test_bad_budget_rejected() -> None:
    """A zero budget is a configuration error."""
    with pytest.raises(ValueError, match="budget"):
        AuthorityGate({"confidence": 0}, False)


@given(st.lists(st.sampled_from([R, E, P]), max_size=40))
def test_switch_arms_only_after_release_then_middle(seq: list[SwitchPosition]) -> None:
    """armed <=> in middle, and the last non-middle position seen was RELEASED."""
    sw = EnablingSwitch()
    last_other = None
    for pos in seq:
        sw.update(pos)
        if pos is not E:
            last_other = pos
        assert sw.armed == (pos is E and last_other is R)


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["conf", "switch", "tick"]),
            st.sampled_from([R, E, P]),
            st.integers(0, 400),
            st.sampled_from([Authority.HUMAN, Authority.ROBOT]),
        ),
        max_size=60,
    )
)
def test_gate_never_grants_when_model_says_robot_or_data_is_stale(events) -> None:
    """Whatever the event order: HUMAN only if the model says so and inputs are fresh."""
    g = _gate()
    now = 0
    for kind, pos, dt, model in events:
        now += dt * MS
        if kind == "conf":
            g.arrived("confidence", now)
        elif kind == "switch":
            g.switch_position(pos, now)
        d = g.decide(model, now)
        if d.authority is Authority.HUMAN:
            assert model is Authority.HUMAN
            assert not g.stale_inputs(now)
            assert g.switch.position is E and g.switch.armed


def _latched_with_switch_held(min_release_ns: int) -> AuthorityGate:
    """Armed, then a stale confidence stream latches the gate while the operator keeps the
    switch in its middle position (20 Hz)."""
    g = AuthorityGate({"confidence": 500 * MS, "switch": 250 * MS}, True, min_release_ns)
    g.arrived("confidence", 0)
    for t in range(0, 300, 50):
        g.switch_position(R, t * MS)
    g.switch_position(E, 300 * MS)
    assert g.decide(Authority.HUMAN, 301 * MS).authority is Authority.HUMAN  # step: armed
    for t in range(350, 1000, 50):
        g.switch_position(E, t * MS)
    d = g.decide(Authority.HUMAN, 1000 * MS)
    assert d.authority is Authority.ROBOT and g.latched  # step: stale confidence latches
    return g


def test_one_forged_released_message_rearms_without_a_release_time() -> None:
    """The probe's finding, reproduced with the old behaviour (min_release_ns = 0): a single
    'released' message between genuine middle-position ones re-arms the latch."""
    g = _latched_with_switch_held(0)
    g.arrived("confidence", 1010 * MS)
    g.switch_position(R, 1020 * MS)  # forged
    g.switch_position(E, 1050 * MS)  # genuine: the operator never let go
    assert g.decide(Authority.HUMAN, 1051 * MS).authority is Authority.HUMAN


@given(st.lists(st.integers(1, 49), min_size=1, max_size=30))
def test_forged_released_messages_between_genuine_ones_never_rearm(offsets: list[int]) -> None:
    """With a release time (100 ms, two messages): any burst of forged 'released' messages
    that the genuine 20 Hz middle-position stream interrupts never re-arms the latch."""
    g = _latched_with_switch_held(100 * MS)
    t = 1000
    for dt in offsets:  # one forged message dt ms after each genuine one
        g.switch_position(R, (t + dt) * MS)
        g.switch_position(R, (t + dt) * MS)  # and a duplicate of it
        t += 50
        g.switch_position(E, t * MS)
        g.arrived("confidence", t * MS)
        d = g.decide(Authority.HUMAN, t * MS)
        assert d.authority is Authority.ROBOT, d.reason  # step: still latched


def test_a_genuine_release_rearms_with_a_release_time() -> None:
    """A real release (the operator lets go for 150 ms) then middle re-arms."""
    g = _latched_with_switch_held(100 * MS)
    for t in range(1000, 1151, 50):
        g.switch_position(R, t * MS)
        g.arrived("confidence", t * MS)
    g.switch_position(E, 1200 * MS)
    g.arrived("confidence", 1200 * MS)
    assert g.decide(Authority.HUMAN, 1201 * MS).authority is Authority.HUMAN

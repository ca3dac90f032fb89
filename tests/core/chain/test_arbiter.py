"""ArbiterCore tick by tick, without DDS: each step states the authority and reason expected
next to it (restrict at once, grant only on a tick, staleness, panic, rearm, re-publish)."""

from __future__ import annotations

from pathlib import Path

from pcrc_nodes.core.chain.arbiter import ArbiterCore, Decision
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import Authority, ControlValue
from pcrc_nodes.core.safety.gate import AuthorityGate

C4 = load_case_study(Path(__file__).resolve().parents[3] / "config" / "anbot_role_change.yaml")
MS = 1_000_000
STEP = 100 * MS
H, R = Authority.HUMAN, Authority.ROBOT
MIDDLE, RELEASED, PANIC = (1, 0), (0, 0), (1, 1)  # (enable contact, panic contact)


def _core(require_switch: bool = True) -> ArbiterCore:
    budgets = {"confidence": 500 * MS}
    if require_switch:
        budgets["switch"] = 250 * MS
    return ArbiterCore(
        ControlValue(C4.role_change.params()),
        AuthorityGate(budgets, require_switch),
        STEP,
        enable_button=0,
        panic_button=1,
    )


class Run:
    """Drives a core on one steady clock; confidence ticks carry stamps 0.1 s apart."""

    def __init__(self, core: ArbiterCore) -> None:
        self.core = core
        self.now = 0
        self.stamp = 10_000 * MS

    def at(self, ms: int) -> Run:
        self.now = ms * MS
        return self

    def tick(self, C: float = 1.0) -> Decision | None:
        """A confidence sample, then the tick's decision."""
        self.stamp += STEP
        assert self.core.confidence(self.stamp, C, self.now) is not None
        return self.core.tick(self.now)

    def switch(self, buttons: tuple[int, int]) -> Decision | None:
        return self.core.switches(buttons, self.now)

    def watchdog(self) -> Decision | None:
        return self.core.watchdog(self.now)


def _is(d: Decision | None, authority: Authority, reason: str) -> bool:
    return d is not None and d.authority is authority and d.reason.startswith(reason)


def test_start_up_release_press_grants_on_a_tick_only() -> None:
    """Robot at start; the switch's release-and-press arms the gate, yet only a tick grants."""
    r = Run(_core())
    assert _is(r.core.start(0), R, "start-up")  # start-up: ROBOT, latched
    assert r.at(10).switch(RELEASED) is None  # released: gate notes it, no message
    assert r.at(20).switch(MIDDLE) is None  # pressed to the middle: armed, still no grant
    assert r.at(30).watchdog() is None  # watchdog never grants, nothing quiet yet
    assert _is(r.at(40).tick(), H, "model: Omega >= 0")  # a tick with fresh data: HUMAN
    assert r.core.seq == 2


def test_stale_confidence_restricts_at_its_deadline() -> None:
    """Confidence silent past its 0.5 s budget: the watchdog, run at the deadline the core
    names, takes control at once."""
    r = Run(_core())
    r.core.start(0)
    r.at(10).switch(RELEASED)
    r.at(20).switch(MIDDLE)
    assert _is(r.at(40).tick(), H, "model")  # HUMAN
    assert r.core.watchdog_due_ns() == 160 * MS + 1  # re-publish: 40 + 100 + 20 grace, 1 ns
    r.at(240).switch(MIDDLE)  # the switch stays fresh
    r.at(440).switch(MIDDLE)
    assert _is(r.at(450).watchdog(), H, "model")  # quiet > one tick: re-publish HUMAN
    assert r.core.watchdog_due_ns() == 540 * MS + 1  # now the confidence's: 40 + 500, 1 ns
    assert r.at(540).watchdog() is None  # 500 ms after the tick: still within budget
    r.now += 1  # the deadline
    assert _is(r.watchdog(), R, "waiting for fresh confidence")  # stale: ROBOT now
    assert r.core.gate.latched  # and latched


def test_a_release_restricts_in_its_own_call() -> None:
    """Releasing (or squeezing) the switch while the human holds control gives ROBOT in the
    switch's own call, not at a later watchdog; while the robot holds it, nothing is said."""
    r = Run(_core())
    r.core.start(0)
    assert r.at(10).switch(RELEASED) is None  # robot in control: the gate notes it
    r.at(20).switch(MIDDLE)
    assert _is(r.at(40).tick(), H, "model")  # HUMAN
    assert r.at(50).switch(MIDDLE) is None  # still enabling: nothing to say
    assert _is(r.at(60).switch(RELEASED), R, "enabling switch released")  # at once
    assert r.at(70).switch(RELEASED) is None  # already ROBOT
    assert r.at(80).switch(MIDDLE) is None  # pressed again: armed, no grant from a switch
    assert _is(r.at(90).tick(), H, "model")  # the next tick grants (a release is no trip)
    assert _is(r.at(100).switch(PANIC), R, "panic")  # squeezed: at once too


def test_watchdog_due_is_the_first_deadline_and_never_early() -> None:
    """The core's next watchdog time is the earliest of each input's staleness deadline and
    the re-publish time; a watchdog call before it changes nothing."""
    r = Run(_core())
    r.core.start(0)
    assert r.core.watchdog_due_ns() == 120 * MS + 1  # only the re-publish: no input yet
    r.at(10).switch(RELEASED)
    assert r.core.watchdog_due_ns() == 120 * MS + 1  # switch's deadline 260 ms is later
    r.at(20).switch(MIDDLE)
    r.at(40).tick()  # HUMAN at 40
    for ms in range(40, 161, 10):
        assert r.at(ms).watchdog() is None  # before the due time: nothing
    r.at(160)
    r.now += 1
    assert _is(r.watchdog(), H, "model")  # the re-publish, at its time
    assert r.core.watchdog_due_ns() == 270 * MS + 1  # the switch's: 20 + 250, 1 ns
    r.at(270)
    r.now += 1
    assert _is(r.watchdog(), R, "waiting for fresh switch")


def test_after_a_stale_trip_control_returns_only_after_release_and_press() -> None:
    """Fresh data alone does not give control back after a fail-safe: release and press."""
    r = Run(_core())
    r.core.start(0)
    r.at(10).switch(RELEASED)
    r.at(20).switch(MIDDLE)
    r.at(40).tick()  # HUMAN
    r.at(200).switch(MIDDLE)
    assert _is(r.at(300).watchdog(), H, "model")  # re-publish
    assert _is(r.at(600).watchdog(), R, "waiting for fresh")  # confidence stale: ROBOT
    r.at(610).switch(MIDDLE)
    assert _is(r.at(620).tick(), R, "latched after stale confidence")  # fresh, still latched
    r.at(630).switch(RELEASED)
    assert _is(r.at(640).tick(), R, "enabling switch released")  # released: ROBOT
    r.at(650).switch(MIDDLE)
    assert _is(r.at(660).tick(), H, "model: Omega >= 0")  # release-and-press: HUMAN again


def test_panic_restricts_at_once_and_latches() -> None:
    """Squeezing the switch gives ROBOT in the same call, and middle again never re-enables."""
    r = Run(_core())
    r.core.start(0)
    r.at(10).switch(RELEASED)
    r.at(20).switch(MIDDLE)
    r.at(40).tick()  # HUMAN
    assert _is(r.at(50).switch(PANIC), R, "panic")  # panic: ROBOT at once
    assert r.at(60).switch(PANIC) is None  # already ROBOT: nothing more to say
    r.at(70).switch(MIDDLE)
    assert _is(r.at(80).tick(), R, "latched after panic")  # back to middle: still ROBOT
    r.at(90).switch(RELEASED)
    r.at(100).switch(MIDDLE)
    assert _is(r.at(110).tick(), H, "model")  # released then pressed: HUMAN


def test_model_decision_is_gated_and_published_on_every_tick() -> None:
    """Low confidence turns Omega negative: ROBOT by the model, with the reason."""
    r = Run(_core())
    r.core.start(0)
    r.at(10).switch(RELEASED)
    r.at(20).switch(MIDDLE)
    assert _is(r.at(40).tick(1.0), H, "model: Omega >= 0")  # C = 1: HUMAN
    decisions = []
    for k in range(5):
        r.at(60 + 20 * k).switch(MIDDLE)
        decisions.append(r.at(70 + 20 * k).tick(0.2 - 0.04 * k))  # C falling fast
    assert all(_is(d, R, "model: Omega < 0") for d in decisions)  # every tick: ROBOT by model
    assert [d.changed for d in decisions if d] == [True, False, False, False, False]
    assert all(d is not None and d.model is R and d.Omega < 0 for d in decisions)


def test_rearm_for_a_cell_without_switch() -> None:
    """Without an enabling switch a trip needs ~/rearm; rearm alone never grants."""
    r = Run(_core(require_switch=False))
    assert _is(r.core.start(0), R, "start-up")  # start-up: ROBOT
    assert _is(r.at(10).tick(), H, "model")  # fresh confidence: HUMAN (start-up needs no rearm)
    assert _is(r.at(600).watchdog(), R, "waiting for fresh confidence")  # stale: ROBOT
    assert _is(r.at(610).tick(), R, "latched after stale confidence: call ~/rearm")  # latched
    assert r.core.rearm()  # the operator acknowledges
    assert r.at(620).watchdog() is None  # the watchdog does not grant
    assert _is(r.at(630).tick(), H, "model")  # the next tick does: HUMAN


def test_rejected_samples_are_counted_and_give_no_tick() -> None:
    """A C outside [0, 1], a missing C, a repeated stamp: counted, no decision."""
    core = _core(require_switch=False)
    core.start(0)
    assert core.confidence(10_000 * MS, 1.5, 0) is None
    assert core.confidence(10_000 * MS, None, 0) is None
    assert core.tick(0) is None  # nothing accepted: no tick
    assert core.confidence(10_100 * MS, 1.0, 0) is not None
    assert core.confidence(10_100 * MS, 1.0, 0) is None
    assert dict(core.health.rejected) == {
        "confidence.bad_value": 2,
        "confidence.stamp_not_increasing": 1,
    }


def test_decisions_are_numbered_and_stamped_with_the_newest_tick() -> None:
    """seq counts every message from 1; a watchdog message carries the last tick's stamp."""
    r = Run(_core(require_switch=False))
    assert r.core.start(0).seq == 1  # start-up: seq 1, stamp 0 (no data yet)
    d = r.at(10).tick()
    assert d is not None and (d.seq, d.stamp_ns) == (2, r.stamp)
    w = r.at(200).watchdog()  # quiet for more than a tick: re-publish
    assert w is not None and (w.seq, w.stamp_ns, w.authority) == (3, r.stamp, H)


def test_a_judged_deadline_is_never_due_again() -> None:
    """After a stale trip the next watchdog time is the re-publish, not the passed deadline
    (which would wake the node at once, over and over, while the input stays silent); a
    deadline that passed with no check yet is still due, and is judged by the call."""
    r = Run(_core(require_switch=False))
    r.core.start(0)
    assert _is(r.at(10).tick(), H, "model")  # HUMAN at 10; confidence deadline 510 ms + 1 ns
    r.at(300).watchdog()  # re-publish (quiet 290 ms)
    assert r.core.watchdog_due_ns() == 420 * MS + 1  # re-publish: 300 + 100 + 20, 1 ns
    r.at(420)
    r.now += 1
    r.watchdog()  # re-publish again
    assert r.core.watchdog_due_ns() == 510 * MS + 1  # the confidence's, not yet judged
    assert _is(r.at(700).watchdog(), R, "waiting for fresh confidence")  # late: still judged
    due = r.core.watchdog_due_ns()
    assert due == 820 * MS + 1 and due > r.now  # 700 + 120, 1 ns: the passed one is done
    for _ in range(10):  # silent on: one re-publish per 120 ms (and 1 ns), never sooner
        r.now = due - 1
        assert r.watchdog() is None  # 1 ns early: nothing
        r.now = due
        assert _is(r.watchdog(), R, "waiting for fresh confidence")
        due, last = r.core.watchdog_due_ns(), due
        assert due == last + 120 * MS + 1
    assert _is(r.at(2010).tick(), R, "latched after stale confidence")  # it came back: latched
    assert r.core.watchdog_due_ns() == 2130 * MS + 1  # re-publish; new deadline 2510 is later

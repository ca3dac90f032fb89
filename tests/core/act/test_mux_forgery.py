"""Forged authority against the mux core and its consumer (issue 22, item 1): the mux obeys the
consumer's verdict, so one forged HUMAN or a forged stream under the arbiter's name never lets an
operator command through while the verdict is not clean HUMAN. Tick by tick, then a Hypothesis
property over 10 000 interleavings of genuine and forged streams, keyless and keyed."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pcrc_msgs_py.authority import (
    EPOCH_TOLERANCE_NS,
    AuthorityConsumer,
    AuthorityMsg,
    signature,
    to_diagnostic_array,
)
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.nodes.mux_node import offer_authority

MS = 1_000_000
S = 1_000_000_000
H, R = Authority.HUMAN, Authority.ROBOT
SRC = "/anbot/arbiter"
KEY = b"cell-secret-0123456789abcdef"
WALL = 1_800_000_000 * S  # the consumer's system clock (fixed: deterministic epochs)
GENUINE_EPOCH = WALL - 60 * S  # the arbiter started a minute ago
SOURCES = (MuxSource("operator", H), MuxSource("planner", R))
OP, PL = 0, 1
PERIOD = 8 * MS  # commands on both sources and the output timer, 125 Hz


def rig(hold_ms: int = 200, key: bytes | None = None) -> tuple[CommandMux, AuthorityConsumer]:
    """A mux core and the consumer it obeys, as the node builds them."""
    timing = MuxTiming(100 * MS, 500 * MS, hold_ms * MS, PERIOD)
    c = AuthorityConsumer(source=SRC, timeout_ns=timing.authority_timeout_ns, key=key)
    c.wall_ns = lambda: WALL
    return CommandMux(SOURCES, timing, c), c


def run_cell(forged_at: set[int], end: int = 4 * S) -> tuple[int, int, dict[str, int]]:
    """The genuine arbiter says ROBOT at 10 Hz, both sources command at 125 Hz, and a forger
    under the arbiter's name sends HUMAN (a plausible newer epoch) at ``forged_at`` (1 ms grid).
    Returns operator commands forwarded, how many of them while the consumer's state was not
    HUMAN, and the consumer's rejections."""
    m, c = rig()
    forwarded = bad = seq = fseq = 0
    for t in range(0, end, MS):
        if t % (100 * MS) == 0:
            seq += 1
            msg = AuthorityMsg(t, seq, SRC, "ROBOT", -1.0, "ROBOT", "model: low", GENUINE_EPOCH)
            offer_authority(c, m, to_diagnostic_array(msg), t)
        if t in forged_at:
            fseq += 1
            forged = AuthorityMsg(t, fseq, SRC, "HUMAN", 50.0, "HUMAN", "model: high", WALL)
            offer_authority(c, m, to_diagnostic_array(forged), t)
        if t % PERIOD == 0:
            m.tick(t)
            if m.command(OP, t) is Verdict.FORWARDED:
                forwarded += 1
                bad += c.state(t) != "HUMAN"
            m.command(PL, t + 1)
    return forwarded, bad, dict(c.rejected)


def test_one_forged_human_forwards_no_operator_command() -> None:
    """The probe's case: one forged HUMAN with a plausible new epoch while the arbiter says
    ROBOT at 10 Hz. Before the fix the core followed the accepted forgery: 38 operator commands
    from 200 to 500 ms after it, all while the consumer said ``conflict``. Now: none."""
    forwarded, bad, rejected = run_cell({1000 * MS})
    assert rejected.get("old_epoch", 0) >= 1  # the genuine stream contradicted the forgery
    assert (forwarded, bad) == (0, 0)


def test_a_forged_stream_forwards_no_operator_command() -> None:
    """A forged HUMAN stream at 20 Hz for 3 s with the genuine ROBOT stream rejected as
    old_epoch: before the fix 350 operator commands went out; now the consumer's conflict
    holds the mux in stop for the whole 3 s."""
    forwarded, bad, rejected = run_cell(set(range(1000 * MS, 4000 * MS, 50 * MS)))
    assert rejected.get("old_epoch", 0) >= 25
    assert (forwarded, bad) == (0, 0)


def test_conflict_is_a_stop_until_the_timeout_passes_clean() -> None:
    """Tick by tick: the arbiter says ROBOT; a forgery at 1000 ms is accepted, the genuine
    message at 1050 ms contradicts it (conflict: stop, the planner is not forwarded either);
    the forger falls silent, the genuine stream is followed again after a timeout of it, and
    the planner is forwarded once no contradiction has come for the timeout and the hold."""
    m, c = rig(hold_ms=200)
    seq = 0

    def genuine(t: int) -> None:
        nonlocal seq
        seq += 1
        msg = AuthorityMsg(t, seq, SRC, "ROBOT", -1.0, "ROBOT", "model: low", GENUINE_EPOCH)
        offer_authority(c, m, msg, t)

    for t in range(0, 1000 * MS, 50 * MS):
        genuine(t)
    assert m.command(PL, 999 * MS) is Verdict.FORWARDED
    forged = AuthorityMsg(1000 * MS, 1, SRC, "HUMAN", 50.0, "HUMAN", "model: high", WALL)
    assert offer_authority(c, m, forged, 1000 * MS)  # clean HUMAN: a switch, a stop at once
    assert m.command(OP, 1001 * MS) is Verdict.SWITCH_HOLD
    genuine(1050 * MS)  # old epoch: a contradiction
    assert c.state(1050 * MS) == "conflict"
    assert m.command(OP, 1300 * MS) is Verdict.NO_AUTHORITY  # the hold would be over: still no
    assert m.command(PL, 1301 * MS) is Verdict.NO_AUTHORITY  # in conflict nothing goes out
    assert m.tick(1304 * MS)
    assert "conflict" in m.reason(1304 * MS)
    verdicts: dict[int, Verdict] = {}
    for t in range(1100 * MS, 2500 * MS, 50 * MS):  # the forger is silent, the arbiter goes on
        genuine(t)
        verdicts[t // MS] = m.command(PL, t + MS)
    # the genuine stream is followed again from 1550 ms (it went on in order for a timeout while
    # the forgery was silent); its last contradiction was at 1500 ms, so the verdict is clean
    # from 2000 ms, and the planner is forwarded after the 200 ms hold that starts there
    assert c.rejected == {"old_epoch": 10}  # 1050..1500 ms
    assert {v for k, v in verdicts.items() if k < 2000} == {Verdict.NO_AUTHORITY}
    assert {v for k, v in verdicts.items() if 2000 <= k < 2200} == {Verdict.SWITCH_HOLD}
    assert {v for k, v in verdicts.items() if k >= 2200} == {Verdict.FORWARDED}


def test_keyed_consumer_never_even_switches_on_a_forgery() -> None:
    """With a key the forged (unsigned) HUMAN is rejected before it can contradict anything:
    the genuine signed ROBOT stream is followed throughout, the planner forwarded."""
    m, c = rig(key=KEY)
    for k in range(20):
        t = k * 50 * MS
        g = AuthorityMsg(t, k + 1, SRC, "ROBOT", -1.0, "ROBOT", "model: low", GENUINE_EPOCH)
        offer_authority(c, m, _signed(g), t)
        offer_authority(c, m, AuthorityMsg(t + MS, 1, SRC, "HUMAN", 50.0, "HUMAN", "", WALL), t)
    assert c.rejected == {"unsigned": 20}
    assert m.command(OP, 1000 * MS) is Verdict.NOT_AUTHORISED
    assert m.command(PL, 1001 * MS) is Verdict.FORWARDED


def _signed(m: AuthorityMsg) -> AuthorityMsg:
    return AuthorityMsg(
        m.stamp_ns, m.seq, m.source, m.authority, m.Omega, m.model, m.reason, m.epoch,
        sig=signature(m, KEY),
    )  # fmt: skip


# --- the property ---------------------------------------------------------------------------

#: what the forger can do: epoch relative to the genuine one (old, the same with a sequence
#: ahead or behind, a plausible newer one, or one beyond the future tolerance)
EPOCHS = st.sampled_from(["old", "same_ahead", "same_behind", "new", "future"])
FORGER = st.one_of(
    st.tuples(st.just("single"), st.sampled_from([H, R]), EPOCHS, st.just(1)),
    st.tuples(st.just("burst"), st.sampled_from([H, R]), EPOCHS, st.integers(2, 20)),
    st.tuples(st.just("stream"), st.sampled_from([H, R]), EPOCHS, st.integers(2, 24)),
)
GENUINE = st.one_of(
    st.tuples(st.just("say"), st.sampled_from([H, R]), st.integers(1, 10)),  # 10 Hz for k
    st.tuples(st.just("restart"), st.sampled_from([H, R]), st.integers(1, 10)),  # new epoch
    st.tuples(st.just("silence"), st.none(), st.integers(1, 8)),  # k x 100 ms
)
EPISODE = st.one_of(st.tuples(st.just("genuine"), GENUINE), st.tuples(st.just("forger"), FORGER))
PLAN = st.lists(EPISODE, min_size=1, max_size=6)
CMD_PERIOD = 16 * MS  # the property's command grid (both sources) and output timer
PROPERTY = settings(
    max_examples=10_000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,  # 10 000 fresh interleavings every run, not a replay of old ones
)


@dataclass
class Cell:
    """The genuine arbiter, the forger, and the mux core with its consumer, on one clock."""

    hold_ms: int
    key: bytes | None
    t: int = 0
    epoch: int = GENUINE_EPOCH
    seq: int = 0
    role: Authority = R
    genuine_rx: list[tuple[int, Authority]] = field(default_factory=list)
    forged_seq: int = 0
    next_cmd: int = 0
    violations: list[str] = field(default_factory=list)
    forwarded_op: int = 0

    def __post_init__(self) -> None:
        self.mux, self.consumer = rig(self.hold_ms, self.key)

    def until(self, t: int) -> None:
        """Commands from both sources and the output timer up to ``t``: check each forwarded
        operator command against the consumer's verdict (and, keyed, the genuine truth)."""
        while self.next_cmd <= t:
            tc = self.next_cmd
            self.mux.tick(tc)
            if self.mux.command(OP, tc) is Verdict.FORWARDED:
                self.forwarded_op += 1
                state = self.consumer.state(tc)
                if state != "HUMAN":
                    self.violations.append(f"operator forwarded at {tc} under {state}")
                if self.key is not None and self.truth(tc) is not H:
                    self.violations.append(f"keyed: operator forwarded at {tc}, truth ROBOT")
            self.mux.command(PL, tc + 1)
            self.next_cmd += CMD_PERIOD
        self.t = max(self.t, t)

    def truth(self, t: int) -> Authority | None:
        last = [(a, r) for a, r in self.genuine_rx if a <= t]
        return last[-1][1] if last and t - last[-1][0] <= 500 * MS else None

    def offer(self, msg: AuthorityMsg, t: int) -> None:
        self.until(t)
        offer_authority(self.consumer, self.mux, msg, t)

    def genuine(self, role: Authority, t: int) -> None:
        self.seq += 1
        m = AuthorityMsg(t, self.seq, SRC, role.value, 0.0, role.value, "model: x", self.epoch)
        if self.key is not None:
            m = _signed(m)
        self.until(t)  # what was due before this message, judged before it arrives
        self.genuine_rx.append((t, role))
        self.role = role
        self.offer(m, t)

    def forged(self, role: Authority, epoch_kind: str, t: int) -> None:
        self.forged_seq += 1
        epoch, seq = {
            "old": (self.epoch - S, self.forged_seq),
            "same_ahead": (self.epoch, self.seq + self.forged_seq),
            "same_behind": (self.epoch, max(0, self.seq - self.forged_seq)),
            "new": (self.epoch + S, self.forged_seq),
            "future": (WALL + EPOCH_TOLERANCE_NS + S, self.forged_seq),
        }[epoch_kind]
        self.offer(AuthorityMsg(t, seq, SRC, role.value, 9.0, role.value, "forged", epoch), t)


def play(cell: Cell, plan: list[tuple[str, tuple[object, ...]]]) -> None:
    for who, ep in plan:
        if who == "genuine":
            kind, role, k = ep
            assert isinstance(k, int)
            if kind == "silence":
                cell.until(cell.t + k * 100 * MS)
                cell.t += k * 100 * MS
                continue
            assert isinstance(role, Authority)
            if kind == "restart":
                cell.epoch = max(cell.epoch + 1, GENUINE_EPOCH + cell.t)
                cell.seq = 0
            for _ in range(k):
                cell.genuine(role, cell.t)
                cell.t += 100 * MS
        else:
            kind, role, epoch_kind, n = ep
            assert isinstance(role, Authority) and isinstance(epoch_kind, str)
            assert isinstance(n, int)
            step = {"single": 0, "burst": MS, "stream": 50 * MS}[str(kind)]
            start = cell.t
            for i in range(n):
                tf = start + i * step
                if kind == "stream" and i % 2 == 1:  # the genuine arbiter goes on, at 10 Hz
                    cell.genuine(cell.role, tf - 20 * MS)
                cell.forged(role, epoch_kind, tf)
            cell.t = start + n * step
    cell.until(cell.t + 600 * MS)


@pytest.mark.slow(seconds=40)  # 10 000 examples on one core: not in make check
@PROPERTY
@given(st.sampled_from([0, 200]), st.sampled_from([None, KEY]), PLAN)
def test_no_operator_command_while_the_verdict_is_not_clean_human(
    hold_ms: int, key: bytes | None, plan: list[tuple[str, tuple[object, ...]]]
) -> None:
    """Over generated interleavings of genuine streams (10 Hz runs, restarts with a new epoch,
    silences) and forgeries (one message, bursts, 20 Hz streams; old, same, new and future
    epochs; HUMAN or ROBOT), keyless and keyed: every operator command that reaches the output
    does so while the consumer's state is clean HUMAN; keyed, also while the genuine arbiter's
    newest message says HUMAN."""
    cell = Cell(hold_ms, key)
    play(cell, plan)
    assert not cell.violations, cell.violations[:3]


# --- freshness from arrival (item 2) --------------------------------------------------------


def test_authority_freshness_counts_from_arrival_not_from_the_late_callback() -> None:
    """Tick by tick: the last authority message arrived at 0 but its callback ran 60 ms later
    (behind a flood). The timeout counts from the arrival: forwarding until 500 ms, a stop at
    the first tick after it (504 ms), not at 564 ms as a callback-time count would give."""
    m, c = rig(hold_ms=0)
    msg = AuthorityMsg(0, 1, SRC, "HUMAN", 50.0, "HUMAN", "model: high", GENUINE_EPOCH)
    assert offer_authority(c, m, msg, 60 * MS, rx_ns=0)  # read late: the switch's stop
    assert m.command(OP, 61 * MS, rx_ns=60 * MS) is Verdict.FORWARDED
    t = 64 * MS
    while t <= 500 * MS:
        assert not m.tick(t), t
        assert m.command(OP, t + 1, rx_ns=t) is Verdict.FORWARDED
        t += PERIOD
    assert t == 504 * MS
    assert m.tick(t)  # the first tick past 0 + 500 ms: a stop
    assert m.command(OP, t + 1, rx_ns=t) is Verdict.NO_AUTHORITY
    assert c.state(t) == "timeout"


def test_a_command_read_late_is_judged_by_its_arrival() -> None:
    """A command that arrived 150 ms before its callback ran (command_timeout 100 ms) is stale,
    never forwarded; one that waited 50 ms is forwarded; one that arrived before a switch is
    held; a late callback never makes a source's newest arrival older."""
    m, c = rig(hold_ms=200)
    msg = AuthorityMsg(0, 1, SRC, "HUMAN", 50.0, "HUMAN", "model: high", GENUINE_EPOCH)
    offer_authority(c, m, msg, 0)
    assert m.command(OP, 190 * MS, rx_ns=150 * MS) is Verdict.SWITCH_HOLD  # before the hold's end
    assert m.command(OP, 400 * MS, rx_ns=250 * MS) is Verdict.STALE
    assert m.tick(400 * MS)  # no fresh source: a stop
    assert m.command(OP, 410 * MS, rx_ns=360 * MS) is Verdict.FORWARDED
    assert m.command(OP, 420 * MS, rx_ns=300 * MS) is Verdict.STALE  # itself 120 ms old
    assert m.active(460 * MS) == OP and m.active(461 * MS) is None  # the newest stays 360


# --- two arbiters under one name (item 8) ---------------------------------------------------


def test_two_arbiters_under_one_name_stop_the_mux_while_both_run() -> None:
    """Two ``pcrc up`` of one cell in one domain: two arbiters publish under the same name, each
    in order at 10 Hz, with their own epochs (their start times), one saying HUMAN and one
    ROBOT. The mux follows neither blindly: from the second one's first message it stops, and
    stays stopped (no operator, no planner) for as long as both run; once the newer one is
    stopped, the older is followed again after its rival timeout and a clean timeout."""
    m, c = rig(hold_ms=200)
    older, newer = GENUINE_EPOCH, GENUINE_EPOCH + 30 * S
    forwarded: dict[str, list[int]] = {"operator": [], "planner": []}
    seq = {older: 0, newer: 0}
    for t in range(0, 6000 * MS, 4 * MS):
        for epoch, role, phase in ((older, "ROBOT", 0), (newer, "HUMAN", 48 * MS)):
            running = epoch == older or 1000 * MS <= t < 4000 * MS
            if running and t % (100 * MS) == phase:
                seq[epoch] += 1
                msg = AuthorityMsg(t, seq[epoch], SRC, role, 0.0, role, "model: x", epoch)
                offer_authority(c, m, msg, t)
        if t % PERIOD == 0:
            m.tick(t)
            for src, name in ((OP, "operator"), (PL, "planner")):
                if m.command(src, t + src) is Verdict.FORWARDED:
                    forwarded[name].append(t)
    assert forwarded["operator"] == []
    # the planner before the second arbiter, none while both run, again after the newer left
    assert (
        forwarded["planner"] and max(t for t in forwarded["planner"] if t < 1050 * MS) < 1050 * MS
    )
    assert not [t for t in forwarded["planner"] if 1050 * MS <= t < 4000 * MS]
    assert min(t for t in forwarded["planner"] if t >= 4000 * MS) < 5500 * MS
    assert c.conflicts >= 25

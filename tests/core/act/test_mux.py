"""The command mux's rules (pcrc_nodes/core/act/mux.py), tick by tick and as Hypothesis properties
over interleavings of authority messages, commands, delays and silences."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pcrc_msgs_py.authority import AuthorityConsumer, AuthorityMsg, to_diagnostic_array
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.nodes.mux_node import offer_authority

MS = 1_000_000
H, R = Authority.HUMAN, Authority.ROBOT
F = Verdict.FORWARDED
SOURCES = (MuxSource("operator", H), MuxSource("planner", R))
TIMING = MuxTiming(
    command_timeout_ns=100 * MS,
    authority_timeout_ns=500 * MS,
    switch_hold_ns=200 * MS,
    output_period_ns=8 * MS,
)
OP, PL = 0, 1
ARBITER = "/anbot/arbiter"


def judge(timing: MuxTiming = TIMING) -> AuthorityConsumer:
    """The consumer a mux obeys, as the node builds it (the authority timeout is its)."""
    return AuthorityConsumer(source=ARBITER, timeout_ns=timing.authority_timeout_ns)


def mux(hold_ms: int = 200) -> CommandMux:
    timing = MuxTiming(100 * MS, 500 * MS, hold_ms * MS, 8 * MS)
    return CommandMux(SOURCES, timing, judge(timing))


def say(m: CommandMux, role: Authority, t: int) -> bool:
    """The genuine arbiter's next message saying ``role`` arrives at ``t``, through the node's
    glue (consumer, then the mux obeys its verdict); True: a stop now."""
    c = m.judge
    assert isinstance(c, AuthorityConsumer)
    seq = 1 if c.last is None else c.last.seq + 1
    msg = AuthorityMsg(t, seq, ARBITER, role.value, 0.0, role.value, "", 1)
    return offer_authority(c, m, to_diagnostic_array(msg), t)


def test_nothing_is_forwarded_before_any_authority() -> None:
    """Start-up: no authority, every command blocked, every tick a stop."""
    m = mux()
    assert m.tick(0)  # stop
    assert m.command(OP, 1 * MS) is Verdict.NO_AUTHORITY
    assert m.command(PL, 2 * MS) is Verdict.NO_AUTHORITY
    assert m.tick(8 * MS)  # stop
    assert m.status.blocked == [1, 1] and m.status.forwarded == [0, 0]


def test_switch_stops_at_once_then_holds_then_forwards_new_commands() -> None:
    """Authority HUMAN at 10 ms: stop now; hold to 210 ms; then the operator's new commands."""
    m = mux()
    assert say(m, H, 10 * MS)  # a switch: stop at once
    assert m.command(OP, 20 * MS) is Verdict.SWITCH_HOLD
    assert m.tick(24 * MS)  # in the hold: stop
    assert m.command(PL, 30 * MS) is Verdict.NOT_AUTHORISED
    assert m.command(OP, 209 * MS) is Verdict.SWITCH_HOLD
    assert m.tick(209 * MS)  # still held
    assert m.command(OP, 210 * MS) is F  # hold over: forwarded on arrival
    assert not m.tick(216 * MS)  # forwarding: no stop
    assert m.command(OP, 218 * MS) is F
    assert m.command(PL, 219 * MS) is Verdict.NOT_AUTHORISED
    assert m.active(220 * MS) == OP


def test_a_command_from_inside_the_hold_is_never_forwarded_later() -> None:
    """A command that arrived during the hold stays blocked: the hold ends with a stop."""
    m = mux()
    say(m, H, 0)
    assert m.command(OP, 150 * MS) is Verdict.SWITCH_HOLD
    assert m.tick(208 * MS)  # hold over, but the only command is from inside it: stop
    assert m.active(208 * MS) is None


def test_role_change_stops_and_hands_over_after_the_hold() -> None:
    """HUMAN -> ROBOT: stop at the change, the planner only after 200 ms."""
    m = mux(hold_ms=200)
    say(m, H, 0)
    assert m.command(OP, 200 * MS) is F
    assert not say(m, H, 300 * MS)  # same role again: no switch
    assert m.command(OP, 301 * MS) is F
    assert say(m, R, 350 * MS)  # change: stop at once
    assert m.command(OP, 352 * MS) is Verdict.NOT_AUTHORISED
    assert m.command(PL, 360 * MS) is Verdict.SWITCH_HOLD
    assert m.tick(360 * MS)
    assert m.command(PL, 550 * MS) is F
    assert m.status.switches == 2


def test_stale_active_source_gives_stops_and_resumes_on_a_fresh_command() -> None:
    """The operator falls silent: stop once its newest command is older than 100 ms."""
    m = mux(hold_ms=0)
    say(m, H, 0)
    assert m.command(OP, 10 * MS) is F
    say(m, H, 50 * MS)
    assert not m.tick(100 * MS)  # 90 ms old: still fresh
    assert not m.tick(110 * MS)  # 100 ms: fresh (limit included)
    assert m.tick(118 * MS)  # 108 ms: stale -> stop
    assert m.tick(126 * MS)
    assert m.command(OP, 130 * MS) is F  # a new command: forwarded, the old one never again
    assert m.status.forwarded == [2, 0]


def test_authority_silence_gives_a_stop_within_timeout_plus_one_period() -> None:
    """Last accepted message at 0: forwarding until 500 ms, a stop at the first tick after."""
    m = mux(hold_ms=0)
    say(m, H, 0)
    t = 0
    while t <= 500 * MS:
        assert m.command(OP, t) is F
        assert not m.tick(t)
        t += 8 * MS
    assert t - 500 * MS <= 8 * MS
    assert m.tick(t)  # 504 ms: stop
    assert m.command(OP, t + 1) is Verdict.NO_AUTHORITY


def test_a_lapse_between_two_messages_is_a_switch() -> None:
    """HUMAN at 0, silence, HUMAN at 700 ms with no tick between: still a stop and a hold."""
    m = mux(hold_ms=200)
    say(m, H, 0)
    assert m.command(OP, 200 * MS) is F
    assert say(m, H, 700 * MS)  # lapsed at 500 ms: a switch back
    assert m.command(OP, 710 * MS) is Verdict.SWITCH_HOLD
    assert m.command(OP, 900 * MS) is F


def test_priority_among_sources_of_one_role() -> None:
    """Two HUMAN sources: the first listed wins while fresh, the second takes over when stale."""
    m = CommandMux(
        (MuxSource("handlebar", H), MuxSource("teleop", H), MuxSource("planner", R)),
        MuxTiming(100 * MS, 500 * MS, 0, 8 * MS),
        judge(),
    )
    say(m, H, 0)
    assert m.command(0, 10 * MS) is F
    assert m.command(1, 11 * MS) is Verdict.LOWER_PRIORITY
    assert m.command(1, 120 * MS) is F  # handlebar's newest is 110 ms old
    assert m.command(0, 130 * MS) is F  # handlebar back: it wins again


def test_timing_and_sources_are_validated() -> None:
    """Bad timing or sources fail at construction, naming the field."""
    with pytest.raises(ValueError, match="command_timeout_ns"):
        MuxTiming(command_timeout_ns=0)
    with pytest.raises(ValueError, match="switch_hold_ns"):
        MuxTiming(switch_hold_ns=-1)
    with pytest.raises(ValueError, match="at least one source"):
        CommandMux((), TIMING, judge())
    with pytest.raises(ValueError, match="unique"):
        CommandMux((MuxSource("a", H), MuxSource("a", R)), TIMING, judge())


# --- properties over interleavings ----------------------------------------------------------

PERIOD = 8 * MS


@dataclass
class World:
    """The genuine arbiter, the traffic the mux hears, and the ground truth to judge it by."""

    #: system-clock ns, as the arbiter stamps its epoch (a restart: a later one)
    epoch: int = field(default_factory=time.time_ns)
    seq: int = 0
    stamp: int = 0
    sent: list[AuthorityMsg] = field(default_factory=list)
    genuine: list[tuple[int, Authority]] = field(default_factory=list)  # (arrival, role)

    def next_msg(self, role: Authority, t: int, new_epoch: bool) -> AuthorityMsg:
        if new_epoch:
            # a restart's epoch is the system clock at its start, as the arbiter's: later than
            # the last, never seconds ahead of the clock (eleven restarts 1 s apart each had
            # run 11 s ahead, past the consumer's future-epoch tolerance, found by Hypothesis)
            self.epoch = max(self.epoch + 1, time.time_ns())
            self.seq = 0
        self.seq += 1
        self.stamp = max(self.stamp, t)
        m = AuthorityMsg(self.stamp, self.seq, ARBITER, role.value, 0.0, role.value, "", self.epoch)
        self.sent.append(m)
        self.genuine.append((t, role))
        return m

    def truth(self, t: int, timeout: int) -> Authority | None:
        """The role of the newest genuine message, if it is within the timeout."""
        last = [(a, r) for a, r in self.genuine if a <= t]
        if not last or t - last[-1][0] > timeout:
            return None
        return last[-1][1]

    def held_since(self, t: int, timeout: int) -> int | None:
        """Since when the truth has been its current (non-None) value without a break."""
        role = self.truth(t, timeout)
        if role is None:
            return None
        since = t
        prev_arrival: int | None = None
        for a, r in reversed([(a, r) for a, r in self.genuine if a <= t]):
            if r is not role or (prev_arrival is not None and prev_arrival - a > timeout):
                break
            since, prev_arrival = a, a
        return since


event = st.one_of(
    st.tuples(st.just("valid"), st.sampled_from([H, R])),
    st.tuples(st.just("new_epoch"), st.sampled_from([H, R])),
    st.tuples(st.just("repeated"), st.none()),
    st.tuples(st.just("old"), st.none()),
    st.tuples(st.just("old_epoch"), st.none()),
    st.tuples(st.just("foreign"), st.sampled_from([H, R])),
    st.tuples(st.just("command"), st.sampled_from([OP, PL])),
    st.tuples(st.just("commands"), st.integers(1, 40)),  # both sources at 125 Hz for a while
    # a live stretch: the arbiter at 10 Hz with one role, both sources at 125 Hz
    st.tuples(st.just("session"), st.tuples(st.sampled_from([H, R]), st.integers(10, 150))),
)
delay = st.one_of(st.integers(0, 20 * MS), st.integers(0, 900 * MS))  # delays and silences
steps = st.lists(st.tuples(delay, event), min_size=1, max_size=60)
PROPS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@dataclass
class Output:
    """What the mux published: (time, 'stop') or (time, command id)."""

    log: list[tuple[int, str | int]] = field(default_factory=list)
    verdicts: dict[int, str] = field(default_factory=dict)  # the consumer's, after each offer
    #: per forwarded command: the genuine role and since when it held, as of its forwarding
    truth: dict[int, tuple[Authority | None, int | None]] = field(default_factory=dict)


def simulate(
    hold_ms: int, plan: list[tuple[int, tuple[str, object]]]
) -> tuple[World, CommandMux, Output, list[tuple[int, int, int]]]:
    """Run the node's glue (consumer -> core, commands, a tick every output period) over a
    plan; returns the world, the mux, its output and every command sent (time, source, id)."""
    timing = MuxTiming(100 * MS, 500 * MS, hold_ms * MS, PERIOD)
    consumer = judge(timing)
    m = CommandMux(SOURCES, timing, consumer)
    w, out = World(), Output()
    commands: list[tuple[int, int, int]] = []
    next_tick = 0

    def advance(to: int) -> None:
        nonlocal next_tick
        while next_tick <= to:
            if m.tick(next_tick):
                out.log.append((next_tick, "stop"))
            next_tick += PERIOD

    def command(t: int, src: int) -> None:
        advance(t)
        cid = len(commands)
        commands.append((t, src, cid))
        verdict = m.command(src, t)
        if m.take_stop():
            out.log.append((t, "stop"))
        if verdict is Verdict.FORWARDED:
            out.log.append((t, cid))
            out.truth[cid] = (
                w.truth(t, timing.authority_timeout_ns),
                w.held_since(t, timing.authority_timeout_ns),
            )

    def offer(t: int, msg: AuthorityMsg) -> None:
        advance(t)
        if offer_authority(consumer, m, to_diagnostic_array(msg), t):
            out.log.append((t, "stop"))
        out.verdicts[t] = consumer.state(t)

    t = 0
    for d, (kind, arg) in plan:
        t += d
        if kind in ("valid", "new_epoch"):
            assert isinstance(arg, Authority)
            offer(t, w.next_msg(arg, t, new_epoch=kind == "new_epoch"))
        elif kind == "repeated" and w.sent:
            offer(t, w.sent[-1])
        elif kind == "old" and len(w.sent) >= 2:
            offer(t, w.sent[-2])
        elif kind == "old_epoch" and w.sent:
            old = w.sent[-1]
            offer(
                t,
                AuthorityMsg(
                    old.stamp_ns + 1, old.seq + 1, ARBITER, "HUMAN", 0.0, "HUMAN", "", old.epoch - 1
                ),
            )
        elif kind == "foreign":
            assert isinstance(arg, Authority)
            offer(
                t, AuthorityMsg(t, 10**9, "/intruder", arg.value, 0.0, arg.value, "", w.epoch + 1)
            )
        elif kind == "command":
            assert isinstance(arg, int)
            command(t, arg)
        elif kind == "commands":
            assert isinstance(arg, int)
            for k in range(arg):
                command(t + k * PERIOD, OP)
                command(t + k * PERIOD + MS, PL)
            t += arg * PERIOD
        elif kind == "session":
            assert isinstance(arg, tuple)
            role, periods = arg
            for k in range(periods):
                tk = t + k * PERIOD
                if k % 12 == 0:  # about 10 Hz
                    offer(tk, w.next_msg(role, tk, new_epoch=False))
                command(tk + MS, OP)
                command(tk + 2 * MS, PL)
            t += periods * PERIOD
    advance(t + 1_000 * MS)  # a silence at the end
    return w, m, out, commands


@PROPS
@given(st.sampled_from([0, 200]), steps)
def test_no_command_from_a_source_without_authority_is_forwarded(
    hold_ms: int, plan: list[tuple[int, tuple[str, object]]]
) -> None:
    """Every forwarded command's role held genuine, valid authority when it was forwarded,
    without a break for at least switch_hold before it."""
    _, _, out, commands = simulate(hold_ms, plan)
    for t, what in out.log:
        if what == "stop":
            continue
        assert isinstance(what, int)
        _, src, _ = commands[what]
        role, since = out.truth[what]
        assert role is SOURCES[src].role, f"forwarded {SOURCES[src].name} at {t} under {role}"
        assert since is not None and t - since >= hold_ms * MS


@PROPS
@given(st.sampled_from([0, 200]), steps)
def test_silence_or_loss_of_authority_gives_a_stop_within_timeout_plus_one_period(
    hold_ms: int, plan: list[tuple[int, tuple[str, object]]]
) -> None:
    """After the last genuine message of a run, a stop within 500 ms + one period and nothing
    forwarded until the next; a genuine change of role the consumer's verdict follows is a stop
    at once (a verdict in conflict is a stop at every tick anyway)."""
    w, _, out, _ = simulate(hold_ms, plan)
    arrivals = [a for a, _ in w.genuine] + [out.log[-1][0] + 1 if out.log else 0]
    for (a, _), nxt in zip(w.genuine, arrivals[1:], strict=True):
        expiry = a + 500 * MS
        if nxt <= expiry + PERIOD:
            continue
        stops = [t for t, what in out.log if what == "stop" and expiry < t <= expiry + PERIOD]
        assert stops, f"no stop within one period of the authority lapsing at {expiry}"
        assert all(what == "stop" for t, what in out.log if expiry < t < nxt)
    for (a0, r0), (a1, r1) in zip(w.genuine, w.genuine[1:], strict=False):
        if r1 is not r0 and a1 - a0 <= 500 * MS and out.verdicts[a1] == r1.value:
            assert (a1, "stop") in out.log, f"no stop at the change to {r1} at {a1}"


@PROPS
@given(st.sampled_from([0, 200]), steps)
def test_a_command_is_forwarded_at_most_once_and_only_fresh(
    hold_ms: int, plan: list[tuple[int, tuple[str, object]]]
) -> None:
    """Each command goes out at most once, at its arrival (so never stale, never again); a
    silent active source gives stops within command_timeout + one period."""
    _, m, out, commands = simulate(hold_ms, plan)
    sent = [what for _, what in out.log if what != "stop"]
    assert len(sent) == len(set(sent))
    assert sum(m.status.forwarded) == len(sent)
    assert sum(m.status.forwarded) + sum(m.status.blocked) == len(commands)
    for t, what in out.log:
        if what != "stop":
            assert isinstance(what, int)
            assert commands[what][0] == t  # forwarded at its arrival, 0 ns old
    forwarded = sorted(t for t, what in out.log if what != "stop")
    nexts: list[int | None] = [*forwarded[1:], None] if forwarded else []
    for t0, t1 in zip(forwarded, nexts, strict=True):
        end = t0 + 100 * MS
        if t1 is not None and t1 <= end + PERIOD:
            continue
        later = [t for t, what in out.log if what == "stop" and end < t <= end + PERIOD]
        assert later, f"no stop within one period after the source went stale at {end}"

"""The blending mux (pcrc_nodes/core/act/blend.py), tick by tick with the expected output beside
each tick, and as Hypothesis properties over interleavings of verdicts, commands and silences."""

from __future__ import annotations

import time

from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_msgs_py.authority import AuthorityConsumer, AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.share import ShareConsumer, ShareMsg, share_to_diagnostic_array
from pcrc_nodes.core.act.blend import (
    BlendMux,
    OutputKind,
    blend,
    effective_alpha,
    scale_to,
)
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.model.control import Authority

MS = 1_000_000
H, R = Authority.HUMAN, Authority.ROBOT
SOURCES = (MuxSource("operator", H), MuxSource("planner", R))
PERIOD = 8 * MS
TIMEOUT = 500 * MS
OP, PL = 0, 1
STOP, BLEND, NONE = OutputKind.STOP, OutputKind.BLEND, OutputKind.NONE


def bmux(hold_ms: int = 200) -> BlendMux:
    return BlendMux(SOURCES, MuxTiming(100 * MS, TIMEOUT, hold_ms * MS, PERIOD))


def test_verdicts_combine_to_stop_robot_or_alpha() -> None:
    """Nothing fresh in either consumer: stop; a conflict in either: alpha 1; else the share."""
    assert effective_alpha("none", 0.3, "HUMAN") is None
    assert effective_alpha("ok", 0.3, "timeout") is None
    assert effective_alpha("conflict", 1.0, "HUMAN") == 1.0
    assert effective_alpha("ok", 0.3, "conflict") == 1.0
    assert effective_alpha("ok", 0.3, "ROBOT") == 0.3


def test_blend_tick_by_tick() -> None:
    """First alpha: stop and hold; then a blend as soon as both sources have a new command,
    each command used once; a stale source: stops."""
    m = bmux()
    assert m.tick(None, 0).kind is STOP  # no alpha yet
    assert m.share(0.25, 10 * MS)  # first valid alpha: a switch, stop at once
    assert m.command(OP, (1.0, 0.0), 0.25, 20 * MS).kind is NONE  # inside the hold
    assert m.tick(0.25, 24 * MS).kind is STOP  # hold
    assert m.command(OP, (1.0, 0.0), 0.25, 212 * MS).kind is NONE  # no planner command yet
    assert m.tick(0.25, 216 * MS).kind is STOP  # no fresh planner command: stop
    out = m.command(PL, (5.0, 4.0), 0.25, 218 * MS)  # both new: the blend, at once
    assert out.kind is BLEND and out.values == (2.0, 1.0)  # 0.75 * (1, 0) + 0.25 * (5, 4)
    assert m.tick(0.25, 224 * MS).kind is NONE  # both fresh: no stop, nothing repeated
    assert m.command(PL, (1.0, 4.0), 0.3, 226 * MS).kind is NONE  # the operator's is used
    assert m.command(OP, (1.0, 0.0), 0.3, 230 * MS).values == (1.0, 1.2)
    assert m.tick(0.3, 332 * MS).kind is STOP  # operator's newest 102 ms old: stale
    assert m.status.used == [2, 2] and m.status.outputs == 2


def test_a_queued_command_is_as_old_as_its_arrival() -> None:
    """Freshness counts from the middleware's receive time, as in switch mode: a command read
    120 ms after it arrived is stale (no blend, the tick stops); a later read of an older
    arrival never makes a source look fresher."""
    m = bmux(hold_ms=0)
    m.share(0.5, 0)
    assert m.command(OP, (1.0,), 0.5, 200 * MS, rx_ns=200 * MS).kind is NONE
    assert m.command(PL, (3.0,), 0.5, 205 * MS, rx_ns=205 * MS).kind is BLEND  # fresh
    m.command(OP, (1.0,), 0.5, 330 * MS, rx_ns=215 * MS)  # queued 115 ms
    assert m.command(PL, (3.0,), 0.5, 331 * MS, rx_ns=210 * MS).kind is NONE  # both stale
    assert m.tick(0.5, 332 * MS).kind is STOP
    m.command(PL, (3.0,), 0.5, 342 * MS, rx_ns=100 * MS)  # an older arrival read later
    assert m.active(Authority.ROBOT, 343 * MS) is None  # its newest arrival is 210 ms
    m.command(PL, (3.0,), 0.5, 350 * MS, rx_ns=349 * MS)
    assert m.active(Authority.ROBOT, 351 * MS) == PL


def test_at_alpha_one_only_the_robot_matters() -> None:
    """alpha 1: a silent operator does not stop the planner's commands, passed exactly."""
    m = bmux(hold_ms=0)
    m.share(1.0, 0)
    assert m.command(PL, (0.1, 0.2, 0.3), 1.0, 4 * MS).values == (0.1, 0.2, 0.3)
    assert m.tick(1.0, 8 * MS).kind is NONE


def test_jump_is_a_switch_small_steps_are_not() -> None:
    """0.2 -> 0.4: blending on; 0.4 -> 1.0: a stop and the hold."""
    m = bmux(hold_ms=100)
    m.share(0.2, 0)
    m.command(OP, (0.0,), 0.2, 101 * MS)
    assert m.command(PL, (1.0,), 0.4, 101 * MS).values == (0.4,)
    assert m.share(1.0, 110 * MS)  # a jump: stop at once
    assert m.command(PL, (1.0,), 1.0, 112 * MS).kind is NONE  # in the hold
    assert m.tick(1.0, 120 * MS).kind is STOP
    assert m.command(PL, (1.0,), 1.0, 211 * MS).values == (1.0,)
    assert m.status.switches == 2


def test_scale_limits_the_norm_and_keeps_direction() -> None:
    """|u| <= limit, direction kept; within the limit unchanged."""
    assert scale_to((3.0, 4.0), 10.0) == (3.0, 4.0)
    assert scale_to((3.0, 4.0), 1.0) == (0.6000000000000001, 0.8)
    assert blend((1.0, -1.0), (3.0, 1.0), 0.5) == (2.0, 0.0)


# -- Hypothesis properties ---------------------------------------------------------------------

vec = st.lists(st.floats(-10.0, 10.0), min_size=3, max_size=3).map(tuple)
events = st.lists(
    st.tuples(
        st.integers(1, 40),  # ms since the previous event
        st.sampled_from(["op", "pl", "tick", "alpha", "silence"]),
        vec,
        st.floats(0.0, 1.0),
    ),
    min_size=1,
    max_size=120,
)


@settings(max_examples=300, deadline=None)
@given(events)
def test_each_output_component_lies_between_the_weighted_sources(evs) -> None:  # type: ignore[no-untyped-def]
    """Every blended component is between the two weighted sources' values used."""
    m = bmux(hold_ms=0)
    t, alpha = 0, 0.5
    cmd: dict[int, tuple[float, ...]] = {}
    for dt, kind, v, a in evs:
        t += dt * MS
        if kind in ("op", "pl"):
            i = OP if kind == "op" else PL
            out = m.command(i, v, alpha, t)
            cmd[i] = v
            if out.kind is BLEND:
                w = out.alpha
                assert w is not None
                for k, x in enumerate(out.values):
                    vals = [cmd[i][k] for i, wi in ((OP, 1 - w), (PL, w)) if wi > 0]
                    assert min(vals) <= x <= max(vals)
        elif kind == "alpha":
            alpha = a
            m.share(alpha, t)
        elif kind == "tick":
            m.tick(alpha, t)


@settings(max_examples=300, deadline=None)
@given(events)
def test_no_stale_source_is_used_between_zero_and_one(evs) -> None:  # type: ignore[no-untyped-def]
    """At 0 < alpha < 1 an output comes only while both sources' newest commands are fresh."""
    m = bmux(hold_ms=0)
    t, alpha = 0, 0.5
    rx: dict[int, int] = {}
    for dt, kind, v, a in evs:
        t += dt * MS
        if kind in ("op", "pl"):
            i = OP if kind == "op" else PL
            out = m.command(i, v, alpha, t)
            rx[i] = t
            if out.kind is BLEND and out.alpha is not None and 0.0 < out.alpha < 1.0:
                assert all(i in rx and t - rx[i] <= 100 * MS for i in (OP, PL))
        elif kind == "alpha":
            alpha = a
            m.share(alpha, t)
        elif kind == "tick":
            out = m.tick(alpha, t)
            if 0.0 < alpha < 1.0 and out.kind is not STOP and m.alpha == alpha:
                assert all(i in rx and t - rx[i] <= 100 * MS for i in (OP, PL))


def _signed_pair(seq: int, stamp: int, alpha: float, key: bytes, epoch: int):  # type: ignore[no-untyped-def]
    a = AuthorityMsg(stamp, seq, "/arb", "ROBOT" if alpha > 0 else "HUMAN", 0.0, "ROBOT", "", epoch)
    s = ShareMsg(stamp, seq, "/arb", alpha, 1.0, a.authority, epoch)
    return to_diagnostic_array(a, key), share_to_diagnostic_array(s, key)


@settings(max_examples=200, deadline=None)
@given(
    msgs=st.integers(1, 30),
    gap_ms=st.integers(1, 120),
    lose=st.sampled_from(["share", "authority", "both"]),
    alpha=st.floats(0.0, 1.0),
    phase=st.integers(0, PERIOD - 1),
)
def test_loss_of_alpha_or_authority_stops_within_timeout_plus_one_period(
    msgs: int, gap_ms: int, lose: str, alpha: float, phase: int
) -> None:
    """Signed share and authority through their consumers every gap; then one of them (or both)
    falls silent: the first stop comes by its last arrival + timeout + one output period."""
    key, epoch = b"k" * 32, time.time_ns()
    ac = AuthorityConsumer(source="/arb", timeout_ns=TIMEOUT, key=key)
    sc = ShareConsumer(source="/arb", timeout_ns=TIMEOUT, key=key)
    m = bmux(hold_ms=0)
    t, last = 0, {"share": 0, "authority": 0}
    for k in range(1, msgs + 1):
        t = k * gap_ms * MS
        arr_a, arr_s = _signed_pair(k, t, alpha, key, epoch)
        assert ac.offer(arr_a, t) is not None and sc.offer(arr_s, t) is not None
        last = {"share": t, "authority": t}
    # the source that keeps going
    keeps = {"share": "authority", "authority": "share"}.get(lose)
    lost_at = last["share"] if lose != "authority" else last["authority"]
    tick = lost_at + phase
    k = msgs
    stopped_at = None
    while tick <= lost_at + TIMEOUT + 2 * PERIOD:
        while keeps is not None and (k + 1) * gap_ms * MS <= tick:
            k += 1
            arr_a, arr_s = _signed_pair(k, k * gap_ms * MS, alpha, key, epoch)
            (ac if keeps == "authority" else sc).offer(
                arr_a if keeps == "authority" else arr_s, k * gap_ms * MS
            )
        v = sc.verdict(tick)
        a = effective_alpha(v.state, v.alpha, ac.state(tick))
        m.command(OP, (1.0, 1.0, 1.0), a, tick)
        m.command(PL, (2.0, 2.0, 2.0), a, tick)
        if m.tick(a, tick).kind is STOP and tick > lost_at:
            stopped_at = tick
            break
        tick += PERIOD
    assert stopped_at is not None
    assert stopped_at <= lost_at + TIMEOUT + PERIOD


class _Judge:
    """Switch mode's verdict on a genuine stream: the newest role until TIMEOUT passes."""

    def __init__(self) -> None:
        self.role: Authority | None = None
        self.at = 0

    def state(self, now_ns: int) -> str:
        if self.role is None:
            return "none"
        return "timeout" if now_ns - self.at > TIMEOUT else self.role.value


switch_events = st.lists(
    st.tuples(
        st.integers(0, 60),
        st.sampled_from(["op", "pl", "auth0", "auth1", "quiet"]),
        vec,
    ),
    min_size=1,
    max_size=150,
)


@settings(max_examples=300, deadline=None)
@given(switch_events, st.sampled_from([0, 200]))
def test_at_alpha_zero_or_one_blend_equals_switch_mode(evs, hold_ms: int) -> None:  # type: ignore[no-untyped-def]
    """alpha in {0, 1} (the switching arbiter's share): message for message, blend forwards
    exactly the commands switch mode forwards, when it does, and stops exactly when it stops
    (at a switch, at a lapse and on the output timer)."""
    timing = MuxTiming(100 * MS, TIMEOUT, hold_ms * MS, PERIOD)
    judge = _Judge()
    sw, bl = CommandMux(SOURCES, timing, judge), BlendMux(SOURCES, timing)
    t, next_tick, auth_rx, alpha = 0, PERIOD, None, 0.0
    forwards = 0

    def verdict(now: int) -> float | None:
        return alpha if auth_rx is not None and now - auth_rx <= TIMEOUT else None

    for dt, kind, v in evs:
        t += dt * MS
        while next_tick <= t:  # the output timer
            out = bl.tick(verdict(next_tick), next_tick)
            assert (out.kind is STOP) == sw.tick(next_tick)
            next_tick += PERIOD
        if kind.startswith("auth"):
            alpha = float(kind[-1])
            auth_rx = t
            judge.role, judge.at = (R if alpha == 1.0 else H), t
            sw.refresh(t)
            stop_now = sw.take_stop()
            assert bl.share(verdict(t), t) == stop_now
        elif kind in ("op", "pl"):
            i = OP if kind == "op" else PL
            fwd = sw.command(i, t) is Verdict.FORWARDED
            out = bl.command(i, v, verdict(t), t)
            assert bl.take_stop() == sw.take_stop()
            assert (out.kind is BLEND) == fwd
            if fwd:
                assert out.values == v
                forwards += 1

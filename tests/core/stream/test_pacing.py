"""Pacing a stamped stream: the player wakes only when a sample or a /clock is due, and still
sends every sample once, in stamp order, never early and at most one wake gap late, with
/clock non-decreasing, before any batch stamped past it, and a last /clock at the tail's end."""

from __future__ import annotations

import functools
import random
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.sim.anbot import simulate
from pcrc_nodes.core.stream.pacing import MIN_WAKE_GAP_NS, Pacer, PlayLoop, merge_streams

MS = 1_000_000
S = 1_000_000_000
#: 25 Hz, the players' default /clock rate
PERIOD = 40 * MS


@dataclass
class Recorder:
    """An Output that keeps what was sent, with the wake (elapsed wall ns) it was sent at."""

    wake: int = 0
    sent: list[tuple[str, int, int]] = field(default_factory=list)  # (kind, value, wake)

    def send_clock(self, sim_ns: int) -> None:
        self.sent.append(("clock", sim_ns, self.wake))

    def emit(self, i: int, stamp_ns: int) -> None:
        self.sent.append(("sample", stamp_ns, self.wake))

    def at(self, wake: int) -> list[tuple[str, int]]:
        return [(k, v) for k, v, w in self.sent if w == wake]


@functools.cache
def exp2_events() -> list[tuple[int, int, int]]:
    """The ANBOT exp2 scenario's merged (stamp, track, sample) events, as the cell simulator
    plays them (offset 10 s; tracks joint_states, nozzle_pose, handlebar_wrench, switches)."""
    scen = simulate("exp2", 0)
    assert list(scen.tracks) == ["joint_states", "nozzle_pose", "handlebar_wrench", "switches"]
    off = 10 * S
    per_track = [
        (np.round(t.times * S).astype(np.int64) + off).tolist() for t in scen.tracks.values()
    ]
    return merge_streams(per_track)


def exp2_stamps() -> list[int]:
    """The stamps of :func:`exp2_events`."""
    return [e[0] for e in exp2_events()]


def play(
    loop: PlayLoop, jitter_ns: int = 0, stalls: dict[int, int] | None = None, seed: int = 0
) -> tuple[Recorder, list[int]]:
    """Run the loop as a player would: wake at ``next_wake`` (late by up to ``jitter_ns``; at
    wake number k in ``stalls``, descheduled that many ns more) until finished."""
    rng = random.Random(seed)
    rec = Recorder()
    wakes = []
    wake = 0
    for k in range(10_000_000):
        rec.wake = wake
        wakes.append(wake)
        if loop.step(wake, rec):
            break
        nxt = loop.next_wake()
        assert nxt > wake, f"wake {k} at {wake} asks for {nxt}: no progress"
        wake = nxt + rng.randint(0, jitter_ns) + (stalls or {}).get(k, 0)
    return rec, wakes


def check_stream(rec: Recorder, pacer: Pacer, stamps: list[int], late_ns: int) -> None:
    """The stream invariants (see the module docstring), samples at most ``late_ns`` late."""
    samples = [(v, w) for k, v, w in rec.sent if k == "sample"]
    assert [v for v, _ in samples] == stamps  # every sample once, in stamp order
    for v, w in samples:
        assert pacer.sim_time(w) >= v  # never early
        assert w - pacer.wall_at(v) <= late_ns  # and not late
    clocks = [v for k, v, _ in rec.sent if k == "clock"]
    assert clocks == sorted(clocks)  # /clock never goes back
    last_clock = stamps[0] - 1
    for kind, v, _ in rec.sent:
        if kind == "clock":
            last_clock = v
        else:  # no sample stamped more than one clock period (sim) past the receivers' clock
            assert v - last_clock <= PERIOD * pacer.rate
    assert rec.sent[-1][:2] == ("clock", pacer.end_ns)  # the last /clock ends the tail


@pytest.mark.parametrize("rate", [1.0, 200.0])
def test_exp2_plays_every_stamp_in_order_waking_only_when_due(rate: float) -> None:
    """ANBOT exp2 (22 625 samples): stamps and /clock rules as with the old 2 ms poll; at rate 1
    the player wakes 200 times a sim second (the distinct stamps), not 500."""
    stamps = exp2_stamps()
    pacer = Pacer(stamps, rate, S)
    loop = PlayLoop(pacer, PERIOD)
    rec, wakes = play(loop, jitter_ns=300_000)
    check_stream(rec, pacer, stamps, MIN_WAKE_GAP_NS + 300_000)
    wall_s = wakes[-1] / S
    clocks = [w for k, _, w in rec.sent if k == "clock"]
    gaps = np.diff(clocks)
    # /clock at 25 Hz (wall) all along, tail included; late by one wake gap at most
    assert gaps.max() <= PERIOD + MIN_WAKE_GAP_NS + 300_000
    if rate == 1.0:
        distinct = len(set(stamps))
        assert distinct / (stamps[-1] - stamps[0]) * S == pytest.approx(200, abs=1)
        # one wake per distinct stamp (the /clock grid falls on sample stamps), plus the tail
        assert distinct <= len(wakes) <= distinct + round(1.0 * S / PERIOD) + 2
        assert len(wakes) / wall_s < 205  # the fixed 2 ms poll woke 500 times a second
    else:
        # batches: never two wakes closer than the old poll period
        assert np.diff(wakes).min() >= MIN_WAKE_GAP_NS
        assert len(wakes) <= wall_s * S / MIN_WAKE_GAP_NS + 1


def old_poll(pacer: Pacer) -> Recorder:
    """The players' loop before wake-on-due (PacedPlayer._step on a fixed 2 ms timer, /clock
    when 40 ms of wall passed since the last), as the reference the new loop is held to."""
    rec = Recorder(wake=0)
    clock_ns, last_clock = pacer.stamps[0] - 1, -PERIOD
    now = 0
    while True:
        rec.wake = now
        due = pacer.due(now)
        if due and pacer.stamps[due[-1]] - clock_ns > PERIOD * pacer.rate:
            last_clock, clock_ns = now, pacer.sim_time(now)
            rec.send_clock(clock_ns)
        for i in due:
            rec.emit(i, pacer.stamps[i])
        if now - last_clock >= PERIOD:
            last_clock, clock_ns = now, pacer.sim_time(now)
            rec.send_clock(clock_ns)
        if pacer.finished(now):
            rec.send_clock(pacer.sim_time(now))
            return rec
        now += MIN_WAKE_GAP_NS


@pytest.mark.parametrize("rate", [1.0, 200.0])
def test_exp2_samples_go_out_when_the_old_poll_sent_them(rate: float) -> None:
    """Against the old 2 ms poll on exp2: the same samples in the same order, each sent within
    one poll period of when the old loop sent it; the same first and last /clock."""
    stamps = exp2_stamps()
    old = old_poll(Pacer(stamps, rate, S))
    new, _ = play(PlayLoop(Pacer(stamps, rate, S), PERIOD))
    old_s = [(v, w) for k, v, w in old.sent if k == "sample"]
    new_s = [(v, w) for k, v, w in new.sent if k == "sample"]
    assert [v for v, _ in new_s] == [v for v, _ in old_s] == stamps
    lag = np.array([w for _, w in new_s]) - np.array([w for _, w in old_s])
    assert np.abs(lag).max() < MIN_WAKE_GAP_NS
    old_c = [v for k, v, _ in old.sent if k == "clock"]
    new_c = [v for k, v, _ in new.sent if k == "clock"]
    assert (new_c[0], new_c[-1]) == (old_c[0], old_c[-1]) == (stamps[0], stamps[-1] + S)
    assert new_c == sorted(new_c) and old_c == sorted(old_c)


def test_unheard_streams_get_no_wakes_of_their_own() -> None:
    """exp2 with nobody on the joints and the wrench (a C4 cell): 60 wakes a second (pose and
    switches) instead of 200; every sample still once, in order, never early; the heard ones
    on time, the unheard ones within a clock period."""
    events = exp2_events()
    stamps = [e[0] for e in events]
    pacer = Pacer(stamps, 1.0, S)
    loop = PlayLoop(pacer, PERIOD, streams=[e[1] for e in events])
    loop.unheard = {0, 2}
    rec, wakes = play(loop, jitter_ns=300_000)
    check_stream(rec, pacer, stamps, PERIOD + MIN_WAKE_GAP_NS + 300_000)
    sent = [w for k, _, w in rec.sent if k == "sample"]
    heard = [
        w - pacer.wall_at(st) for (st, k, _), w in zip(events, sent, strict=True) if k in (1, 3)
    ]
    assert max(heard) <= 300_000  # pose and switches exactly when due (+ the wake jitter)
    assert len(wakes) / (wakes[-1] / S) == pytest.approx(60, abs=2)


def test_a_stream_heard_again_gets_its_wakes_back() -> None:
    """Tick by tick: stream 1 unheard, its sample waits for the next wake; heard, it wakes."""
    s0 = S
    stamps = [s0, s0 + 10 * MS, s0 + 20 * MS, s0 + 30 * MS, s0 + 50 * MS]
    pacer = Pacer(stamps, 1.0, 0)
    loop = PlayLoop(pacer, PERIOD, streams=[0, 1, 0, 1, 1])
    rec = Recorder()

    def wake(at: int) -> list[tuple[str, int]]:
        rec.wake = at
        loop.step(at, rec)
        return rec.at(at)

    loop.unheard = {1}
    assert wake(0) == [("sample", s0), ("clock", s0)]
    assert loop.next_wake() == 20 * MS  # not 10 ms: that sample is on the unheard stream
    assert wake(20 * MS) == [("sample", s0 + 10 * MS), ("sample", s0 + 20 * MS)]
    assert loop.next_wake() == 40 * MS  # only the clock is left to wake for
    loop.unheard = set()  # a subscriber came
    assert loop.next_wake() == 30 * MS
    assert wake(30 * MS) == [("sample", s0 + 30 * MS)]
    assert loop.next_wake() == 40 * MS
    assert wake(40 * MS) == [("clock", s0 + 40 * MS)]
    assert loop.next_wake() == 50 * MS
    assert wake(50 * MS) == [("sample", s0 + 50 * MS), ("clock", s0 + 50 * MS)]  # the end
    assert loop.done


def test_descheduled_player_sends_clock_before_the_burst() -> None:
    """A stall of 0.5 s: one /clock first, then the whole burst, all samples still in order."""
    stamps = exp2_stamps()[:2000]  # ~10 s of exp2
    pacer = Pacer(stamps, 1.0, 200 * MS)
    rec, _ = play(PlayLoop(pacer, PERIOD), stalls={100: 500 * MS, 700: 300 * MS})
    check_stream(rec, pacer, stamps, 800 * MS)
    firsts = [i for i, (k, _, _) in enumerate(rec.sent) if k == "clock"]
    bursts = [i for i in firsts if i + 1 < len(rec.sent) and rec.sent[i + 1][0] == "sample"]
    big = [i for i in bursts if rec.sent[i][1] - rec.sent[i - 1][1] > 100 * MS]
    assert len(big) == 2  # one clock jump per stall, each followed by its burst


def test_play_loop_tick_by_tick() -> None:
    """Four samples, a 40 ms clock, a 50 ms tail; one stall; what each wake sends."""
    s0 = 5 * S
    stamps = [s0, s0 + 10 * MS, s0 + 20 * MS, s0 + 100 * MS]
    pacer = Pacer(stamps, 1.0, 50 * MS)
    loop = PlayLoop(pacer, PERIOD)
    rec = Recorder()
    assert loop.waiting_clock() == s0 - 1  # repeated while the player waits to start

    def wake(at: int) -> list[tuple[str, int]]:
        rec.wake = at
        loop.step(at, rec)
        return rec.at(at)

    assert wake(0) == [("sample", s0), ("clock", s0)]  # first sample, then its clock
    assert loop.next_wake() == 10 * MS  # the next sample
    assert wake(10 * MS) == [("sample", s0 + 10 * MS)]
    assert loop.next_wake() == 20 * MS
    assert wake(20 * MS) == [("sample", s0 + 20 * MS)]
    assert loop.next_wake() == 40 * MS  # nothing until the clock grid
    assert wake(41 * MS) == [("clock", s0 + 41 * MS)]  # late by 1 ms: the time it really is
    assert loop.next_wake() == 80 * MS  # the grid, not 40 ms after the late one
    # descheduled from 80 ms to 250 ms: sample 3 (100 ms) is 100 ms past the last /clock, so
    # /clock comes first (capped at the end: 100 + 50 ms tail); that ends the stream too
    assert wake(250 * MS) == [("clock", s0 + 150 * MS), ("sample", s0 + 100 * MS)]
    assert loop.done
    assert wake(300 * MS) == []  # finished: silence


def test_tail_keeps_the_clock_then_stops() -> None:
    """After the last sample /clock runs on each period until stamp + tail, once, then stops."""
    s0 = S
    pacer = Pacer([s0], 1.0, 100 * MS)
    loop = PlayLoop(pacer, PERIOD)
    rec, wakes = play(loop)
    assert wakes == [0, 40 * MS, 80 * MS, 100 * MS]
    assert [v - s0 for _, v, _ in rec.sent] == [0, 0, 40 * MS, 80 * MS, 100 * MS]
    assert [k for k, _, _ in rec.sent] == ["sample", "clock", "clock", "clock", "clock"]


def test_end_at_during_emit_ends_the_stream_there() -> None:
    """A closed-loop run that ends at sample 30: nothing after it, the tail from there."""
    s0 = S
    stamps = [s0 + k * 10 * MS for k in range(100)]
    pacer = Pacer(stamps, 1.0, 50 * MS)

    class Ending(Recorder):
        def emit(self, i: int, stamp_ns: int) -> None:
            super().emit(i, stamp_ns)
            if i == 30:
                pacer.end_at(stamp_ns)

    rec = Ending()
    loop = PlayLoop(pacer, PERIOD)
    wake = 0
    while True:
        rec.wake = wake
        if loop.step(wake, rec):
            break
        wake = loop.next_wake()
    assert [v for k, v, _ in rec.sent if k == "sample"] == stamps[:31]
    assert rec.sent[-1][:2] == ("clock", stamps[30] + 50 * MS)


def test_merge_streams_orders_by_stamp_then_stream() -> None:
    """Equal stamps keep the stream order; each event names its stream and sample."""
    assert merge_streams([[0, 20], [0, 10], [5]]) == [
        (0, 0, 0),
        (0, 1, 0),
        (5, 2, 0),
        (10, 1, 1),
        (20, 0, 1),
    ]


@settings(max_examples=200, deadline=None)
@given(
    rate=st.floats(0.01, 1000.0),
    start=st.integers(0, 10**12),
    later=st.integers(0, 10**11),
)
def test_wall_at_is_the_first_wall_time_the_stamp_is_due(
    rate: float, start: int, later: int
) -> None:
    """sim_time(wall_at(s)) >= s and one ns earlier it is not yet (for any rate)."""
    pacer = Pacer([start, start + later], rate, 0)
    e = pacer.wall_at(start + later)
    assert pacer.sim_time(e) >= start + later
    assert e == 0 or pacer.sim_time(e - 1) < start + later


def test_play_loop_rejects_a_bad_clock_period_or_stream_list() -> None:
    """A /clock period must be positive, and every sample needs its stream number."""
    with pytest.raises(ValueError, match="clock period"):
        PlayLoop(Pacer([0], 1.0), 0)
    with pytest.raises(ValueError, match="2 stream numbers for 1 samples"):
        PlayLoop(Pacer([0], 1.0), PERIOD, streams=[0, 1])

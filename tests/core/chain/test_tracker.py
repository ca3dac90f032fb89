"""TrackerCore tick by tick, without DDS: watermark ticks, the clock's delay, stale inputs,
no tick before the ROS clock, and pre-clock samples dropped when the clock shows them ahead."""

from __future__ import annotations

from pathlib import Path

from pcrc_nodes.core.chain.tracker import TrackerCore
from pcrc_nodes.core.model.casestudy import load_case_study

C4 = load_case_study(Path(__file__).resolve().parents[3] / "config" / "anbot_role_change.yaml")
MS = 1_000_000
S = 1000 * MS
NAMES = ("path_error", "bm", "bb")


def _core() -> TrackerCore:
    return TrackerCore(
        C4.fluid_place("a"),
        "a",
        100 * MS,
        tick_delay_ns=2 * S,
        stale_after_ns=500 * MS,
        future_tolerance_ns=1 * S,
    )


def _feed(core: TrackerCore, stamp: int, now: int, e: float = 0.0) -> list[int]:
    return [p.stamp_ns for p in core.signals(stamp, NAMES, (e, 1.0, 1.0), now)]


def test_ticks_follow_the_watermark() -> None:
    """A tick is computed as soon as every signal has data up to it."""
    c = _core()
    assert _feed(c, 10 * S, 10 * S) == [10 * S]  # sample on a tick: that tick
    assert _feed(c, 10 * S + 50 * MS, 10 * S) == []  # between ticks: nothing due
    assert _feed(c, 10 * S + 250 * MS, 10 * S) == [10_100 * MS, 10_200 * MS]  # two complete
    assert c.health.state["state"] == "tracking"


def test_the_clock_completes_a_tick_after_the_delay_and_stale_inputs_skip_it() -> None:
    """With an input silent, the clock computes the tick 2 s later; stale data skip it."""
    c = _core()
    _feed(c, 10 * S, 10 * S)
    assert c.clock(11 * S) == []  # 1 s later: not yet due
    assert [p.stamp_ns for p in c.clock(12_100 * MS)] == [10_100 * MS]  # due: 10.0's data
    ticks = [p.stamp_ns for p in c.clock(12_700 * MS)]  # 10.2 .. 10.7 s due
    assert ticks == [10_200 * MS, 10_300 * MS, 10_400 * MS, 10_500 * MS]  # 10.6, 10.7: stale
    assert c.health.rejected["tick.stale_input"] == 2
    assert c.health.state["state"].startswith("stale")


def test_no_tick_before_the_clock_then_samples_ahead_of_it_are_dropped() -> None:
    """Before /clock: held, no tick. When the clock starts, samples ahead of it go."""
    c = _core()
    assert _feed(c, 1_797_000_000 * S, 0) == []  # system-time stamp, no clock: held only
    assert c.health.state["state"].startswith("waiting for the ROS clock")
    assert _feed(c, 10 * S, 10 * S) == [10 * S]  # clock at 10 s: the stray sample is dropped
    assert c.health.rejected["signals.future_stamp"] == 1
    assert c.last_tick_ns == 10 * S

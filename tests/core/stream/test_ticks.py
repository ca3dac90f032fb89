"""Tick grid and held signals: which ticks are due, which sample each tick holds."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.stream.ticks import (
    NEVER,
    HeldSignals,
    TickEngine,
    TickGrid,
    hold_rows,
    hold_stream,
)

MS = 1_000_000


def test_due_ticks_wait_for_the_delay() -> None:
    """Tick T is due once the clock passes T + delay."""
    g = TickGrid(100 * MS, 50 * MS)
    assert g.due(1_049 * MS, None, 1_000 * MS) == ([], 0)
    assert g.due(1_050 * MS, None, 1_000 * MS) == ([1_000 * MS], 0)
    assert g.due(1_360 * MS, 1_000 * MS, 1_000 * MS) == ([1_100 * MS, 1_200 * MS, 1_300 * MS], 0)


def test_first_tick_is_the_first_grid_point_with_every_signal() -> None:
    """Signals starting off-grid start ticking at the next grid point."""
    g = TickGrid(100 * MS)
    ticks, _ = g.due(1_300 * MS, None, 1_020 * MS)
    assert ticks[0] == 1_100 * MS


def test_catch_up_is_bounded() -> None:
    """A clock jump forward skips old ticks instead of replaying thousands."""
    g = TickGrid(100 * MS, max_catch_up=5)
    ticks, skipped = g.due(10_000 * MS, 0, 0)
    assert len(ticks) == 5 and skipped == 95 and ticks[-1] == 10_000 * MS


def test_clock_going_back_yields_nothing() -> None:
    """No tick is computed twice when the clock jumps back."""
    g = TickGrid(100 * MS)
    assert g.due(500 * MS, 900 * MS, 0) == ([], 0)


def test_held_value_is_latest_at_or_before_tick_regardless_of_arrival() -> None:
    """A sample stamped after the tick is not used for it, even if it arrived first."""
    h = HeldSignals(["a"], keep_ns=1_000 * MS)
    assert h.add("a", 100 * MS, 1.0)
    assert h.add("a", 210 * MS, 3.0)
    assert h.held(200 * MS) == {"a": (100 * MS, 1.0)}
    assert h.held(50 * MS) is None
    assert not h.add("a", 150 * MS, 2.0), "out-of-order samples are refused"


def test_prune_keeps_what_future_ticks_need() -> None:
    """Pruning keeps the latest sample at or before the edge."""
    h = HeldSignals(["a"], keep_ns=0)
    for k in range(10):
        h.add("a", k * 100 * MS, float(k))
    h.prune(550 * MS)
    assert h.held(550 * MS) == {"a": (500 * MS, 5.0)}
    assert h.held(499 * MS) is None


def test_grid_with_an_origin() -> None:
    """A grid anchored at t0 (pcrc evaluate of a CSV) ticks at t0 + k step."""
    g = TickGrid(100 * MS, origin_ns=3_217 * MS)
    assert g.ceil(3_300 * MS) == 3_317 * MS
    assert g.floor(3_300 * MS) == 3_217 * MS
    assert g.due(0, None, 3_217 * MS, 3_450 * MS) == ([3_217 * MS, 3_317 * MS, 3_417 * MS], 0)


def test_engine_ticks_on_the_watermark_and_passes_over_gaps() -> None:
    """Step by step: a tick is due once every signal has data up to it."""
    e: TickEngine[float] = TickEngine(["a", "b"], 100 * MS)
    assert e.add("a", 0, 1.0) and e.due(NEVER) == ([], 0)  # b has nothing yet
    assert e.add("b", 50 * MS, 2.0) and e.due(NEVER) == ([], 0)  # first common tick: 100 ms
    assert e.add("a", 250 * MS, 3.0) and e.due(NEVER) == ([], 0)  # b only up to 50 ms
    e.add("b", 210 * MS, 4.0)
    ticks, _ = e.due(NEVER)  # watermark 210 ms: ticks 100 and 200 ms
    held = {"a": (0, 1.0), "b": (50 * MS, 2.0)}  # the latest at or before each tick
    assert ticks == [(100 * MS, held), (200 * MS, held)]
    assert e.last_ns == 200 * MS


def test_hold_rows_is_the_table_grid() -> None:
    """One stream of rows on t0 + k step, each tick holding the latest row at or before it."""
    rows = list(
        hold_rows([5 * MS, 60 * MS, 205 * MS, 305 * MS], ["r0", "r1", "r2", "r3"], 100 * MS)
    )
    assert rows == [(5 * MS, "r0"), (105 * MS, "r1"), (205 * MS, "r2"), (305 * MS, "r3")]


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 10**9),
    st.lists(st.integers(1, 60), min_size=1, max_size=30),
    st.sampled_from([10**8, 2 * 10**7, 7]),
)
def test_streamed_hold_equals_the_engine(t0: int, gaps: list[int], step: int) -> None:
    """One stream held lazily gives exactly the TickEngine's watermark ticks and rows (gaps of
    up to about 8 steps, on and off the grid)."""
    scale = max(step // 7, 1)
    stamps = list(itertools.accumulate([t0, *(g * scale for g in gaps)]))
    rows = [f"r{i}" for i in range(len(stamps))]
    engine: TickEngine[str] = TickEngine(("row",), step, origin_ns=stamps[0], max_catch_up=2**62)
    want = []
    for stamp, row in zip(stamps, rows, strict=True):
        assert engine.add("row", stamp, row)
        ticks, _ = engine.due(NEVER)
        want += [(t, held["row"][1]) for t, held in ticks]
    assert list(hold_stream(zip(stamps, rows, strict=True), step)) == want


def test_streamed_hold_is_lazy_over_a_huge_gap() -> None:
    """A gap of 10^12 ticks costs nothing until the ticks are asked for."""
    it = hold_stream([(1, "a"), (10**20, "b")], 10**8)
    assert [next(it) for _ in range(3)] == [(1, "a"), (10**8 + 1, "a"), (2 * 10**8 + 1, "a")]

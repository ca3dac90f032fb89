"""StampGuard: far-future stamps against the ROS clock or, before it starts, the system clock;
stamp order per stream; a stamp accepted before the clock is forgotten if the clock shows it
was ahead."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.stream.stamps import StampGuard, future_limit

S = 1_000_000_000
SYSTEM = 1_797_000_000 * S  # the system clock in these tests (December 2026)


def _guard(ordered: bool = True) -> StampGuard:
    return StampGuard(1 * S, ordered=ordered, system_ns=lambda: SYSTEM)


def test_future_limit_uses_ros_time_then_the_system_clock() -> None:
    """ROS time plus tolerance while it runs; the system clock's before it starts."""
    assert future_limit(10 * S, S, lambda: SYSTEM) == 11 * S
    assert future_limit(0, S, lambda: SYSTEM) == SYSTEM + S


def test_before_the_clock_far_future_is_rejected_and_genuine_data_flow() -> None:
    """Step by step, with the expected verdict beside each stamp."""
    g = _guard()
    assert g.check("s", SYSTEM + 200_000_000 * S, 0) == "future_stamp_system_clock"  # 2033
    assert g.check("s", 10 * S, 0) is None  # genuine, before /clock: accepted
    assert g.check("s", 10 * S, 10 * S) == "stamp_not_increasing"  # repeated
    assert g.check("s", 10 * S + 1, 10 * S) is None  # newer: accepted
    assert g.check("s", 12 * S, 10 * S) == "future_stamp"  # 2 s ahead of the clock
    assert g.check("s", 0, 10 * S) == "zero_or_negative_stamp"


def test_a_stamp_accepted_before_the_clock_is_forgotten_if_ahead_of_it() -> None:
    """A system-time stamp accepted before a sim clock starts cannot lock the stream."""
    g = _guard()
    assert g.check("s", SYSTEM - S, 0) is None  # plausible against the system clock
    assert g.check("s", 10 * S, 10 * S) is None  # the clock starts at 10 s: forgotten
    assert g.forgotten == 1
    assert g.check("s", 10 * S, 10 * S) == "stamp_not_increasing"  # order holds again


def test_clock_jump_back_keeps_rejecting_old_data() -> None:
    """Stamps accepted under a running clock stay: a clock jumping back does not reopen them."""
    g = _guard()
    assert g.check("s", 100 * S, 100 * S) is None
    assert g.check("s", 70 * S, 70 * S) == "stamp_not_increasing"


def test_unordered_topics_check_only_the_future() -> None:
    """Several publishers share a topic (pcrc/signals): no order across them."""
    g = _guard(ordered=False)
    assert g.check("s", 10 * S, 10 * S) is None
    assert g.check("s", 9 * S, 10 * S) is None
    assert g.check("s", 20 * S, 10 * S) == "future_stamp"


@settings(max_examples=200, deadline=None)
@given(
    stamps=st.lists(st.integers(-3, 40), max_size=30),
    split=st.integers(0, 30),
    ordered=st.booleans(),
)
def test_replayed_is_check_at_each_stamp(stamps: list[int], split: int, ordered: bool) -> None:
    """The replay's drop rule, all at once, is check() message by message with ROS time at
    each message's stamp (in two batches, so the newest carries over)."""
    one, many = _guard(ordered), _guard(ordered)
    want = [one.check("s", t, max(t, 1)) is None for t in stamps]
    got = [
        *many.replayed("s", np.array(stamps[:split], dtype=np.int64)).tolist(),
        *many.replayed("s", np.array(stamps[split:], dtype=np.int64)).tolist(),
    ]
    assert got == want
    assert many.last == one.last

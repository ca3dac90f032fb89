"""Live equals offline for the Jexo cell, with bad input: a bag holding the messages the
assist node must reject (repeated and old stamps, NaNs, wrong shapes, encodings and kinds, a
reaction whose header.frame_id names another kind than its kind value) replays, both decoder
paths, to the authority the node publishes when its subscription callbacks are handed the
same messages in the bag's order, with the same counted rejections (no DDS traffic)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rclpy.context import Context
from rclpy.subscription import Subscription

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_nodes.bags.jexo import JexoInputs, read_inputs, replay_series
from pcrc_nodes.nodes.jexo_assist_node import JexoAssistNode
from tests.helpers.bags import read_bag
from tests.helpers.jexo_faults import faulted_bag

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

_NS = 1_000_000_000


def _through_node(bag: Path, context: Context) -> tuple[list[tuple[int, str, str]], Any]:
    """(stamp, authority, reason) of every authority message the node publishes when handed
    the bag's messages in order, and the node's health counters."""
    n = JexoAssistNode(context=context)
    published: list[tuple[int, str, str]] = []

    def capture(arr: Any) -> None:
        m = from_diagnostic_array(arr)
        published.append((m.stamp_ns, m.authority, m.reason))

    n.pub_auth.publish = capture  # type: ignore[method-assign]
    # the node's subscription callbacks (subscribe()'s decode and stamp checks included)
    subs = {s.topic_name: s for s in n.subscriptions}
    handlers = {
        f"/jexo{t}": subs[t]
        for t in (
            "/grip/frame",
            "/grip/reaction",
            "/pcrc/arbiter/authority",
            "/jexo/laser/pose",
            "/handlebar/wrench",
        )
    }
    try:
        for e in read_bag(bag):
            if (sub := handlers.get(e.topic)) is None:
                continue
            if sub._callback_type is Subscription.CallbackType.WithMessageInfo:
                sub.callback(e.msg, None)  # judged on arrival (the confidence decision)
            else:
                sub.callback(e.msg)
        return published, n.health.counts
    finally:
        n.destroy_node()


@pytest.fixture(scope="module")
def faulted(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, int]]:
    """The faulted bag, written once for this module."""
    return faulted_bag(tmp_path_factory.mktemp("jexo"))


@pytest.mark.parametrize("decoder", ["fast", "full"])
def test_a_faulted_bag_replays_to_what_the_node_publishes_and_rejects(
    faulted: tuple[Path, dict[str, int]], context: Context, decoder: Any
) -> None:
    """Per tick the replay's authority and reason are the node's; its counted rejections
    (and acceptances) are the node's, and exactly the faults'; the relabelled human-started
    event still hands over by A2 (its kind value), never A3."""
    bag, want = faulted
    published, counts = _through_node(bag, context)
    series = replay_series(bag, decoder=decoder)
    replayed = [
        (round(t * _NS), a, r)
        for t, a, r in zip(series["t"], series["authority"], series["reason"], strict=True)
    ]
    assert len(replayed) > 1200 and replayed == published
    assert series["rejected"] == dict(counts.rejected) == want
    inputs: JexoInputs = read_inputs(bag, decoder=decoder)
    assert inputs.counts.accepted == counts.accepted
    rules = {r.split(":")[0] for _, a, r in published if a == "HUMAN"}
    assert {"A2", "A3"} <= rules
    first_handover = next(r for _, a, r in published if a == "HUMAN" and r[:2] in ("A2", "A3"))
    assert first_handover.startswith("A2")


def test_the_fast_path_equals_the_rosbags_path_on_the_faulted_bag(
    faulted: tuple[Path, dict[str, int]],
) -> None:
    """The same events, in the same order, and the same counters both ways."""
    bag, _ = faulted
    fast, full = read_inputs(bag), read_inputs(bag, decoder="full")
    assert [(s, c) for s, c, _ in fast.events] == [(s, c) for s, c, _ in full.events]
    for (_, _, a), (_, _, b) in zip(fast.events, full.events, strict=True):
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
    assert fast.counts.rejected == full.counts.rejected
    assert fast.counts.accepted == full.counts.accepted

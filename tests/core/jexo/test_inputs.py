"""A Jexo replay's stamp checks on the assist node's inputs (the rule subscribe() applies live):
message by message with the expected outcome beside each step, and a whole stream at once (the
fast replay's) giving the same outcomes, counts and newest stamps as message by message."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.jexo.inputs import GRIP_FRAME, HANDLEBAR, LASER_POSE, AssistInputs


def test_each_rule_step_by_step() -> None:
    """Each stream's stamps must increase against its last accepted one; streams are apart;
    every rejection is counted under the input's name and the stamp rule's reason."""
    a = AssistInputs()
    assert a.stamp(GRIP_FRAME, 10)  # first frame: accepted
    a.frame(10)
    assert not a.stamp(GRIP_FRAME, 10)  # same stamp: stamp_not_increasing
    assert not a.stamp(GRIP_FRAME, 5)  # older: stamp_not_increasing
    assert a.stamp(GRIP_FRAME, 11)  # newer than the last accepted: accepted
    a.frame(11)
    assert a.stamp(HANDLEBAR, 5)  # another stream: its own last stamp
    a.force(5)
    assert not a.stamp(LASER_POSE, 0)  # zero_or_negative_stamp
    assert a.stamp(LASER_POSE, 3)
    a.reaction()
    a.confidence()
    a.reject("reaction", "bad_kind", "kind = 0.5")
    assert dict(a.counts.rejected) == {
        "grip_frame.stamp_not_increasing": 2,
        "laser_pose.zero_or_negative_stamp": 1,
        "reaction.bad_kind": 1,
    }
    assert dict(a.counts.accepted) == {
        "grip_frame": 2,
        "handlebar": 1,
        "reaction": 1,
        "confidence": 1,
    }
    assert (a.last_frame_ns, a.last_force_ns) == (11, 5)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.integers(-3, 12), max_size=14),
    st.one_of(st.none(), st.integers(-3, 12)),
)
def test_a_whole_stream_at_once_is_the_rules_message_by_message(
    stamps: list[int], start: int | None
) -> None:
    """stamps / frames / forces of a stream (the fast replay's) give each message's outcome
    of stamp / frame / force in turn, the same counters and the same newest stamps, from any
    state."""
    one, batch = AssistInputs(), AssistInputs()
    if start is not None:
        for x in (one, batch):
            for what in (GRIP_FRAME, HANDLEBAR):
                x.stamp(what, start)
    s = np.array(stamps, dtype=np.int64)
    want = []
    for what, accept in ((GRIP_FRAME, one.frame), (HANDLEBAR, one.force)):
        got = [one.stamp(what, t) for t in stamps]
        for t, ok in zip(stamps, got, strict=True):
            if ok:
                accept(t)
        want.append(got)
    frames = batch.stamps(GRIP_FRAME, s)
    batch.frames(s[frames])
    forces = batch.stamps(HANDLEBAR, s)
    batch.forces(s[forces])
    assert [frames.tolist(), forces.tolist()] == want
    assert batch.counts.accepted == one.counts.accepted
    assert batch.counts.rejected == one.counts.rejected
    assert (batch.last_frame_ns, batch.last_force_ns) == (one.last_frame_ns, one.last_force_ns)

"""The assist node's acceptance rules (one copy for the node and the bag replay): message by
message with the expected outcome beside each step, and a whole stream at once (the
replay's) giving the same outcomes and counts as message by message."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.jexo.inputs import AssistInputs


def test_each_rule_step_by_step() -> None:
    """Frames and F_H must increase (against the last accepted), F_H and poses be finite;
    every rejection is counted under the node's name and reason."""
    a = AssistInputs()
    assert a.frame(10)  # first frame: accepted
    assert not a.frame(10)  # same stamp: old_stamp
    assert not a.frame(5)  # older: old_stamp
    assert a.frame(11)  # newer than the last accepted: accepted
    assert a.force(0, 1.0, 0.0, 0.0)  # a first sample stamped 0: accepted (no stamp rule)
    assert not a.force(0, 1.0, 0.0, 0.0)  # repeated stamp: bad_sample
    assert not a.force(1, math.nan, 0.0, 0.0)  # NaN: bad_sample, and not the newest stamp
    assert a.force(1, 0.0, 0.0, -2.0)  # so stamp 1 is still new: accepted
    assert not a.pose(math.inf, 0.0)  # non_finite
    assert a.pose(0.5, -0.3)  # accepted, not counted
    a.reaction()
    a.confidence()
    a.reject("reaction", "bad_kind", "kind = 0.5")
    assert dict(a.counts.rejected) == {
        "grip_frame.old_stamp": 2,
        "handlebar.bad_sample": 2,
        "laser_pose.non_finite": 1,
        "reaction.bad_kind": 1,
    }
    assert dict(a.counts.accepted) == {
        "grip_frame": 2,
        "handlebar": 2,
        "reaction": 1,
        "confidence": 1,
    }


values = st.sampled_from([0.0, 1.5, -2.0, math.nan, math.inf, -math.inf])


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.integers(-3, 12), values, values, values), max_size=12),
    st.one_of(st.none(), st.integers(-3, 12)),
)
def test_a_whole_stream_at_once_is_the_rules_message_by_message(
    samples: list[tuple[int, float, float, float]], start: int | None
) -> None:
    """frames / forces / poses of a stream (the replay's) give each message's outcome of
    frame / force / pose in turn, the same counters and the same newest stamps, from any
    state."""
    one, batch = AssistInputs(), AssistInputs()
    if start is not None:
        for x in (one, batch):
            x.frame(start)
            x.force(start, 0.0, 0.0, 0.0)
    stamps = np.array([s for s, *_ in samples], dtype=np.int64)
    f = np.array([v for _, *v in samples], dtype=float).reshape(len(samples), 3)
    want_frames = [one.frame(s) for s in stamps.tolist()]
    want_forces = [one.force(s, *v) for s, v in zip(stamps.tolist(), f.tolist(), strict=True)]
    want_poses = [one.pose(x, y) for x, y, _ in f.tolist()]
    assert batch.frames(stamps).tolist() == want_frames
    assert batch.forces(stamps, f).tolist() == want_forces
    assert batch.poses(f[:, :2]).tolist() == want_poses
    assert batch.counts.accepted == one.counts.accepted
    assert batch.counts.rejected == one.counts.rejected
    assert (batch.last_frame_ns, batch.last_force_ns) == (one.last_frame_ns, one.last_force_ns)

"""Authority messages and the consumer's integrity checks."""

from __future__ import annotations

from pcrc_msgs_py.authority import (
    AuthorityConsumer,
    AuthorityMsg,
    from_diagnostic_array,
    to_diagnostic_array,
)

MS = 1_000_000


def _msg(seq: int, stamp: int, authority: str = "HUMAN", source: str = "/cell/arbiter"):
    return to_diagnostic_array(
        AuthorityMsg(stamp, seq, source, authority, 12.5, authority, "model")
    )


def test_round_trip() -> None:
    """Encode then decode gives the same decision."""
    m = AuthorityMsg(123, 7, "/a", "ROBOT", -3.25, "ROBOT", "model: Omega < 0")
    assert from_diagnostic_array(to_diagnostic_array(m)) == m


def test_consumer_rejects_repeated_old_and_out_of_order() -> None:
    """Only increasing sequence numbers with non-decreasing stamps are accepted."""
    c = AuthorityConsumer(source="/cell/arbiter")
    assert c.offer(_msg(1, 100), 0) is not None
    assert c.offer(_msg(1, 100), 1) is None
    assert c.offer(_msg(0, 100), 2) is None
    assert c.offer(_msg(2, 50), 3) is None
    assert c.offer(_msg(3, 100, source="/intruder"), 4) is None
    assert c.offer(_msg(3, 200), 5) is not None
    assert c.rejected == {"repeated": 1, "out_of_order": 1, "old_stamp": 1, "wrong_source": 1}
    assert c.accepted == 2


def test_consumer_times_out_to_robot() -> None:
    """A silent arbiter leaves the consumer with the robot in control."""
    c = AuthorityConsumer(timeout_ns=500 * MS)
    assert c.robot_in_control(0)
    c.offer(_msg(1, 100), 0)
    assert not c.robot_in_control(499 * MS)
    assert c.robot_in_control(501 * MS)


def test_consumer_rejects_garbage() -> None:
    """A message that is not an authority decision is counted, not obeyed."""
    arr = _msg(1, 1)
    arr.status[0].message = "MAYBE"
    c = AuthorityConsumer()
    assert c.offer(arr, 0) is None
    assert c.rejected == {"bad_authority": 1}
    assert c.robot_in_control(0)

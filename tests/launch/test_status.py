"""The status line names the streams a node is rejecting, and clears once they stop."""

from __future__ import annotations

from pcrc_nodes.launch.status import CellStatus, RejectionWatch


def test_rejection_shows_while_counts_rise_and_clears_after() -> None:
    """Report by report, the expected status beside each."""
    w = RejectionWatch("/anbot")
    st = CellStatus(rejecting=w.rejecting)
    tracker = "/anbot/tracker_a"
    w.report(tracker, {"accepted.bm": "5"})
    assert "rejecting" not in st.line()  # nothing rejected
    reason = "signals.future_stamp_system_clock: stamp 1988000000.000 s"
    w.report(tracker, {"rejected.signals.future_stamp_system_clock": "1", "last_rejected": reason})
    st.reason = "model: Omega >= 0"
    line = st.line()  # the stream and its reason, named before the arbiter's reason
    assert "| rejecting: tracker_a signals.future_stamp_system_clock | model: Omega" in line
    w.report(tracker, {"rejected.signals.future_stamp_system_clock": "1", "last_rejected": reason})
    assert "rejecting" not in st.line()  # no new rejection: genuine data flow again
    w.report("/other/tracker_a", {"rejected.x.y": "9", "last_rejected": "x.y"})
    assert "rejecting" not in st.line()  # another cell's node is not ours

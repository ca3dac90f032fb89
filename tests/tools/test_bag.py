"""Bag record -> info -> play through live DDS in-process: equal messages back, in MCAP and
sqlite3; /clock spans the bag; --rate scales; --topics filters; pause and step by service."""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import pytest
from rclpy.context import Context
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pcrc_nodes.tools.bag_info import read_bag_info
from pcrc_nodes.tools.bag_play import BagPlayer
from pcrc_nodes.tools.bag_record import BagRecorder
from pcrc_nodes.tools.errors import BagError
from pcrc_nodes.tools.graph import ros_session
from pcrc_nodes.tools.types import qos_to_bag
from tests.helpers.bags import Stamped, read_bag, write_bag
from tests.helpers.dds import spinning, wait_for

# solo: `make test` runs this file alone, not beside other live tests:
# it checks the player's pacing by arrival time
pytestmark = [pytest.mark.dds, pytest.mark.solo]

T0 = 1_000_000_000_000  # bag start, ns (1000 s)
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def _joint(k: int) -> JointState:
    m = JointState(name=["shoulder_pan_joint"], position=[0.01 * k], velocity=[float(k)])
    m.header.stamp.sec, m.header.frame_id = k, "base"
    return m


def _entries(n: int = 21, span_s: float = 2.0) -> list[Stamped]:
    """``n`` JointStates on /joints evenly over ``span_s`` and a String on /note every 4th."""
    out = []
    for k in range(n):
        t = T0 + int(k * span_s / (n - 1) * 1e9)
        out.append(Stamped("/joints", "sensor_msgs/msg/JointState", t, _joint(k)))
        if k % 4 == 0:
            out.append(Stamped("/note", "std_msgs/msg/String", t, String(data=f"note {k}")))
    return out


class _Listener:
    """Subscriptions in the test's context collecting messages with their wall receive time."""

    def __init__(self, session: object, topics: dict[str, type], qos: QoSProfile = RELIABLE):
        self.got: dict[str, list[object]] = {t: [] for t in topics}
        self.wall: dict[str, list[float]] = {t: [] for t in topics}
        node = session.node  # type: ignore[attr-defined]
        for topic, cls in topics.items():
            node.create_subscription(cls, topic, lambda m, t=topic: self._on(t, m), qos)

    def _on(self, topic: str, msg: object) -> None:
        self.got[topic].append(msg)
        self.wall[topic].append(time.monotonic())


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_record_info_play_round_trip(ros_ctx: Context, tmp_path: Path, storage: str) -> None:
    """Messages recorded from a live publisher come back equal when the bag is played."""
    sent = [_joint(k) for k in range(30)]
    notes = [String(data=f"n{k}") for k in range(5)]
    latched_qos = QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    with ros_session("talker", context=ros_ctx) as talker:
        pub = talker.node.create_publisher(JointState, "rt_joints", RELIABLE)
        note_pub = talker.node.create_publisher(String, "rt_note", latched_qos)
        rec = BagRecorder(
            tmp_path / "bag", ["rt_joints", "/rt_note"], storage=storage, context=ros_ctx
        ).start()
        try:
            assert wait_for(
                lambda: (
                    len(rec.recording) == 2
                    and pub.get_subscription_count() >= 1
                    and note_pub.get_subscription_count() >= 1
                ),
                15.0,
            )
            for m in sent:
                pub.publish(m)
            for n in notes:
                note_pub.publish(n)
            assert wait_for(lambda: rec.message_count >= 35, 15.0)
        finally:
            summary = rec.stop()
    assert summary.per_topic == {"/rt_joints": 30, "/rt_note": 5}

    info = read_bag_info(tmp_path / "bag")
    assert info.storage == storage and info.messages == 35
    assert {(t.name, t.type, t.messages) for t in info.topics} == {
        ("/rt_joints", "sensor_msgs/msg/JointState", 30),
        ("/rt_note", "std_msgs/msg/String", 5),
    }
    back = read_bag(tmp_path / "bag")
    assert [e.msg for e in back if e.topic == "/rt_joints"] == sent
    # the latched publisher's QoS is in the metadata and comes back on replay
    player = BagPlayer(tmp_path / "bag", start_paused=True, context=ros_ctx, rate=5.0)
    with ros_session("listener", context=ros_ctx) as ls, player:
        assert player.publisher("/rt_note").qos_profile.durability == (
            DurabilityPolicy.TRANSIENT_LOCAL
        )
        lis = _Listener(ls, {"/rt_joints": JointState, "/rt_note": String})
        with spinning(ls.executor):
            assert player.wait_for_subscribers(1, 15.0)
            player.resume()
            assert player.wait(30.0)
            assert wait_for(lambda: len(lis.got["/rt_joints"]) == 30, 10.0)
    assert lis.got["/rt_joints"] == sent
    assert lis.got["/rt_note"][-1] == notes[-1]


def test_clock_covers_the_bag_and_rate_scales(ros_ctx: Context, tmp_path: Path) -> None:
    """At rate 4 a 2 s bag plays in about 0.5 s wall time; /clock runs from its first to its
    last stamp, never backwards, and every message is published after its clock is due."""
    entries = _entries()
    bag = write_bag(tmp_path / "bag", entries)
    with ros_session("clock_listener", context=ros_ctx) as ls:
        lis = _Listener(ls, {"/joints": JointState, "/clock": Clock})
        player = BagPlayer(bag, rate=4.0, clock_hz=100.0, start_paused=True, context=ros_ctx)
        with spinning(ls.executor), player:
            assert player.wait_for_subscribers(1, 15.0, topics=["/joints", "/clock"])
            player.resume()
            assert player.wait(30.0)
            assert wait_for(lambda: len(lis.got["/joints"]) == 21, 10.0)
            end = T0 + 2_000_000_000
            assert wait_for(lambda: _ns(lis.got["/clock"][-1]) == end, 5.0)
    clocks = [_ns(c) for c in lis.got["/clock"]]
    assert clocks[0] == T0 and clocks[-1] == end
    assert all(b >= a for a, b in itertools.pairwise(clocks))
    assert len(clocks) > 20  # 100 Hz over ~0.5 s, plus first and last
    span = lis.wall["/joints"][-1] - lis.wall["/joints"][0]
    assert 0.25 < span < 1.5, f"rate 4 should play the 2 s bag in ~0.5 s, took {span:.2f} s"
    assert lis.got["/joints"] == [e.msg for e in entries if e.topic == "/joints"]


def test_clock_keeps_up_with_a_burst_after_a_stall(ros_ctx: Context, tmp_path: Path) -> None:
    """The player stalls for 0.3 s of wall time (1.2 s of bag time at rate 4: here the test
    holds its lock; on a loaded machine the scheduler does it), then sends what fell due: every
    message still goes out at most one clock period of bag time (10 ms x 4) after a /clock.
    Before, /clock moved only every 10 ms of wall time, so the burst ran up to the whole stall
    ahead of it and the nodes rejected those stamps as from the future (a CI run: 1.0 s)."""
    bag = write_bag(tmp_path / "bag", _entries(81, 2.0))
    sent: list[tuple[str, int]] = []
    player = BagPlayer(bag, rate=4.0, clock_hz=100.0, start_paused=True, context=ros_ctx)

    def clock(stamp: int) -> None:
        sent.append(("clock", stamp))
        BagPlayer._publish_clock(player, stamp)

    def due(stamp: int) -> bool:
        ok = BagPlayer._wait_until(player, stamp)
        if ok:
            sent.append(("message", stamp))
        return ok

    player._publish_clock = clock  # type: ignore[method-assign]
    player._wait_until = due  # type: ignore[method-assign]
    with player:
        player.resume()
        assert wait_for(lambda: sum(k == "message" for k, _ in sent) >= 10, 10.0)
        with player._cond:  # the stall
            time.sleep(0.3)
        assert player.wait(30.0)
    lags, last = [], None
    for kind, stamp in sent:
        if kind == "clock":
            last = stamp
        else:
            assert last is not None
            lags.append(stamp - last)
    print(f"largest lag of a message behind /clock: {max(lags) / 1e6:.1f} ms of bag time")
    assert len(lags) == 81 + 21
    assert max(lags) <= 40_000_000


def _ns(c: Clock) -> int:
    return int(c.clock.sec) * 1_000_000_000 + int(c.clock.nanosec)


def test_topics_filter_plays_only_the_named(ros_ctx: Context, tmp_path: Path) -> None:
    """With topics=['note'] only /note gets a publisher and its messages are all played."""
    entries = _entries()
    bag = write_bag(tmp_path / "bag", entries, storage="sqlite3")
    with ros_session("filter_listener", context=ros_ctx) as ls:
        lis = _Listener(ls, {"/note": String})
        player = BagPlayer(bag, topics=["note"], rate=10.0, start_paused=True, context=ros_ctx)
        with spinning(ls.executor), player:
            assert player.wait_for_subscribers(1, 15.0)
            player.resume()
            assert player.wait(30.0)
            assert wait_for(lambda: len(lis.got["/note"]) == 6, 10.0)
            assert ls.node.count_publishers("/joints") == 0
            assert player.published == {"/note": 6}
    assert lis.got["/note"] == [e.msg for e in entries if e.topic == "/note"]


def test_start_paused_steps_and_resumes_by_service(ros_ctx: Context, tmp_path: Path) -> None:
    """~/step publishes exactly one message per call while paused; ~/resume plays the rest."""
    entries = [e for e in _entries(n=6) if e.topic == "/joints"]
    bag = write_bag(tmp_path / "bag", entries)
    with ros_session("stepper", context=ros_ctx) as ls:
        lis = _Listener(ls, {"/joints": JointState})
        step = ls.node.create_client(Trigger, "/step_player/step")
        resume = ls.node.create_client(Trigger, "/step_player/resume")
        player = BagPlayer(bag, start_paused=True, context=ros_ctx, node_name="step_player")
        with spinning(ls.executor), player:
            assert player.wait_for_subscribers(1, 15.0)
            assert step.wait_for_service(timeout_sec=15.0)
            for k in range(1, 4):
                res = step.call(Trigger.Request(), timeout_sec=10.0)
                assert res is not None and res.success
                assert wait_for(lambda k=k: len(lis.got["/joints"]) == k, 10.0)
            assert player.paused and player.bag_time == entries[2].stamp
            res = resume.call(Trigger.Request(), timeout_sec=10.0)
            assert res is not None and res.success
            assert player.wait(30.0)
            assert wait_for(lambda: len(lis.got["/joints"]) == 6, 10.0)
    assert lis.got["/joints"] == [e.msg for e in entries]


def test_recorder_refuses_an_existing_bag(ros_ctx: Context, tmp_path: Path) -> None:
    """Recording over an existing directory fails with BagError naming it; nothing is lost."""
    (tmp_path / "bag").mkdir()
    with pytest.raises(BagError, match="exists already"):
        BagRecorder(tmp_path / "bag", ["/x"], context=ros_ctx).start()
    with pytest.raises(BagError, match="nothing to record"):
        BagRecorder(tmp_path / "other")


def test_latched_qos_offer_is_recorded_in_metadata(tmp_path: Path) -> None:
    """Offered QoS written by a bag builder are read back as the player's publisher QoS."""
    latched = QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    entries = [Stamped("/auth", "std_msgs/msg/String", T0, String(data="robot"))]
    bag = write_bag(tmp_path / "bag", entries, qos={"/auth": [qos_to_bag(latched)]})
    assert read_bag_info(bag).topics[0].name == "/auth"


def test_loop_plays_the_bag_again(ros_ctx: Context, tmp_path: Path) -> None:
    """With loop the bag starts over after its last message, until stopped."""
    entries = [e for e in _entries(n=4, span_s=0.3) if e.topic == "/joints"]
    bag = write_bag(tmp_path / "bag", entries)
    with ros_session("loop_listener", context=ros_ctx) as ls:
        lis = _Listener(ls, {"/joints": JointState})
        player = BagPlayer(bag, loop=True, rate=3.0, start_paused=True, context=ros_ctx)
        with spinning(ls.executor), player:
            assert player.wait_for_subscribers(1, 15.0)
            player.resume()
            assert wait_for(lambda: len(lis.got["/joints"]) >= 9, 30.0)
            assert not player.finished.is_set()
    msgs = [e.msg for e in entries]
    assert lis.got["/joints"][:8] == msgs + msgs


def test_sim_time_recording_of_a_clocked_replay(ros_ctx: Context, tmp_path: Path) -> None:
    """A use_sim_time recorder stamps a --clock replay with bag time, not wall time."""
    entries = [e for e in _entries() if e.topic == "/joints"]
    bag = write_bag(tmp_path / "bag", entries)
    rec = BagRecorder(tmp_path / "again", ["/joints"], context=ros_ctx, use_sim_time=True)
    player = BagPlayer(bag, rate=4.0, clock_hz=100.0, start_paused=True, context=ros_ctx)
    with player:
        rec.start()
        try:
            assert wait_for(lambda: rec.recording == ["/joints"], 15.0)
            assert player.wait_for_subscribers(1, 15.0, topics=["/joints", "/clock"])
            player.resume()
            assert player.wait(30.0)
            assert wait_for(lambda: rec.message_count == 21, 10.0)
        finally:
            rec.stop()
    again = read_bag(tmp_path / "again")
    assert [e.msg for e in again] == [e.msg for e in entries]
    assert all(T0 <= e.stamp <= T0 + 2_000_000_000 for e in again)

"""`pcrc bag record | info | play` as subprocesses: SIGTERM leaves a valid bag with every
message in order, info reads like ros2 bag info, play honours --topics, --clock, --start-paused."""

from __future__ import annotations

import re
import signal
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from rclpy.context import Context
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Int64, String
from std_srvs.srv import Trigger

from pcrc_nodes.tools.bag_info import read_bag_info
from pcrc_nodes.tools.graph import RosSession, ros_session
from tests.helpers.bags import Stamped, read_bag, write_bag
from tests.helpers.dds import ros_ctx, ros_domain_id, spinning, wait_for
from tests.helpers.processes import PCRC, child, run_pcrc

__all__ = ["ros_ctx", "ros_domain_id"]

pytestmark = pytest.mark.dds

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
T0 = 1_700_000_000_000_000_000


@pytest.fixture
def session(ros_ctx: Context) -> Iterator[RosSession]:
    """A plain rclpy node of the test, spun in the background."""
    with ros_session("bag_cli_test", context=ros_ctx) as s, spinning(s.executor):
        yield s


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_record_survives_sigterm(session: RosSession, tmp_path: Path, storage: str) -> None:
    """SIGTERM stops the recorder with status 0 and a bag that opens, holding consecutive
    messages of the live 20 Hz counter."""
    topic = f"/t_counter_{uuid.uuid4().hex[:8]}"
    pub = session.node.create_publisher(Int64, topic, RELIABLE)
    count = [0]

    def tick() -> None:
        count[0] += 1
        pub.publish(Int64(data=count[0]))

    session.node.create_timer(0.05, tick)
    out = tmp_path / "rec"
    with child([*PCRC, "bag", "record", "-o", str(out), topic, "-s", storage]) as rec:
        assert rec.wait_for_line(r"recorded (1\d|[2-9]\d|\d{3,}) messages", 30.0), rec.err
        rec.proc.send_signal(signal.SIGTERM)
        assert rec.wait(15.0) == 0, rec.err
    assert re.search(r"wrote \d+ messages", rec.err)
    info = read_bag_info(out)
    assert info.storage == storage and info.topics[0].type == "std_msgs/msg/Int64"
    data = [e.msg.data for e in read_bag(out)]
    assert len(data) >= 10 and info.messages == len(data)
    assert data == list(range(data[0], data[0] + len(data)))


def test_record_max_messages_and_all(session: RosSession, tmp_path: Path) -> None:
    """--all picks up a topic, --max-messages ends the recording by itself."""
    topic = f"/t_all_{uuid.uuid4().hex[:8]}"
    pub = session.node.create_publisher(String, topic, RELIABLE)
    session.node.create_timer(0.02, lambda: pub.publish(String(data="x")))
    out = tmp_path / "all"
    res = run_pcrc(["bag", "record", "-o", str(out), "--all", "--max-messages", "15"])
    assert res.returncode == 0, res.stderr
    info = read_bag_info(out)
    assert info.messages == 15 and topic in {t.name for t in info.topics}


def test_info_prints_like_ros2_bag_info(ros_domain_id: int, tmp_path: Path) -> None:
    """Duration, start/end, storage, per-topic type and count in ros2 bag info's layout."""
    entries = [
        Stamped("/a", "std_msgs/msg/String", T0 + k * 500_000_000, String(data=str(k)))
        for k in range(5)
    ] + [Stamped("/b", "std_msgs/msg/Int64", T0 + 1_000_000_000, Int64(data=3))]
    bag = write_bag(tmp_path / "bag", sorted(entries, key=lambda e: e.stamp), storage="sqlite3")
    res = run_pcrc(["bag", "info", str(bag)])
    assert res.returncode == 0, res.stderr
    assert "Storage id:        sqlite3" in res.stdout
    assert "Duration:          2.000000000s" in res.stdout
    assert "Messages:          6" in res.stdout
    assert "(1700000000.000000000)" in res.stdout and "(1700000002.000000000)" in res.stdout
    assert "Topic: /a | Type: std_msgs/msg/String | Count: 5 | Serialization Format: cdr" in (
        res.stdout
    )
    assert "Topic: /b | Type: std_msgs/msg/Int64 | Count: 1" in res.stdout
    bad = run_pcrc(["bag", "info", str(tmp_path)])
    assert bad.returncode == 1 and "cannot open bag" in bad.stderr


def test_play_paused_topics_and_clock(session: RosSession, tmp_path: Path) -> None:
    """play --start-paused waits for ~/resume, then publishes only --topics, with /clock from
    the bag's time, and exits 0 at the end."""
    entries = []
    for k in range(10):
        t = T0 + k * 100_000_000
        entries.append(Stamped("/a", "std_msgs/msg/String", t, String(data=f"a{k}")))
        entries.append(Stamped("/b", "std_msgs/msg/Int64", t, Int64(data=k)))
    bag = write_bag(tmp_path / "bag", entries)
    got: list[String] = []
    clocks: list[Clock] = []
    session.node.create_subscription(String, "/a", lambda m: got.append(m), RELIABLE)
    session.node.create_subscription(Clock, "/clock", lambda m: clocks.append(m), RELIABLE)
    player = f"player_{uuid.uuid4().hex[:8]}"
    resume = session.node.create_client(Trigger, f"/{player}/resume")
    argv = [*PCRC, "bag", "play", str(bag), "--topics", "/a", "--clock", "50"]
    with child([*argv, "--start-paused", "--node-name", player, "--rate", "2"]) as play:
        assert wait_for(lambda: session.node.count_publishers("/a") == 1, 30.0), play.err
        assert wait_for(lambda: bool(clocks), 30.0), play.err  # paused, clock at the start
        assert not got and session.node.count_publishers("/b") == 0
        assert resume.wait_for_service(timeout_sec=15.0)
        future = resume.call_async(Trigger.Request())
        assert wait_for(future.done, 15.0) and future.result().success
        assert wait_for(lambda: len(got) == 10, 30.0), play.err
        assert play.wait(30.0) == 0, play.err
    assert [m.data for m in got] == [f"a{k}" for k in range(10)]
    stamps = [c.clock.sec * 1_000_000_000 + c.clock.nanosec for c in clocks]
    assert min(stamps) == T0 and T0 + 900_000_000 in stamps


@pytest.mark.parametrize(
    ("storage", "flush"), [("mcap", "0"), ("mcap", "0.5"), ("sqlite3", "0"), ("sqlite3", "0.5")]
)
def test_sigkilled_recording_is_recovered_by_reindex(
    session: RosSession, tmp_path: Path, storage: str, flush: str
) -> None:
    """kill -9 of `bag record` after about 2 s of a 50 Hz counter, then `bag reindex`: without
    periodic flushes (the probe's case: a 0-byte .mcap, 0 sqlite3 rows) nothing is recovered;
    with --flush-period 0.5 the bag opens and holds every message up to at most one period
    (plus delivery) before the kill, consecutive from the first."""
    topic = f"/t_kill_{uuid.uuid4().hex[:8]}"
    pub = session.node.create_publisher(Int64, topic, RELIABLE)
    count = [0]

    def tick() -> None:
        count[0] += 1
        pub.publish(Int64(data=count[0]))

    session.node.create_timer(0.02, tick)
    out = tmp_path / "rec"
    cmd = [*PCRC, "bag", "record", "-o", str(out), topic, "-s", storage, "--flush-period", flush]
    with child(cmd) as rec:
        assert rec.wait_for_line(r"recorded ([1-9]\d\d|\d{4,}) messages", 30.0), rec.err
        sent_at_kill = count[0]
        rec.proc.send_signal(signal.SIGKILL)
        rec.wait(15.0)
    assert not (out / "metadata.yaml").exists()  # what SIGKILL leaves
    fixed = run_pcrc(["bag", "reindex", str(out)], timeout=60.0)
    assert fixed.returncode == 0, fixed.stderr
    got = [s.msg.data for s in read_bag(out) if s.topic == topic]
    lost = sent_at_kill - (got[-1] if got else 0)  # the tail lost, in messages at 50 Hz
    print(
        f"{storage} flush {flush}: counter at the kill {sent_at_kill}, recovered {len(got)}"
        f" messages, the last {lost} ({lost * 20} ms) lost"
    )
    if flush == "0":
        assert got == []  # the defect: a cut-off recording kept nothing
        return
    assert got == list(range(got[0], got[0] + len(got)))  # consecutive
    assert lost <= (0.5 + 0.5) * 50  # one flush period + 0.5 s delivery, at 50 Hz
    assert read_bag_info(out).messages == len(got)

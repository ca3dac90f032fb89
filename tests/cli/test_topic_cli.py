"""`pcrc topic` and `pcrc node` as subprocesses against nodes of the test's own (foreign to
pcrc): latched and best-effort echo, --field, --once, hz of a 20 Hz stream, node list."""

from __future__ import annotations

import re
import uuid
from collections.abc import Iterator

import pytest
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from pcrc_nodes.tools.graph import RosSession, ros_session
from tests.helpers.dds import ros_ctx, ros_domain_id, spinning, wait_for
from tests.helpers.processes import PCRC, child, run_pcrc

__all__ = ["ros_ctx", "ros_domain_id"]

pytestmark = pytest.mark.dds

LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
SENSOR = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)


def _name(stem: str) -> str:
    return f"/t_{stem}_{uuid.uuid4().hex[:8]}"


@pytest.fixture
def talker(ros_ctx: Context) -> Iterator[RosSession]:
    """A plain rclpy node (not a pcrc node) spun in the background."""
    with ros_session("foreign_talker", context=ros_ctx) as s, spinning(s.executor):
        yield s


def _joints_at_20hz(talker: RosSession, topic: str, qos: QoSProfile = SENSOR) -> None:
    pub = talker.node.create_publisher(JointState, topic, qos)
    count = [0]

    def tick() -> None:
        count[0] += 1
        pub.publish(JointState(name=["j"], position=[float(count[0])]))

    talker.node.create_timer(0.05, tick)


def test_echo_once_prints_a_latched_publishers_last_message(talker: RosSession) -> None:
    """A transient-local publisher's last message reaches the late echo as YAML + ---."""
    topic = _name("latched")
    pub = talker.node.create_publisher(String, topic, LATCHED)
    pub.publish(String(data="old"))
    pub.publish(String(data="robot in control"))
    res = run_pcrc(["topic", "echo", topic, "--once", "--timeout", "20"])
    assert res.returncode == 0, res.stderr
    assert res.stdout == "data: robot in control\n---\n"


def test_topic_info_shows_counts_and_qos(talker: RosSession) -> None:
    """topic info counts the publishers; -v shows their node and offered durability."""
    topic = _name("info")
    talker.node.create_publisher(String, topic, LATCHED)
    res = run_pcrc(["topic", "info", topic, "-v", "--spin-time", "20"])
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("Type: std_msgs/msg/String\nPublisher count: 1\n")
    assert "Node name: foreign_talker" in res.stdout
    assert "Durability: TRANSIENT_LOCAL" in res.stdout
    assert "Subscription count: 0" in res.stdout


def test_echo_field_prints_only_that_field(talker: RosSession) -> None:
    """--field follows a dotted path; arrays print as YAML lists, scalars bare."""
    topic = _name("field")
    pub = talker.node.create_publisher(JointState, topic, LATCHED)
    msg = JointState(name=["a", "b"], position=[1.5, -2.0])
    msg.header.frame_id = "tool0"
    pub.publish(msg)
    res = run_pcrc(["topic", "echo", topic, "--once", "--field", "position", "--timeout", "20"])
    assert res.returncode == 0, res.stderr
    assert res.stdout == "- 1.5\n- -2.0\n---\n"
    res = run_pcrc(["topic", "echo", topic, "--once", "--field", "header.frame_id"])
    assert res.stdout == "tool0\n---\n"
    res = run_pcrc(["topic", "echo", topic, "--once", "--field", "header.nope"])
    assert res.returncode == 1 and "invalid field 'header.nope'" in res.stderr


def test_echo_hears_a_best_effort_stream_and_counts(talker: RosSession) -> None:
    """A best-effort publisher is heard (QoS adapted); --count stops after that many."""
    topic = _name("besteffort")
    _joints_at_20hz(talker, topic)
    res = run_pcrc(["topic", "echo", topic, "--count", "3", "--field", "name", "--timeout", "20"])
    assert res.returncode == 0, res.stderr
    assert res.stdout == "- j\n---\n" * 3


def test_echo_unknown_topic_waits_then_exits_1(ros_domain_id: int) -> None:
    """No publisher within --timeout: exit status 1 and a message naming the topic."""
    res = run_pcrc(["topic", "echo", "/no/such/topic", "--timeout", "0.5"])
    assert res.returncode == 1
    assert "'/no/such/topic' has no publisher after waiting 0.5 s" in res.stderr
    assert "Traceback" not in res.stderr


def test_echo_stops_cleanly_on_ctrl_c(talker: RosSession) -> None:
    """SIGINT ends an endless echo with status 0 and no traceback."""
    topic = _name("ctrlc")
    _joints_at_20hz(talker, topic)
    with child([*PCRC, "topic", "echo", topic, "--timeout", "20"]) as proc:
        assert proc.wait_for_line(r"^---$", 30.0, stream="stdout"), proc.err
        code = proc.stop()
    assert code == 0, proc.err
    assert "Traceback" not in proc.err


def test_hz_measures_a_20hz_publisher(talker: RosSession) -> None:
    """The estimate of a 20 Hz timer-driven publisher lies within 20 Hz +- 25 %."""
    topic = _name("hz")
    _joints_at_20hz(talker, topic)
    res = run_pcrc(["topic", "hz", topic, "--count", "41", "--timeout", "20"])
    assert res.returncode == 0, res.stderr
    rates = [float(r) for r in re.findall(r"average rate: ([0-9.]+)", res.stdout)]
    assert rates, res.stdout
    assert 15.0 < rates[-1] < 25.0, res.stdout
    assert re.search(r"min: [0-9.]+s max: [0-9.]+s std dev: [0-9.]+s window: 41", res.stdout)


def test_topic_list_shows_foreign_topics_with_types(talker: RosSession) -> None:
    """topic list -t shows another node's topic with its type (retried until discovered)."""
    topic = _name("listed")
    talker.node.create_publisher(String, topic, 10)
    out: list[str] = []

    def listed() -> bool:
        out[:] = [run_pcrc(["topic", "list", "-t"]).stdout]
        return f"{topic} [std_msgs/msg/String]" in out[0]

    assert wait_for(listed, 60.0), out


def test_node_list_sees_a_foreign_node(ros_ctx: Context) -> None:
    """node list (its own process) shows the test's plain rclpy node with its namespace, and
    hides its own hidden node."""
    name = f"foreign_{uuid.uuid4().hex[:8]}"
    node = Node(name, namespace="/cell_a", context=ros_ctx)
    try:
        out: list[str] = []

        def listed() -> bool:
            out[:] = [run_pcrc(["node", "list"]).stdout]
            return f"/cell_a/{name}" in out[0].splitlines()

        assert wait_for(listed, 60.0), out
        assert "_pcrc_node_list" not in out[0]
    finally:
        node.destroy_node()

"""Graph helpers: QoS adapted to the publishers, bounded spinning, clear missing-topic errors."""

from __future__ import annotations

import threading

import pytest
from rclpy.context import Context
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.topic_endpoint_info import TopicEndpointInfo
from std_msgs.msg import String

from pcrc_nodes.tools.errors import TopicNotFoundError
from pcrc_nodes.tools.graph import (
    adapted_qos,
    node_names,
    ros_session,
    spin_until,
    topic_names_and_types,
    wait_for_topic,
)
from tests.helpers.dds import wait_for

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)


def _offer(rel: ReliabilityPolicy, dur: DurabilityPolicy) -> TopicEndpointInfo:
    return TopicEndpointInfo(qos_profile=QoSProfile(depth=1, reliability=rel, durability=dur))


def test_qos_adapts_to_every_publisher() -> None:
    """Reliable/transient-local only when every publisher offers it; explicit choices win."""
    rel, be = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    tl, vol = DurabilityPolicy.TRANSIENT_LOCAL, DurabilityPolicy.VOLATILE
    q = adapted_qos([_offer(rel, tl)])
    assert (q.reliability, q.durability) == (rel, tl)
    q = adapted_qos([_offer(rel, tl), _offer(be, vol)])
    assert (q.reliability, q.durability) == (be, vol)
    q = adapted_qos([_offer(be, tl)], reliability="reliable", durability="volatile", depth=3)
    assert (q.reliability, q.durability, q.depth) == (rel, vol, 3)


def test_spin_until_is_bounded_and_stoppable(ros_ctx: Context) -> None:
    """False at the deadline or when stop is set; True at once if the predicate holds."""
    with ros_session("_spin_test", context=ros_ctx) as s:
        assert spin_until(s.executor, lambda: True, 0.0)
        assert not spin_until(s.executor, lambda: False, 0.1)
        stop = threading.Event()
        stop.set()
        assert not spin_until(s.executor, lambda: False, None, stop=stop)


def test_missing_topic_raises_after_timeout(ros_ctx: Context) -> None:
    """A topic without publishers is reported with its resolved name."""
    with (
        ros_session("_missing_test", context=ros_ctx) as s,
        pytest.raises(TopicNotFoundError, match=r"'/nobody_here' has no publisher after waiting"),
    ):
        wait_for_topic(s, "nobody_here", 0.2)


def test_discovery_lists_foreign_topics_and_nodes(ros_ctx: Context) -> None:
    """Another node's topic (with type) and name appear; the caller itself is left out."""
    with (
        ros_session("talker_g", context=ros_ctx) as talker,
        ros_session("_observer", context=ros_ctx) as obs,
    ):
        talker.node.create_publisher(String, "graph_chatter", 10)
        assert wait_for(
            lambda: (
                "/talker_g" in node_names(obs.node)
                and ("/graph_chatter", "std_msgs/msg/String") in topic_names_and_types(obs.node)
            ),
            10.0,
            spin=obs.executor,
        )
        assert "/_observer" not in node_names(obs.node)
        found = wait_for_topic(obs, "/graph_chatter", 5.0)
        assert found == ("/graph_chatter", "std_msgs/msg/String")

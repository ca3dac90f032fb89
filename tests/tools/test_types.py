"""Type names resolve to rclpy classes, foreign types get a description with the right hash,
and QoS survives the trip through bag metadata."""

from __future__ import annotations

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.typesys import get_types_from_msg
from sensor_msgs.msg import JointState

from pcrc_nodes.tools.errors import UnknownTypeError
from pcrc_nodes.tools.types import (
    get_message,
    jazzy_typestore,
    msg_text,
    qos_from_bag,
    qos_to_bag,
    typestore_for,
)


def test_get_message_accepts_both_spellings() -> None:
    """pkg/msg/Type and pkg/Type name the same class; unknown ones raise UnknownTypeError."""
    assert get_message("sensor_msgs/msg/JointState") is JointState
    assert get_message("sensor_msgs/JointState") is JointState
    with pytest.raises(UnknownTypeError, match="not installed"):
        get_message("no_such_pkg/msg/Thing")
    with pytest.raises(UnknownTypeError, match="not a message type"):
        get_message("JointState")


@pytest.mark.parametrize(
    "name",
    [
        "sensor_msgs/msg/JointState",
        "geometry_msgs/msg/WrenchStamped",
        "sensor_msgs/msg/Image",
        "diagnostic_msgs/msg/DiagnosticArray",
        "nav_msgs/msg/Odometry",
        "std_msgs/msg/Float64MultiArray",
    ],
)
def test_description_from_rclpy_class_has_the_jazzy_hash(name: str) -> None:
    """A type described from its rclpy class hashes (RIHS01) exactly as the real definition."""
    ref = jazzy_typestore()
    store = jazzy_typestore()
    del store.fielddefs[name]
    text, _ = msg_text(name)
    store.register(get_types_from_msg(text, name))
    assert store.hash_rihs01(name) == ref.hash_rihs01(name)


def test_typestore_for_adds_missing_nested_types() -> None:
    """Missing types and the types they nest are added from the installed classes."""
    store = jazzy_typestore()
    for t in ("sensor_msgs/msg/JointState", "std_msgs/msg/Header"):
        del store.fielddefs[t]
    ref = jazzy_typestore().hash_rihs01("sensor_msgs/msg/JointState")
    store = typestore_for(["sensor_msgs/msg/JointState"], store)
    assert "std_msgs/msg/Header" in store.fielddefs
    assert store.hash_rihs01("sensor_msgs/msg/JointState") == ref


def test_latched_offer_replays_latched() -> None:
    """A reliable transient-local keep-last 1 offer comes back as the same profile."""
    offer = QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    bag = qos_to_bag(offer)
    assert (bag.history, bag.depth) == (QosHistory.KEEP_LAST, 1)
    assert (bag.reliability, bag.durability) == (
        QosReliability.RELIABLE,
        QosDurability.TRANSIENT_LOCAL,
    )
    back = qos_from_bag([bag])
    assert back.durability == DurabilityPolicy.TRANSIENT_LOCAL and back.depth == 1
    assert back.reliability == ReliabilityPolicy.RELIABLE


def test_offers_combine_like_rosbag2() -> None:
    """Best effort only if every offer is; no offers: reliable volatile keep-last 10; a
    graph-reported offer (history unknown, depth 0) falls back to keep-last 10."""
    be = qos_to_bag(QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT))
    rel = qos_to_bag(QoSProfile(depth=5))
    assert qos_from_bag([be, be]).reliability == ReliabilityPolicy.BEST_EFFORT
    assert qos_from_bag([be, rel]).reliability == ReliabilityPolicy.RELIABLE
    none = qos_from_bag([])
    assert (none.reliability, none.durability, none.depth) == (
        ReliabilityPolicy.RELIABLE,
        DurabilityPolicy.VOLATILE,
        10,
    )
    unknown = qos_to_bag(QoSProfile(depth=5))._replace(history=QosHistory.UNKNOWN, depth=0)
    assert qos_from_bag([unknown]).depth == 10

"""Bad input never crashes a node: thousands of generated messages into every subscription
callback; every rejection is counted on the node's health (published on /diagnostics)."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState, Joy

from pcrc_msgs_py.values import ns_to_stamp
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.nodes.aggregator_node import AggregatorNode
from pcrc_nodes.nodes.arbiter_node import ArbiterNode
from pcrc_nodes.nodes.tracker_node import TrackerNode

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

C4 = str(ROOT / "config" / "anbot_role_change.yaml")

weird_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -0.0]),
)
names = st.lists(st.sampled_from(["path_error", "bm", "bb", "a", "C", "x", ""]), max_size=6)


@st.composite
def joint_states(draw: st.DrawFn) -> JointState:
    m = JointState()
    sec = draw(st.integers(-(2**31), 2**31 - 1))
    m.header.stamp.sec = sec
    m.header.stamp.nanosec = draw(st.integers(0, 999_999_999))
    m.name = draw(names)
    m.position = draw(st.lists(weird_floats, max_size=8))
    m.velocity = draw(st.lists(weird_floats, max_size=3))
    m.effort = draw(st.lists(weird_floats, max_size=3))
    return m


@st.composite
def joys(draw: st.DrawFn) -> Joy:
    m = Joy()
    m.header.stamp = ns_to_stamp(draw(st.integers(0, 2**40)))
    m.buttons = draw(st.lists(st.integers(-(2**31), 2**31 - 1), max_size=6))
    m.axes = draw(st.lists(st.floats(allow_nan=True, width=32), max_size=4))
    return m


def _params(**kw: object) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in kw.items()]


FUZZ = settings(max_examples=3000, deadline=None, suppress_health_check=list(HealthCheck))


def test_tracker_survives_any_signals_message(context: Context) -> None:
    """3000 generated JointStates into the tracker: no exception, rejections counted."""
    node = TrackerNode(context=context, parameter_overrides=_params(case_study=C4, component="a"))
    try:

        @FUZZ
        @given(joint_states())
        def feed(m: JointState) -> None:
            node._on_signals(m)
            node._on_timer()

        feed()
        assert sum(node.health.rejected.values()) > 0
        node.health.publish()
    finally:
        node.destroy_node()


def test_aggregator_survives_any_performance_message(context: Context) -> None:
    """3000 generated performance messages: no exception, rejections counted."""
    node = AggregatorNode(context=context, parameter_overrides=_params(case_study=C4))
    try:

        @FUZZ
        @given(joint_states())
        def feed(m: JointState) -> None:
            node._on_performance(m)

        feed()
        assert sum(node.health.rejected.values()) > 0
    finally:
        node.destroy_node()


def test_arbiter_survives_any_input_and_garbage_never_grants_control(context: Context) -> None:
    """3000 generated confidence and switch messages: no exception; garbage alone never hands
    control to the human (persistent bad input counts as stale)."""
    node = ArbiterNode(context=context, parameter_overrides=_params(case_study=C4))
    try:

        @FUZZ
        @given(joint_states(), joys())
        def feed(m: JointState, j: Joy) -> None:
            m.name = [n for n in m.name if n != "C"]  # never a valid confidence sample
            node._on_confidence(m)
            node._on_switches(j)
            node._watchdog()
            assert node.published is not None and node.published.value == "ROBOT"

        feed()
        assert sum(node.health.rejected.values()) > 0
    finally:
        node.destroy_node()


def test_huge_message_is_handled(context: Context) -> None:
    """A 1e6-entry signals message is processed or rejected without harm."""
    node = TrackerNode(context=context, parameter_overrides=_params(case_study=C4, component="a"))
    try:
        m = JointState()
        m.header.stamp = ns_to_stamp(10**9)
        m.name = [f"s{i}" for i in range(1_000_000)]
        m.position = [0.0] * 1_000_000
        node._on_signals(m)
        assert node.held.first_common_ns() is None
    finally:
        node.destroy_node()


@st.composite
def serialized(draw: st.DrawFn) -> bytes:
    """A generated JointState's CDR bytes, often damaged (cut short, bytes flipped)."""
    raw = serialize_message(draw(joint_states()))
    cut = draw(st.integers(0, len(raw)))
    out = bytearray(raw[: max(cut, draw(st.integers(0, len(raw))))])
    for _ in range(draw(st.integers(0, 3))):
        if out:
            out[draw(st.integers(0, len(out) - 1))] = draw(st.integers(0, 255))
    return bytes(out)


def test_nodes_survive_any_serialized_bytes(context: Context) -> None:
    """500 generated byte strings (whole, cut short or damaged) into each node's raw
    subscription callback: no exception; malformed ones counted with a CDR reason."""
    tracker = TrackerNode(
        context=context, parameter_overrides=_params(case_study=C4, component="a")
    )
    aggregator = AggregatorNode(context=context, parameter_overrides=_params(case_study=C4))
    arbiter = ArbiterNode(context=context, parameter_overrides=_params(case_study=C4))
    try:

        @settings(max_examples=500, deadline=None, suppress_health_check=list(HealthCheck))
        @given(serialized())
        def feed(raw: bytes) -> None:
            tracker._on_signals(raw)
            aggregator._on_performance(raw)
            arbiter._on_confidence(raw)
            arbiter._watchdog()

        feed()
        for node, what in ((tracker, "signals"), (aggregator, "performance"),
                           (arbiter, "confidence")):  # fmt: skip
            assert node.health.rejected[f"{what}.truncated"] > 0, dict(node.health.rejected)
        assert arbiter.published is not None and arbiter.published.value == "ROBOT"
    finally:
        for n in (tracker, aggregator, arbiter):
            n.destroy_node()

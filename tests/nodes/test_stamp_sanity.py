"""Stamp sanity before /clock starts (#14 item 2): one message stamped in 2033 must not lock
the tracker (or an extractor) out of every genuine sample that follows; the rejection is
counted with its reason, and the cell recovers without a restart."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.time import Time
from sensor_msgs.msg import JointState

from pcrc_msgs_py.values import NamedValues, ns_to_stamp, to_named_values
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.nodes.force_node import ForceNode
from pcrc_nodes.nodes.tracker_node import TrackerNode
from pcrc_nodes.tools.domains import claim_domain

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

C4 = str(ROOT / "config" / "anbot_role_change.yaml")
NS = 1_000_000_000
Y2033 = 1_988_000_000 * NS  # 2032-12-31
MS = 1_000_000


class Box:
    """A publisher stand-in that keeps (stamp ns, position[0]) of what a node publishes
    (a message object, or serialized bytes read back with rclpy's own deserializer)."""

    def __init__(self) -> None:
        self.msgs: list[tuple[int, float]] = []

    def publish(self, msg: Any) -> None:
        if isinstance(msg, bytes):
            msg = deserialize_message(msg, JointState)
        self.msgs.append((msg.header.stamp.sec * NS + msg.header.stamp.nanosec, msg.position[0]))


@pytest.fixture
def context() -> Iterator[Context]:
    with claim_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain)
        yield ctx
        rclpy.try_shutdown(context=ctx)


def _signals(stamp_ns: int) -> Any:
    return to_named_values(NamedValues(stamp_ns, ("path_error", "bm", "bb"), (0.01, 1.0, 1.0)))


def _set_clock(node: Any, ns: int) -> None:
    """What rclpy's TimeSource does on a /clock message (no DDS needed)."""
    node.get_clock().set_ros_time_override(Time(nanoseconds=ns))


def test_a_2033_signal_before_clock_does_not_lock_the_tracker_out(context: Context) -> None:
    """A 2033 stamp before /clock is rejected against the system clock; the genuine samples
    after it tick (on main it became the newest sample and 0 ticks followed)."""
    node = TrackerNode(
        context=context,
        parameter_overrides=[
            Parameter("case_study", value=C4),
            Parameter("component", value="a"),
            Parameter("use_sim_time", value=True),
        ],
    )
    try:
        box = Box()
        node.pub = box
        assert node.get_clock().now().nanoseconds == 0  # no /clock yet
        node._on_signals(_signals(Y2033))
        t0 = 10 * NS
        for k in range(150):  # 3 s of genuine data at 50 Hz, /clock following it
            stamp = t0 + k * 20 * MS
            _set_clock(node, stamp)
            node._on_signals(_signals(stamp))
            node._on_timer()
        ticks = [stamp for stamp, _ in box.msgs]
        assert len(ticks) >= 29, f"{len(ticks)} ticks after the 2033 message"
        assert ticks[0] == t0 and all(t < 14 * NS for t in ticks)
        assert node.health.rejected["signals.future_stamp_system_clock"] == 1
        assert node.health.counts.last_rejection.startswith("signals.future_stamp_system_clock")
        assert sum(node.health.rejected.values()) == 1  # nothing genuine was rejected
        diagnostics: list[Any] = []
        node.health._pub = type("Pub", (), {"publish": lambda _s, m: diagnostics.append(m)})()
        node.health.publish()  # what /diagnostics carries
        values = {kv.key: kv.value for kv in diagnostics[0].status[0].values}
        assert values["rejected.signals.future_stamp_system_clock"] == "1"
        assert values["last_rejected"].startswith("signals.future_stamp_system_clock: stamp")
    finally:
        node.destroy_node()


def test_a_sample_accepted_before_the_clock_is_dropped_once_it_runs(context: Context) -> None:
    """A sample stamped at the system time (plausible before /clock) into a sim-time cell is
    dropped when /clock starts far behind it; genuine ticks follow."""
    import time

    node = TrackerNode(
        context=context,
        parameter_overrides=[
            Parameter("case_study", value=C4),
            Parameter("component", value="a"),
            Parameter("use_sim_time", value=True),
        ],
    )
    try:
        box = Box()
        node.pub = box
        node._on_signals(_signals(time.time_ns()))  # accepted: no clock to judge it by
        assert box.msgs == []  # but no tick before the clock
        t0 = 10 * NS
        for k in range(50):
            stamp = t0 + k * 20 * MS
            _set_clock(node, stamp)
            node._on_signals(_signals(stamp))
        assert len(box.msgs) >= 9
        assert dict(node.health.rejected) == {"signals.future_stamp": 1}  # no genuine one
    finally:
        node.destroy_node()


def _wrench(stamp_ns: int, fx: float) -> WrenchStamped:
    m = WrenchStamped()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.wrench.force.x = fx
    return m


def test_force_extractor_checks_future_and_order(context: Context) -> None:
    """force_extractor (no checks on main): a 2033 wrench and a backwards stamp are rejected
    and counted; the genuine wrenches around them become signals."""
    node = ForceNode(context=context, parameter_overrides=[Parameter("use_sim_time", value=True)])
    try:
        box = Box()
        node.out._pub = box
        node._on_wrench(_wrench(Y2033, 1.0))  # no clock: judged by the system clock
        _set_clock(node, 10 * NS)
        node._on_wrench(_wrench(10 * NS, 3.0))
        node._on_wrench(_wrench(10 * NS - MS, 4.0))  # backwards
        node._on_wrench(_wrench(10 * NS + 10 * MS, 5.0))
        node._on_wrench(_wrench(Y2033, 6.0))  # clock running: judged by it
        forces = [f for _, f in box.msgs]
        assert forces == [3.0, 5.0]
        assert dict(node.health.rejected) == {
            "wrench.future_stamp_system_clock": 1,
            "wrench.stamp_not_increasing": 1,
            "wrench.future_stamp": 1,
        }
    finally:
        node.destroy_node()

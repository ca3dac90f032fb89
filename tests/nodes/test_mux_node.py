"""The mux node (pcrc_nodes/nodes/mux_node.py): its stop per message type, parameter errors,
rejected commands, authority through the consumer, and what it reports on /diagnostics.
Built in-process on a domain of its own; callbacks are called directly (no timing)."""

from __future__ import annotations

import math
import re
from typing import Any

import pytest
import yaml
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.context import Context
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, NodeSpec
from pcrc_nodes.nodes.common import steady_ns
from pcrc_nodes.nodes.mux_node import MSG_TYPES, MuxNode, parse_sources

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"]


def make(context: Context, **kw: Any) -> MuxNode:
    params = {
        "sources": ["operator", "planner"],
        "source_topics": ["cmd/operator", "cmd/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "switch_hold": 0.0,
        **kw,
    }
    return MuxNode(
        context=context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )


def authority(seq: int, who: str, epoch: int = 1, source: str = "/arbiter") -> Any:
    return to_diagnostic_array(AuthorityMsg(seq, seq, source, who, 1.0, who, "test", epoch))


def test_stop_is_a_zero_twist_with_frame(context: Context) -> None:
    """twist_stamped: zero twist in the configured frame; twist: zero twist."""
    node = make(context, msg_type="twist_stamped", frame_id="tool0")
    stop = node.stop_message()
    assert isinstance(stop, TwistStamped) and stop.header.frame_id == "tool0"
    assert stop.twist == Twist()
    node.destroy_node()
    node = make(context, msg_type="twist")
    assert node.stop_message() == Twist()
    node.destroy_node()


def test_stop_is_zero_velocities_of_stop_size(context: Context) -> None:
    """float64_multi_array: stop_size zeros (a forward velocity controller's stop)."""
    node = make(context, msg_type="float64_multi_array", stop_size=6)
    assert list(node.stop_message().data) == [0.0] * 6
    node.destroy_node()


def test_trajectory_stop_holds_the_measured_positions(context: Context) -> None:
    """joint_trajectory: empty until a joint state arrived, then one point at the measured
    positions (in joint_names order) with zero velocities, starting now (stamp 0)."""
    node = make(context, msg_type="joint_trajectory", joint_names=JOINTS)
    first = node.stop_message()
    assert list(first.joint_names) == JOINTS and list(first.points) == []
    assert node.joint_states_sub is not None
    node.joint_states_sub.callback(
        JointState(name=[*reversed(JOINTS), "wrist_1_joint"], position=[3.0, 2.0, 1.0, 9.0]),
        None,
    )
    stop = node.stop_message()
    assert (stop.header.stamp.sec, stop.header.stamp.nanosec) == (0, 0)
    (p,) = stop.points
    assert list(p.positions) == [1.0, 2.0, 3.0] and list(p.velocities) == [0.0] * 3
    node.destroy_node()


def test_trajectory_mux_needs_joint_names(context: Context) -> None:
    """A joint_trajectory mux without joint_names is a parameter error naming the key."""
    with pytest.raises(ConfigError, match="joint_names"):
        make(context, msg_type="joint_trajectory")


def test_unknown_msg_type_is_refused(context: Context) -> None:
    """msg_type outside the four types: the error names the parameter and the value."""
    with pytest.raises(ConfigError, match="msg_type: 'pose'"):
        make(context, msg_type="pose")


def test_bad_commands_are_counted_and_never_forwarded(context: Context) -> None:
    """NaN, wrong size, bad joints: rejected by reason on /diagnostics, the core never sees
    them (so garbage alone cannot keep a source fresh)."""
    node = make(context, msg_type="float64_multi_array", stop_size=3)
    node.command_subs[0].callback(Float64MultiArray(data=[0.0, math.nan, 0.0]), None)
    node.command_subs[0].callback(Float64MultiArray(data=[0.0, 0.0]), None)
    assert node.health.rejected == {
        "command.operator.non_finite": 1,
        "command.operator.wrong_size": 1,
    }
    assert node.mux.status.forwarded == [0, 0] and node.mux.status.blocked == [0, 0]
    node.destroy_node()
    node = make(context, msg_type="joint_trajectory", joint_names=JOINTS)
    bad = JointTrajectory(joint_names=JOINTS, points=[JointTrajectoryPoint(positions=[0.0])])
    node.command_subs[1].callback(bad, None)
    node.command_subs[1].callback(JointTrajectory(joint_names=["a", "a"]), None)
    assert node.health.rejected == {
        "command.planner.wrong_size": 1,
        "command.planner.bad_joint_names": 1,
    }
    node.destroy_node()


def test_authority_through_the_consumer_and_counters(context: Context) -> None:
    """Only accepted authority moves the mux; foreign and repeated messages are counted;
    forwarded and blocked counts per source and the active source are reported."""
    node = make(context, msg_type="twist", authority_source="arbiter")
    sent: list[Any] = []
    node.pub.publish = sent.append  # type: ignore[method-assign]
    node.authority_sub.callback(authority(1, "HUMAN", source="/intruder"), None)
    assert node.mux.valid_authority(steady_ns()) is None
    # '/arbiter': 'arbiter' in the root namespace
    node.authority_sub.callback(authority(1, "HUMAN"), None)
    node.authority_sub.callback(authority(1, "HUMAN"), None)  # repeated
    assert node.health.rejected == {"authority.wrong_source": 1, "authority.repeated": 1}
    assert sent == [Twist()]  # the switch to HUMAN: a stop at once
    cmd = Twist()
    cmd.linear.x = 0.1
    node.command_subs[0].callback(cmd, None)
    node.command_subs[1].callback(cmd, None)
    assert sent[-1] is cmd and len(sent) == 2
    node._refresh_state(steady_ns())
    st = node.health.state
    assert (st["forwarded.operator"], st["blocked.planner"], st["active"]) == ("1", "1", "operator")
    assert st["authority"] == "HUMAN" and st["stops"] == "1"  # the switch's
    node.destroy_node()


def test_manual_cell_snippet_is_a_valid_mux_node() -> None:
    """The manual's example mux entry (docs/guides/closed-loop.md) parses as a cell node and its
    parameters build sources."""
    text = (ROOT / "docs" / "guides" / "closed-loop.md").read_text(encoding="utf-8")
    section = text[text.index("## The command mux") : text.index("## Minimum dwell")]
    (snippet,) = re.findall(r"```yaml\n(.*?)```", section, flags=re.S)
    (entry,) = yaml.safe_load(snippet)
    spec = NodeSpec.model_validate(entry)
    prm = spec.parameters
    assert spec.executable == "pcrc-mux" and prm["msg_type"] in MSG_TYPES
    sources = parse_sources(prm["sources"], prm["source_topics"], prm["source_roles"])  # type: ignore[arg-type]
    assert [s.role.value for s in sources] == ["HUMAN", "ROBOT"]


@pytest.mark.parametrize(
    ("names", "topics", "roles", "match"),
    [
        ([], [], [], "sources: at least one"),
        (["a"], ["x", "y"], ["HUMAN"], "source_topics: 2 topics"),
        (["a", "b"], ["x", "y"], ["HUMAN"], "source_roles: 1 roles"),
        (["a"], ["x"], ["human"], "source_roles: 'human'"),
        (["a", "a"], ["x", "y"], ["HUMAN", "ROBOT"], "sources: names must be unique"),
    ],
)
def test_parameter_arrays_are_validated(
    names: list[str], topics: list[str], roles: list[str], match: str
) -> None:
    """The parallel parameter arrays: the error names the parameter and the value."""
    with pytest.raises(ConfigError, match=match):
        parse_sources(names, topics, roles)


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("output_rate", 0.0, r"output_rate = 0.0: expected a float in \["),
        ("switch_hold", "soon", r"switch_hold = 'soon': expected a float"),
        ("sources", [1, 2], r"sources: .*expecting type 'STRING_ARRAY'"),
    ],
)
def test_out_of_range_or_mistyped_parameters_are_clear_errors(
    context: Context, key: str, value: object, match: str
) -> None:
    """An override out of its descriptor's range or of the wrong type: ConfigError naming it."""
    with pytest.raises(ConfigError, match=match):
        make(context, **{key: value})

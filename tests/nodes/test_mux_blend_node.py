"""The mux node's shared-control modes (pcrc_nodes/nodes/mux_shared.py): position interfaces
refused with one line, blend and scale acting on the share's verdict. In-process, callbacks
called directly (the core's timing is pinned in tests/core/act/test_blend.py)."""

from __future__ import annotations

import time
from typing import Any

import pytest
from geometry_msgs.msg import Twist
from rclpy.context import Context
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.share import ShareMsg, share_to_diagnostic_array
from pcrc_nodes.errors import ConfigError
from tests.nodes.test_mux_node import JOINTS, make

pytestmark = pytest.mark.dds  # mux nodes in an executor


def _pair(seq: int, alpha: float, scale: float = 1.0, who: str = "ROBOT") -> tuple[Any, Any]:
    epoch = time.time_ns()
    a = to_diagnostic_array(AuthorityMsg(seq, seq, "/arbiter", who, -1.0, who, "t", epoch))
    s = share_to_diagnostic_array(ShareMsg(seq, seq, "/arbiter", alpha, scale, who, epoch))
    return a, s


@pytest.mark.parametrize("mode", ["blend", "scale"])
def test_position_interfaces_are_refused_with_one_line(context: Context, mode: str) -> None:
    """JointTrajectory and position Float64MultiArray: one ConfigError line naming the mode."""
    with pytest.raises(ConfigError, match=f"mode: '{mode}' blends or scales velocity") as e:
        make(context, msg_type="joint_trajectory", joint_names=JOINTS, mode=mode)
    assert "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="position"):
        make(context, msg_type="float64_multi_array", command_interface="position", mode=mode)
    with pytest.raises(ConfigError, match="mode: 'mix'"):
        make(context, msg_type="twist", mode="mix")


def test_blend_mode_publishes_the_weighted_sum(context: Context) -> None:
    """alpha 0.25 accepted (share and authority): after the switch's stop, the blend as soon
    as both sources have sent."""
    node = make(context, msg_type="float64_multi_array", stop_size=2, mode="blend")
    sent: list[Any] = []
    node.pub.publish = sent.append  # type: ignore[method-assign]
    node._tick()
    assert sent[-1].data.tolist() == [0.0, 0.0]  # nothing valid yet: a stop
    a, s = _pair(1, 0.25)
    node.authority_sub.callback(a, None)
    assert node.shared is not None
    node.share_sub.callback(s, None)  # the first valid alpha: a switch, a stop at once
    n = len(sent)
    node.command_subs[0].callback(Float64MultiArray(data=[1.0, 0.0]), None)
    assert len(sent) == n  # the operator's alone: nothing (the planner's is needed)
    node.command_subs[1].callback(Float64MultiArray(data=[5.0, 4.0]), None)
    assert list(sent[-1].data) == [2.0, 1.0] and len(sent) == n + 1
    node._refresh_state(node.now_ns())
    st = node.health.state
    assert (st["mode"], st["share"], st["alpha"]) == ("blend", "ok", "0.25")
    assert (st["authority"], st["active"]) == ("ROBOT", "operator,planner")
    node.destroy_node()


def test_scale_mode_limits_the_human_by_g(context: Context) -> None:
    """Under HUMAN with g 0.5 and v_max 1: a 4 m/s twist goes out at 0.5 m/s, same direction."""
    node = make(context, msg_type="twist", mode="scale", v_max=1.0)
    sent: list[Any] = []
    node.pub.publish = sent.append  # type: ignore[method-assign]
    a, s = _pair(1, 0.0, scale=0.5, who="HUMAN")
    node.authority_sub.callback(a, None)
    assert node.shared is not None
    node.share_sub.callback(s, None)
    cmd = Twist()
    cmd.linear.x = 4.0
    node.command_subs[0].callback(cmd, None)
    assert sent[-1].linear.x == pytest.approx(0.5)
    node.destroy_node()

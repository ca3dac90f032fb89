"""The Jexo nodes in process: bad input is a counted rejection, never a traceback or a grant."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.context import Context
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py import drivers
from pcrc_msgs_py.grip import frame_to_image
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.jexo_assist_node import JexoAssistNode
from pcrc_nodes.nodes.jexo_sim_node import MAX_COMMAND_N, JexoSimNode

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)


def test_assist_rejects_bad_frames_and_samples_and_stays_safe(context: Context) -> None:
    """Malformed frames, old stamps, non-finite F_H, bad reactions and bad confidence messages
    are counted; without a confidence decision the cell stays SAFE (HUMAN), sends no guidance
    and publishes its path signals."""
    n = JexoAssistNode(context=context)
    on = {s.topic_name: s.callback for s in n.subscriptions}  # subscribe()'s callbacks
    try:
        bad = Image()
        bad.height, bad.width, bad.encoding = 3, 3, "mono8"
        bad.data = bytes(9)
        on["/grip/frame"](bad)
        good = frame_to_image(20_000_000, np.full((10, 16), 10, dtype=np.uint8))
        on["/grip/frame"](good)
        on["/grip/frame"](good)  # same stamp again
        on["/grip/reaction"](JointState())  # no names: not a reaction
        on["/pcrc/arbiter/authority"](DiagnosticArray(), None)  # no status: not an authority
        on["/jexo/laser/pose"](drivers.pose_msg(10_000_000, "wall", (0.5, 0.0, 0.0), (0, 0, 0, 1)))
        on["/handlebar/wrench"](
            drivers.wrench_msg(30_000_000, "handlebar", (float("nan"), 0.0, 0.0))
        )
        w: WrenchStamped = drivers.wrench_msg(40_000_000, "handlebar", (1.0, 0.0, 0.0))
        on["/handlebar/wrench"](w)
        rej = dict(n.health.rejected)
        assert sum(v for k, v in rej.items() if k.startswith("grip_frame.")) == 2
        assert rej.get("handlebar.non_finite") == 1
        assert sum(v for k, v in rej.items() if k.startswith("reaction.")) == 1
        assert sum(v for k, v in rej.items() if k.startswith("confidence.")) == 1
        assert n.cell.rules.state.value == "safe"  # recovering, and no confidence decision
        assert n._seq == 1  # one authority message, HUMAN
    finally:
        n.destroy_node()


def _guided_sim(context: Context) -> JexoSimNode:
    """A Jexo simulator of the 8 s guided scenario, for feeding its command callback."""
    return JexoSimNode(
        context=context,
        parameter_overrides=[
            Parameter("scenario", value="guided"),
            Parameter("duration", value=8.0),
        ],
    )


def test_sim_rejects_bad_guidance_and_a_stop_is_transparent(context: Context) -> None:
    """A command of the wrong size or non-finite is counted and ignored; all zeros is None."""
    n = _guided_sim(context)
    try:
        n.sub_cmd.callback(Float64MultiArray(data=[1.0, 2.0]), None)
        n.sub_cmd.callback(Float64MultiArray(data=[float("inf"), 0.0, 0.0]), None)
        assert n.health.rejected["guidance.bad_command"] == 2 and n._cmd is None
        n.sub_cmd.callback(Float64MultiArray(data=[1.0, 0.0, 0.0]), None)
        assert n._cmd is not None
        n.sub_cmd.callback(Float64MultiArray(data=[0.0, 0.0, 0.0]), None)
        assert n._cmd is None
    finally:
        n.destroy_node()


def test_sim_refuses_a_force_past_its_actuators_and_stays_finite(context: Context) -> None:
    """A finite command past MAX_COMMAND_N (the wire-range probe's 1e300 N) is counted and
    never applied: the plant's state stays finite (applied, it overflowed to inf)."""
    n = _guided_sim(context)
    try:
        for bad in ([1e300, 0.0, 0.0], [0.0, -MAX_COMMAND_N * 1.01, 0.0]):
            n.sub_cmd.callback(Float64MultiArray(data=bad), None)
        assert n.health.rejected["guidance.out_of_range"] == 2 and n._cmd is None
        n.sub_cmd.callback(Float64MultiArray(data=[MAX_COMMAND_N, 0.0, 0.0]), None)
        assert n._cmd is not None  # the limit itself is taken
        n.sub_cmd.callback(Float64MultiArray(data=[1e300, 0.0, 0.0]), None)
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            for _ in range(50):
                st = n.sim.step(n._cmd)
        assert np.isfinite(st.point).all() and np.isfinite(st.f_h).all()
    finally:
        n.destroy_node()


def test_sim_refuses_unknown_scenario_and_fault(context: Context) -> None:
    """Unknown scenario or fault names are clear errors naming the parameter."""
    with pytest.raises(ConfigError, match="parameter scenario"):
        JexoSimNode(context=context, parameter_overrides=[Parameter("scenario", value="x")])
    with pytest.raises(ConfigError, match="parameter grip_fault"):
        JexoSimNode(context=context, parameter_overrides=[Parameter("grip_fault", value="x")])


def test_assist_drops_the_confidence_decision_on_a_forged_contradiction(
    context: Context,
) -> None:
    """The arbiter's confidence stream goes through an AuthorityConsumer: while a second
    publisher under the arbiter's name contradicts it (a forged ROBOT with a newer epoch, then
    the genuine stream's older one), each F_H tick has no confidence decision (A1: SAFE), and
    the contradicting messages are counted, never handed to the rules."""
    from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array

    n = JexoAssistNode(context=context)
    seen: list[bool] = []
    real = n.cell.on_force

    def spy(t: float, f: tuple[float, float, float], confidence_clean: bool = True) -> Any:
        seen.append(confidence_clean)
        return real(t, f, confidence_clean)

    n.cell.on_force = spy  # type: ignore[method-assign]
    on = {s.topic_name: s.callback for s in n.subscriptions}  # subscribe()'s callbacks
    (confidence,) = (s.callback for s in n.subscriptions if s.msg_type is DiagnosticArray)
    src, epoch = "/jexo/arbiter", 1_000
    try:
        on["/jexo/laser/pose"](drivers.pose_msg(10_000_000, "wall", (0.5, 0.0, 0.0), (0, 0, 0, 1)))
        confidence(
            to_diagnostic_array(AuthorityMsg(1, 1, src, "HUMAN", 1.0, "HUMAN", "model: x", epoch)),
            None,
        )
        on["/handlebar/wrench"](drivers.wrench_msg(20_000_000, "handlebar", (1.0, 0.0, 0.0)))
        forged = AuthorityMsg(2, 1, src, "ROBOT", -9.0, "ROBOT", "model: forged", epoch + 1)
        confidence(to_diagnostic_array(forged), None)  # a newer epoch: accepted, for now
        confidence(  # the genuine arbiter goes on: older epoch, a contradiction
            to_diagnostic_array(AuthorityMsg(3, 2, src, "HUMAN", 1.0, "HUMAN", "model: x", epoch)),
            None,
        )
        on["/handlebar/wrench"](drivers.wrench_msg(30_000_000, "handlebar", (1.0, 0.0, 0.0)))
        assert seen == [True, False]
        assert n.health.rejected.get("confidence.old_epoch") == 1
        assert n.cell.rules.state.value == "safe"
    finally:
        n.destroy_node()

"""jexo_assist (``pcrc-jexo-assist``): the exoskeleton cell's rules A1-A4 and its guidance law,
an extension beyond the thesis.

Inputs (model time from their stamps): ``jexo/grip/raw`` (TMMAS frames), ``grip/tare_sum``, ``handlebar/wrench``
(F_H) and ``jexo/laser/pose``. Runs the dead-sensor watch, the saturation / staleness checks,
the streaming reaction detector and :class:`pcrc_nodes.core.act.jexo_assist.AssistRules` once per
F_H sample (the tick), and publishes ``pcrc/authority`` (as an arbiter does: source, sequence,
epoch) and, while ROBOT, the guide's F_R on ``jexo/guidance/robot`` for ``pcrc-mux`` to gate.
Decided events go out on ``grip/reaction``. The rules live in the core; this node converts.
"""

from __future__ import annotations

import time
from typing import Unpack

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import Reaction, frame_from_image, reaction_to_msg, tare_from_msg
from pcrc_msgs_py.values import stamp_to_ns
from pcrc_nodes.core.act.jexo_assist import AssistParams, AssistPipeline
from pcrc_nodes.core.grip.reaction import ReactionEvent
from pcrc_nodes.nodes.common import Health, NodeOptions, declare, run_node

__all__ = ["JexoAssistNode", "main"]

_S = 1e-9


class JexoAssistNode(Node):
    """Grip frames + F_H + laser pose -> pcrc/authority + guidance command (ROBOT source)."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("jexo_assist", **kwargs)
        d = AssistParams()
        self.params = AssistParams(
            stale_s=declare(
                self, "stale_s", d.stale_s, "A4: no grip frame this long (s)", low=0.001, high=10.0
            ),
            saturated_cells=declare(
                self,
                "saturated_cells",
                d.saturated_cells,
                "A4: cells at full scale in a saturated frame",
                low=1,
                high=160,
            ),
            saturated_s=declare(
                self,
                "saturated_s",
                d.saturated_s,
                "A4: saturated this long (s)",
                low=0.001,
                high=10.0,
            ),
            recover_s=declare(
                self,
                "recover_s",
                d.recover_s,
                "A4: healthy grip input this long before events count (s)",
                low=0.001,
                high=60.0,
            ),
            resume_band_m=declare(
                self,
                "resume_band_m",
                d.resume_band_m,
                "A1: point within this of a path (m)",
                low=0.001,
                high=1.0,
            ),
            resume_settle_s=declare(
                self,
                "resume_settle_s",
                d.resume_settle_s,
                "A1: ... for this long (s)",
                low=0.001,
                high=60.0,
            ),
            human_hold_s=declare(
                self,
                "human_hold_s",
                d.human_hold_s,
                "A2: HUMAN at least this long (s)",
                low=0.001,
                high=60.0,
            ),
            unexpected_hold_s=declare(
                self,
                "unexpected_hold_s",
                d.unexpected_hold_s,
                "A3: HUMAN at least this long (s)",
                low=0.001,
                high=60.0,
            ),
        )
        budget = declare(
            self, "dead_budget_s", 0.5, "A4: constant/frozen frames this long", low=0.001, high=60.0
        )
        self.cell = AssistPipeline(self.params, budget)
        self.health = Health(self)
        self.pub_auth = self.health.publisher(DiagnosticArray, "pcrc/authority")
        self.pub_cmd = self.health.publisher(Float64MultiArray, "jexo/guidance/robot")
        self.pub_reaction = self.health.publisher(JointState, "grip/reaction")
        for key, mtype, cb in (
            ("jexo/grip/raw", Image, self._on_frame),
            ("handlebar/wrench", WrenchStamped, self._on_wrench),
            ("jexo/laser/pose", PoseStamped, self._on_pose),
            ("grip/tare_sum", JointState, self._on_tare),
        ):
            t = topic(key)
            self.create_subscription(mtype, t.name, cb, qos_profile(t.qos))
        self._seq = 0
        self._epoch = time.time_ns()
        self._source = self.get_fully_qualified_name()
        self._last_grip_t = -np.inf
        self._last_force_t = -np.inf

    def _on_frame(self, msg: Image) -> None:
        try:
            stamp, frame = frame_from_image(msg)
        except MessageError as e:
            self.health.reject("grip_frame", e.reason, e.detail)
            return
        t = stamp * _S
        if t <= self._last_grip_t:
            self.health.reject("grip_frame", "old_stamp")
            return
        self._last_grip_t = t
        self.health.accept("grip_frame")
        self._emit(self.cell.on_frame(t, frame))

    def _on_tare(self, msg: JointState) -> None:
        try:
            self.cell.on_tare(tare_from_msg(msg).tare_sum)
        except MessageError as e:
            self.health.reject("tare", e.reason, e.detail)

    def _on_pose(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        if not (np.isfinite(p.x) and np.isfinite(p.y)):
            self.health.reject("laser_pose", "non_finite")
            return
        self.cell.on_pose(p.x, p.y)

    def _on_wrench(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force
        v = (float(f.x), float(f.y), float(f.z))
        t = stamp_to_ns(msg.header.stamp) * _S
        if not all(np.isfinite(v)) or t <= self._last_force_t:
            self.health.reject("handlebar", "bad_sample")
            return
        self._last_force_t = t
        self.health.accept("handlebar")
        tick = self.cell.on_force(t, v)
        if tick is None:
            return
        d = tick.decision
        self._seq += 1
        self.pub_auth.publish(
            to_diagnostic_array(
                AuthorityMsg(
                    stamp_ns=stamp_to_ns(msg.header.stamp),
                    seq=self._seq,
                    source=self._source,
                    authority=d.authority.value,
                    Omega=0.0,
                    model=d.state.value,
                    reason=d.reason,
                    epoch=self._epoch,
                )
            )
        )
        self.health.state["state"] = d.state.value
        if tick.command is not None:
            self.pub_cmd.publish(Float64MultiArray(data=[float(x) for x in tick.command]))
        self._emit(list(tick.events))

    def _emit(self, events: list[ReactionEvent]) -> None:
        for e in events:
            kind = e.kind.value if e.kind is not None else "unclassified"
            r = Reaction(round(e.t_grip * 1e9), kind, e.lead_s, e.increase_pct, e.baseline, e.peak)
            self.pub_reaction.publish(reaction_to_msg(r))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-jexo-assist``."""
    return run_node(JexoAssistNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""jexo_assist (``pcrc-jexo-assist``): the exoskeleton cell's rules A1-A4 and its guidance law,
an extension beyond the thesis.

Inputs (model time from their stamps): ``grip/frame`` (the grip publisher's checked TMMAS
frames: A4's dead, saturated and stale checks), ``grip/reaction`` (the reaction node's decided
events), the arbiter's authority on ``confidence_topic`` (the confidence decision, an input of
A1), ``handlebar/wrench`` (F_H: the tick) and ``jexo/laser/pose``. Runs
:class:`pcrc_nodes.core.jexo.assist.AssistPipeline` once per F_H sample and publishes
``pcrc/authority`` and ``pcrc/robot_in_control`` (the cell's authority, as an arbiter does:
source, sequence, epoch), while
ROBOT the guide's F_R on ``jexo/guidance/robot`` for ``pcrc-mux`` to gate, and the path-accuracy
signals ``path_error``, ``bm``, ``accountable`` on ``pcrc/signals`` for the trackers. The rules
live in the core; this node converts.
"""

from __future__ import annotations

import time
from typing import Unpack

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from numpy.typing import NDArray
from rclpy.node import Node
from std_msgs.msg import Bool, Float64MultiArray

from pcrc_msgs_py.authority import (
    AuthorityConsumer,
    AuthorityMsg,
    from_diagnostic_array,
    to_diagnostic_array,
)
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import reaction_from_values, reaction_time_ns
from pcrc_msgs_py.values import NamedValues, Pose
from pcrc_nodes.core.jexo.assist import AssistParams, AssistPipeline, confidence_decision
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.inputs import (
    CONFIDENCE,
    GRIP_FRAME,
    HANDLEBAR,
    LASER_POSE,
    REACTION,
    AssistInputs,
)
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare,
    declare_future_tolerance,
    run_node,
    steady_ns,
    subscribe,
)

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
            event_delay_s=declare(
                self,
                "event_delay_s",
                d.event_delay_s,
                "an event decided at t_d is acted on from t_d + this (model time, s)",
                low=0.0,
                high=1.0,
            ),
            confidence_delay_s=declare(
                self,
                "confidence_delay_s",
                d.confidence_delay_s,
                "a confidence decision stamped t_c counts from t_c + this (model time, s)",
                low=0.0,
                high=1.0,
            ),
            arbiter_timeout_s=declare(
                self,
                "arbiter_timeout_s",
                d.arbiter_timeout_s,
                "A1: a confidence decision older than this (model time, s) is none",
                low=0.001,
                high=60.0,
            ),
        )
        budget = declare(
            self, "dead_budget_s", 0.5, "A4: constant/frozen frames this long", low=0.001, high=60.0
        )
        confidence_topic = declare(
            self,
            "confidence_topic",
            "pcrc/arbiter/authority",
            "the arbiter's authority (remapped off pcrc/authority): the confidence decision",
        )
        signal_step = declare(
            self,
            "signal_step",
            0.1,
            "publish pcrc/signals on stamps that are multiples of this (s): the trackers' grid",
            low=0.001,
            high=10.0,
        )
        confidence_source = declare(
            self,
            "confidence_source",
            "",
            "the arbiter's node name its authority must come from ('' = any)",
        )
        self._signal_step_ns = round(signal_step * 1e9)
        # the confidence stream judged as a mux judges authority: a contradiction (a second
        # publisher under the arbiter's name) means no confidence decision until it passes
        self.consumer = AuthorityConsumer(
            source=confidence_source or None,
            timeout_ns=round(self.params.arbiter_timeout_s * 1e9),
        )
        self.cell = AssistPipeline(self.params, budget)
        self.health = Health(self)
        self.pub_auth = self.health.publisher(DiagnosticArray, "pcrc/authority")
        self.pub_cmd = self.health.publisher(Float64MultiArray, "jexo/guidance/robot")
        lock = topic("pcrc/robot_in_control")  # as an arbiter does: True unless HUMAN
        self.pub_lock = self.create_publisher(Bool, lock.name, qos_profile(lock.qos))
        self.signals = SignalPublisher(self.health)
        # the contract's decoders and the stamp checks every node applies (the Jexo bag replay
        # applies the same: pcrc_nodes.core.jexo.inputs), counted under the inputs' names
        tolerance = declare_future_tolerance(self)
        for key, what, on_value in (
            ("grip/frame", GRIP_FRAME, self._on_frame),
            ("grip/reaction", REACTION, self._on_reaction),
            ("handlebar/wrench", HANDLEBAR, self._on_wrench),
            ("jexo/laser/pose", LASER_POSE, self._on_pose),
        ):
            subscribe(self, key, on_value, self.health, what=what, future_tolerance=tolerance)
        # the confidence decision: judged by the consumer (source, sequence, epoch) on arrival
        subscribe(
            self,
            "pcrc/authority",
            self._on_confidence,
            self.health,
            arrival=True,
            what=CONFIDENCE,
            name=confidence_topic,
        )
        self._seq = 0
        self._epoch = time.time_ns()
        self._source = self.get_fully_qualified_name()
        # the acceptance rules the Jexo bag replay applies too, counted on this node's health
        self.inputs = AssistInputs(self.health.counts)

    @property
    def _last_force_t(self) -> float:
        last = self.inputs.last_force_ns
        return -np.inf if last is None else last * _S

    def _on_frame(self, stamp: int, frame: NDArray[np.uint8], _now: int) -> None:
        self.inputs.frame(stamp)
        self.cell.on_frame(stamp * _S, frame)

    def _on_reaction(self, _stamp: int, values: NamedValues, _now: int) -> None:
        r = reaction_from_values(values)  # a MessageError is counted as reaction.<reason>
        kind = None if r.kind == "unclassified" else EventKind(r.kind)
        self.inputs.reaction()
        decided = reaction_time_ns(r) * _S
        if decided + self.params.event_delay_s < self._last_force_t:
            self.health.state["late_events"] = str(
                int(self.health.state.get("late_events", "0")) + 1
            )
        self.cell.on_reaction(kind, decided)

    def _on_confidence(self, _arrival: int, msg: DiagnosticArray, now: int) -> None:
        try:
            m = from_diagnostic_array(msg)
        except MessageError as e:
            self.inputs.reject(CONFIDENCE, e.reason, e.detail)
            return
        before = dict(self.consumer.rejected)
        if self.consumer.offer_msg(m, now) is None:
            grew = [k for k, v in self.consumer.rejected.items() if v != before.get(k, 0)]
            self.inputs.reject(CONFIDENCE, grew[0] if grew else "rejected")
            return
        self.inputs.confidence()
        if m.stamp_ns * _S + self.params.confidence_delay_s < self._last_force_t:
            n = int(self.health.state.get("late_confidence", "0")) + 1
            self.health.state["late_confidence"] = str(n)  # acted on later than the replay
        self.cell.on_confidence(m.stamp_ns * _S, confidence_decision(m.authority, m.reason))

    def _on_pose(self, _stamp: int, pose: Pose, _now: int) -> None:
        x, y, _ = pose.position
        self.cell.on_pose(x, y)

    def _on_wrench(self, stamp: int, force: NDArray[np.float64], _now: int) -> None:
        fx, fy, fz = force.tolist()
        v = (float(fx), float(fy), float(fz))
        self.inputs.force(stamp)
        clean = self.consumer.state(steady_ns()) in ("HUMAN", "ROBOT")
        tick = self.cell.on_force(stamp * _S, v, confidence_clean=clean)
        if tick is None:
            return
        d = tick.decision
        self._seq += 1
        self.pub_auth.publish(
            to_diagnostic_array(
                AuthorityMsg(
                    stamp_ns=stamp,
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
        if d.changed or self._seq % 10 == 1:
            self.pub_lock.publish(Bool(data=d.authority is not Authority.HUMAN))
        if tick.command is not None:
            self.pub_cmd.publish(Float64MultiArray(data=[float(x) for x in tick.command]))
        if stamp % self._signal_step_ns:
            return  # the trackers hold signals on their tick grid: publish only on it
        self.signals.publish(
            [
                (stamp, "path_error", tick.path_error),
                (stamp, "bm", float(tick.bm)),
                (stamp, "accountable", float(tick.accountable)),
            ]
        )


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-jexo-assist``."""
    return run_node(JexoAssistNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

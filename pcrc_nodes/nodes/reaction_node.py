"""reaction_node: grip reactions to unexpected events (thesis 3.3) and the grip signals.

Inputs: ``grip/sum`` (F_G, grasp state), ``handlebar/wrench`` (F_H, the load cell) and
``pcrc/signals`` (the movement switch ``bm``). Samples the grip publisher flags ``sensor_ok`` = 0
(a dead sensor) are counted as rejected and read as "not grasped", never as a grip. Each decided event goes out on ``grip/reaction``
with its kind, lead/lag and increase; ``reflex_rate`` and ``grasp_lost`` go out on
``pcrc/signals`` for the grip component of ``config/anbot_grit_blasting_grip.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Unpack

import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import Reaction, grip_sum_from_values, reaction_to_msg
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.grip.reaction import DetectorConfig, ReactionDetector, ReactionEvent
from pcrc_nodes.core.grip.signal import GripSignals
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["ReactionConfig", "ReactionNode", "main"]

_NS = 1e-9


@dataclass(frozen=True, slots=True)
class ReactionConfig:
    """The node's parameters, read once."""

    detector: DetectorConfig
    window_s: float
    lost_after_s: float
    switch_signal: str
    rate_hz: float


class ReactionNode(Node):
    """grip/sum + handlebar/wrench (+ bm) -> grip/reaction, pcrc/signals."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("reaction_node", **kwargs)
        d = DetectorConfig()
        self.config = c = ReactionConfig(
            detector=DetectorConfig(
                min_increase_pct=declare(
                    self,
                    "min_increase_pct",
                    d.min_increase_pct,
                    "a large grip increase (%)",
                    low=0.0,
                    high=1e5,
                ),
                trigger_ratio=declare(
                    self,
                    "trigger_ratio",
                    d.trigger_ratio,
                    "onset: F_G over this x baseline",
                    low=1.0,
                    high=100.0,
                ),
                trigger_abs=declare(
                    self,
                    "trigger_abs",
                    d.trigger_abs,
                    "onset: and this far above it",
                    low=0.0,
                    high=1e5,
                ),
                decide_s=declare(
                    self,
                    "decide_s",
                    d.decide_s,
                    "decide this long after the onset (s)",
                    low=0.1,
                    high=10.0,
                ),
                force_search_s=declare(
                    self,
                    "force_search_s",
                    d.force_search_s,
                    "look for the F_H onset within +- this of the grip onset (s)",
                    low=0.05,
                    high=5.0,
                ),
                force_rise_n=declare(
                    self,
                    "force_rise_n",
                    d.force_rise_n,
                    "F_H onset threshold (N)",
                    low=0.1,
                    high=1000.0,
                ),
            ),
            window_s=declare(
                self, "reflex_window_s", 60.0, "window of reflex_rate (s)", low=1.0, high=3600.0
            ),
            lost_after_s=declare(
                self,
                "lost_after_s",
                0.3,
                "grasp off this long under Bm = lost (s)",
                low=0.0,
                high=10.0,
            ),
            switch_signal=declare(self, "switch_signal", "bm", "signal on pcrc/signals holding Bm"),
            rate_hz=declare(self, "rate_hz", 20.0, "processing rate", low=1.0, high=1000.0),
        )
        self.detector = ReactionDetector(c.detector)
        self.signals = GripSignals(c.window_s, c.lost_after_s)
        self.grip_in: list[tuple[int, float, bool]] = []
        self.force_in: list[tuple[int, tuple[float, float, float]]] = []
        self.latest = 0
        self._published = -1
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self.pub = self.health.publisher(JointState, "grip/reaction")  # matches reported
        tol = declare_future_tolerance(self)
        h = self.health
        self._on_sum = subscribe(
            self, "grip/sum", self._sum, h, what="grip_sum", future_tolerance=tol
        ).callback
        self._on_wrench = subscribe(
            self, "handlebar/wrench", self._wrench, h, what="wrench", future_tolerance=tol
        ).callback
        self._on_signals = subscribe(
            self,
            "pcrc/signals",
            self._signals,
            h,
            future_tolerance=tol,
            wants=(c.switch_signal,),
        ).callback
        self.create_timer(1.0 / c.rate_hz, self._tick)

    def _sum(self, stamp: int, v: NamedValues, now_ns: int) -> None:
        try:
            self.grip_in.append(grip_sum_from_values(v))
        except MessageError as e:  # counted by subscribe()
            if e.reason == "sensor_dead":  # no grip reading, and certainly no grasp
                self.grip_in.append((stamp, float("nan"), False))
            raise

    def _wrench(self, stamp: int, f: NDArray[np.float64], now_ns: int) -> None:
        self.force_in.append((stamp, (float(f[0]), float(f[1]), float(f[2]))))

    def _signals(self, stamp: int, nv: NamedValues, now_ns: int) -> None:
        v = nv.as_dict()
        if self.config.switch_signal in v:
            self.signals.set_switch(v[self.config.switch_signal] >= 0.5)

    def _tick(self) -> None:
        grip, force = self.grip_in, self.force_in
        samples = sorted(  # (stamp, grip 0 | force 1, index): by stamp, grip first, then arrival
            [(s, 0, k) for k, (s, _, _) in enumerate(grip)]
            + [(s, 1, k) for k, (s, _) in enumerate(force)]
        )
        self.grip_in, self.force_in = [], []
        if not samples:
            return
        for stamp, which, k in samples:
            t = stamp * _NS
            try:
                if which == 0:
                    _, g, grasped = grip[k]
                    self.signals.set_grasp(t, bool(grasped))
                    if g != g:  # NaN: a dead-sensor sample, already counted as rejected
                        continue
                    events = self.detector.push_grip(t, float(g))
                    self.health.accept("grip_sum")
                else:
                    events = self.detector.push_force(t, force[k][1])
                    self.health.accept("wrench")
            except ValueError as err:
                self.health.reject("grip_sum" if which == 0 else "wrench", "out_of_order", str(err))
                continue
            self.latest = max(self.latest, stamp)
            for e in events:
                self._publish(e, stamp)
        if self.latest <= self._published:
            return  # nothing newer was accepted: never publish a stamp twice
        self._published = self.latest
        v = self.signals.values(self.latest * _NS)
        self.out.publish(
            [(self.latest, "reflex_rate", v.reflex_rate), (self.latest, "grasp_lost", v.grasp_lost)]
        )

    def _publish(self, e: ReactionEvent, decided_ns: int) -> None:
        self.signals.add_event(e)
        kind = e.kind.value if e.kind is not None else "unclassified"
        self.pub.publish(
            reaction_to_msg(
                Reaction(
                    round(e.t_grip / _NS),
                    kind,
                    e.lead_s,
                    e.increase_pct,
                    e.baseline,
                    e.peak,
                    decided_ns,
                )
            )
        )
        self.health.state["last_event"] = kind


def main(args: list[str] | None = None) -> int:
    """Run the reaction node (``python -m pcrc_nodes.nodes.reaction_node``)."""
    return run_node(ReactionNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

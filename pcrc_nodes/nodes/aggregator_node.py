"""confidence_aggregator: confidence (4.5) from every tracker's level at the same tick.

Subscribes ``pcrc/performance``; once every component of the case study has reported for tick
T, publishes ``pcrc/confidence`` (name = ['C', 'phi.<component>', ...]) stamped T.
"""

from __future__ import annotations

from collections import OrderedDict

from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import NamedValues, from_named_values, to_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import Health, declare, run_node

__all__ = ["AggregatorNode", "main"]

#: Incomplete ticks kept while waiting for slower trackers.
_PENDING = 50


class AggregatorNode(Node):
    """Joins per-component levels by tick stamp and applies the confidence model."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("confidence_aggregator", **kwargs)  # type: ignore[arg-type]
        path = declare(self, "case_study", "", "case-study YAML (config/*.yaml)")
        try:
            case = load_case_study(path)
        except PcrcError as e:
            raise ConfigError(str(e)) from None
        self.model = case.confidence_model()
        self.components = tuple(case.components)
        self.pending: OrderedDict[int, dict[str, float]] = OrderedDict()
        self.last_done: int | None = None
        self.health = Health(self)
        self.pub = self.health.publisher(JointState, "pcrc/confidence")
        self.create_subscription(
            JointState,
            topic("pcrc/performance").name,
            self._on_performance,
            qos_profile(topic("pcrc/performance").qos),
        )

    def _on_performance(self, msg: JointState) -> None:
        try:
            nv = from_named_values(msg)
        except MessageError as e:
            self.health.reject("performance", e.reason, e.detail)
            return
        if len(nv.names) != 1 or nv.names[0] not in self.components:
            self.health.reject("performance", "unknown_component", ",".join(nv.names))
            return
        phi = nv.values[0]
        if not 0.0 <= phi <= 1.0:
            self.health.reject("performance", "out_of_range", f"{phi}")
            return
        t = nv.stamp_ns
        if self.last_done is not None and t <= self.last_done:
            self.health.reject("performance", "late_or_repeated", str(t))
            return
        slot = self.pending.setdefault(t, {})
        if nv.names[0] in slot:
            self.health.reject("performance", "duplicate", nv.names[0])
            return
        slot[nv.names[0]] = phi
        self.health.accept(nv.names[0])
        if len(slot) == len(self.components):
            self._emit(t, slot)
        while len(self.pending) > _PENDING:
            old, _ = self.pending.popitem(last=False)
            self.health.reject("tick", "incomplete", str(old))

    def _emit(self, t: int, phi: dict[str, float]) -> None:
        # Older incomplete ticks can no longer complete in order: drop them.
        for old in [k for k in self.pending if k < t]:
            del self.pending[old]
            self.health.reject("tick", "incomplete", str(old))
        del self.pending[t]
        self.last_done = t
        C = self.model(phi)
        self.health.state["C"] = f"{C:.6f}"
        names = ("C", *(f"phi.{c}" for c in self.components))
        values = (C, *(phi[c] for c in self.components))
        self.pub.publish(to_named_values(NamedValues(stamp_ns=t, names=names, values=values)))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-aggregator``."""
    return run_node(AggregatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

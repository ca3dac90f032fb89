"""confidence_aggregator: confidence (4.5) from every tracker's level at the same tick.

Subscribes ``pcrc/performance``; once every component of the case study has reported for tick
T, publishes ``pcrc/confidence`` (name = ['C', 'phi.<component>', ...]) stamped T. The join is
:class:`pcrc_nodes.core.chain.aggregator.AggregatorCore`.
"""

from __future__ import annotations

from typing import Unpack

from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.cdr.joint_state import CdrNamedValuesEncoder
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.chain.aggregator import AggregatorCore
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["AggregatorNode", "main"]


class AggregatorNode(Node):
    """Feeds every tracker's level to an AggregatorCore and publishes complete ticks."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("confidence_aggregator", **kwargs)
        path = declare(self, "case_study", "", "case-study YAML (config/*.yaml)")
        tolerance = declare_future_tolerance(self)
        try:
            case = load_case_study(path)
        except PcrcError as e:
            raise ConfigError(str(e)) from None
        self.health = Health(self)
        self.core = AggregatorCore(
            case.confidence_model(), tuple(case.components), self.health.counts
        )
        self._encoder = CdrNamedValuesEncoder(("C", *(f"phi.{c}" for c in self.core.components)))
        self.pub = self.health.publisher(JointState, "pcrc/confidence")
        self._on_performance = subscribe(
            self, "pcrc/performance", self._performance, self.health, future_tolerance=tolerance
        ).callback

    def _performance(self, stamp_ns: int, nv: NamedValues, now_ns: int) -> None:
        c = self.core.performance(stamp_ns, nv.names, nv.values)
        if c is not None:
            self.pub.publish(self._encoder.encode(c.stamp_ns, (c.C, *c.phi)))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-aggregator``."""
    return run_node(AggregatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

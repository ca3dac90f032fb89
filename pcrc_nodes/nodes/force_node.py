"""force_extractor: operator force magnitude |F| from a load cell's ``WrenchStamped``."""

from __future__ import annotations

from typing import Unpack

import numpy as np
from rclpy.node import Node

from pcrc_nodes.core.observe.extract import ForceExtractor
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["ForceNode", "main"]


class ForceNode(Node):
    """handlebar/wrench -> force."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("force_extractor", **kwargs)
        name = declare(self, "signal", "force", "signal name to publish the magnitude as")
        self.extractor = ForceExtractor(name)
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self._on_wrench = subscribe(
            self,
            "handlebar/wrench",
            self._wrench,
            self.health,
            future_tolerance=declare_future_tolerance(self),
        ).callback

    def _wrench(self, stamp: int, force: np.ndarray, now_ns: int) -> None:
        self.health.accept("wrench")
        self.out.publish(self.extractor.feed(stamp, force))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-force``."""
    return run_node(ForceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

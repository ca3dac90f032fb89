"""hoist_extractor: Smart Hoist signals from the base's odometry, the two leg range sensors,
the impact input and the handlebar load cell."""

from __future__ import annotations

from typing import Unpack

import numpy as np
from rclpy.node import Node

from pcrc_msgs_py.values import Twist2
from pcrc_nodes.core.observe.extract import HoistExtractor
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["HoistNode", "main"]


class HoistNode(Node):
    """odom, ranges, impact, handle wrench -> velocity, acceleration, distances, impact, force."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("hoist_extractor", **kwargs)
        self.extractor = HoistExtractor()
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        tol = declare_future_tolerance(self)
        subscribe(self, "hoist/odom", self._on_odom, self.health, future_tolerance=tol)
        subscribe(self, "hoist/range_left", self._on_range_left, self.health, future_tolerance=tol)
        subscribe(
            self, "hoist/range_right", self._on_range_right, self.health, future_tolerance=tol
        )
        subscribe(self, "hoist/impact", self._on_impact, self.health, future_tolerance=tol)
        subscribe(self, "hoist/handle_wrench", self._on_wrench, self.health, future_tolerance=tol)

    def _on_odom(self, stamp: int, v: Twist2, now_ns: int) -> None:
        self.health.accept("odom")
        self.out.publish(self.extractor.odometry(stamp, v.vx, v.vy))

    def _on_range_left(self, stamp: int, r: float, now_ns: int) -> None:
        self.health.accept("range_left")
        self.out.publish(self.extractor.range(stamp, "left", r))

    def _on_range_right(self, stamp: int, r: float, now_ns: int) -> None:
        self.health.accept("range_right")
        self.out.publish(self.extractor.range(stamp, "right", r))

    def _on_impact(self, stamp: int, buttons: tuple[int, ...], now_ns: int) -> None:
        if not buttons:
            self.health.reject("impact", "too_few_buttons", "need buttons[0]")
            return
        self.health.accept("impact")
        self.out.publish(self.extractor.impact(stamp, bool(buttons[0])))

    def _on_wrench(self, stamp: int, f: np.ndarray, now_ns: int) -> None:
        self.health.accept("handle_wrench")
        self.out.publish(self.extractor.handle(stamp, f))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-hoist``."""
    return run_node(HoistNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

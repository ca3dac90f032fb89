"""switch_extractor: enabling-switch signals (1 only in the middle position) from ``switches``
(sensor_msgs/Joy). Default wiring: Bm enable/panic = buttons 0/1, Bb = buttons 2/3."""

from __future__ import annotations

from typing import Unpack

from rclpy.node import Node

from pcrc_nodes.core.observe.extract import SwitchExtractor
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["SwitchNode", "main"]


class SwitchNode(Node):
    """switches -> bm, bb."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("switch_extractor", **kwargs)
        names = declare(self, "signals", ["bm", "bb"], "signal name per switch")
        enable = declare(self, "enable_buttons", [0, 2], "Joy button of each enabling contact")
        panic = declare(
            self, "panic_buttons", [1, 3], "Joy button of each panic contact (-1: none)"
        )
        if not len(names) == len(enable) == len(panic):
            raise ConfigError("signals, enable_buttons and panic_buttons must have equal lengths")
        self.extractor = SwitchExtractor(
            {n: (int(e), int(p)) for n, e, p in zip(names, enable, panic, strict=True)}
        )
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self._on_joy = subscribe(
            self,
            "switches",
            self._joy,
            self.health,
            future_tolerance=declare_future_tolerance(self),
        ).callback

    def _joy(self, stamp: int, buttons: tuple[int, ...], now_ns: int) -> None:
        try:
            samples = self.extractor.feed(stamp, buttons)
        except ValueError as e:
            self.health.reject("switches", "too_few_buttons", str(e))
            return
        self.health.accept("switches")
        self.out.publish(samples)


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-switches``."""
    return run_node(SwitchNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

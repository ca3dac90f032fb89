"""force_extractor: operator force magnitude |F| from a load cell's ``WrenchStamped``."""

from __future__ import annotations

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import wrench_force
from pcrc_nodes.core.extract import ForceExtractor
from pcrc_nodes.nodes.common import Health, SignalPublisher, declare, run_node

__all__ = ["ForceNode", "main"]


class ForceNode(Node):
    """handlebar/wrench -> force."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("force_extractor", **kwargs)  # type: ignore[arg-type]
        name = declare(self, "signal", "force", "signal name to publish the magnitude as")
        self.extractor = ForceExtractor(name)
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        t = topic("handlebar/wrench")
        self.create_subscription(WrenchStamped, t.name, self._on_wrench, qos_profile(t.qos))

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            stamp, f = wrench_force(msg)
        except MessageError as e:
            self.health.reject("wrench", e.reason, e.detail)
            return
        self.health.accept("wrench")
        self.out.publish(self.extractor.feed(stamp, f))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-force``."""
    return run_node(ForceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

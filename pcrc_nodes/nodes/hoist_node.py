"""hoist_extractor: Smart Hoist signals from the base's odometry, the two leg range sensors,
the impact input and the handlebar load cell."""

from __future__ import annotations

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Joy, Range

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import joy_buttons, odometry_velocity, range_value, wrench_force
from pcrc_nodes.core.extract import HoistExtractor
from pcrc_nodes.nodes.common import Health, SignalPublisher, run_node

__all__ = ["HoistNode", "main"]


class HoistNode(Node):
    """odom, ranges, impact, handle wrench -> velocity, acceleration, distances, impact, force."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("hoist_extractor", **kwargs)  # type: ignore[arg-type]
        self.extractor = HoistExtractor()
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self.last: dict[str, int] = {}
        subs = (
            ("hoist/odom", Odometry, self._on_odom),
            ("hoist/range_left", Range, lambda m: self._on_range(m, "left")),
            ("hoist/range_right", Range, lambda m: self._on_range(m, "right")),
            ("hoist/impact", Joy, self._on_impact),
            ("hoist/handle_wrench", WrenchStamped, self._on_wrench),
        )
        for name, mtype, cb in subs:
            t = topic(name)
            self.create_subscription(mtype, t.name, cb, qos_profile(t.qos))

    def _fresh(self, what: str, stamp: int) -> bool:
        if stamp <= self.last.get(what, -1):
            self.health.reject(what, "stamp_not_increasing", str(stamp))
            return False
        self.last[what] = stamp
        self.health.accept(what)
        return True

    def _on_odom(self, msg: Odometry) -> None:
        try:
            stamp, v = odometry_velocity(msg)
        except MessageError as e:
            self.health.reject("odom", e.reason, e.detail)
            return
        if self._fresh("odom", stamp):
            self.out.publish(self.extractor.odometry(stamp, v.vx, v.vy))

    def _on_range(self, msg: Range, side: str) -> None:
        try:
            stamp, r = range_value(msg)
        except MessageError as e:
            self.health.reject(f"range_{side}", e.reason, e.detail)
            return
        if self._fresh(f"range_{side}", stamp):
            self.out.publish(self.extractor.range(stamp, side, r))

    def _on_impact(self, msg: Joy) -> None:
        try:
            stamp, buttons, _ = joy_buttons(msg)
        except MessageError as e:
            self.health.reject("impact", e.reason, e.detail)
            return
        if not buttons:
            self.health.reject("impact", "too_few_buttons", "need buttons[0]")
            return
        if self._fresh("impact", stamp):
            self.out.publish(self.extractor.impact(stamp, bool(buttons[0])))

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            stamp, f = wrench_force(msg)
        except MessageError as e:
            self.health.reject("handle_wrench", e.reason, e.detail)
            return
        if self._fresh("handle_wrench", stamp):
            self.out.publish(self.extractor.handle(stamp, f))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-hoist``."""
    return run_node(HoistNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""blasting_extractor: blasting angle, path error, section and path variation from the nozzle
pose and a configured wall plane and expected path."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import pose_from_msg
from pcrc_nodes.core.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.extract import BlastingExtractor
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import Health, SignalPublisher, declare, run_node

__all__ = ["BlastingNode", "main"]


class BlastingNode(Node):
    """nozzle/pose -> blasting_angle, path_error, section, path_variation."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("blasting_extractor", **kwargs)  # type: ignore[arg-type]
        origin = declare(self, "wall_origin", [0.0, 0.0, 0.0], "wall plane origin (m)")
        u = declare(self, "wall_u", [1.0, 0.0, 0.0], "wall axis u (along), unit")
        v = declare(self, "wall_v", [0.0, 0.0, 1.0], "wall axis v (up), unit")
        verts = declare(
            self,
            "path_vertices",
            [0.2, 1.2, 1.0, 1.2, 1.0, 0.6, 0.2, 0.6, 0.2, 1.2],
            "expected path on the wall: u0, v0, u1, v1, ... (m)",
        )
        sections = declare(self, "path_sections", [1, 2, 3, 4], "section label per segment")
        min_speed = declare(
            self,
            "min_speed",
            0.02,
            "m/s below which the blasting point counts as still",
            low=0.0,
            high=10.0,
        )
        t_step = declare(
            self, "t_step", 0.1, "tick period of path variation (s)", low=0.001, high=10.0
        )
        try:
            wall = WallPlane(np.asarray(origin, float), np.asarray(u, float), np.asarray(v, float))
            if len(verts) % 2:  # type: ignore[arg-type]
                raise ValueError("path_vertices needs an even number of values")
            path = ExpectedPath(np.asarray(verts, float).reshape(-1, 2), list(sections))  # type: ignore[call-overload]
        except ValueError as e:
            raise ConfigError(f"blasting_extractor parameters: {e}") from None
        self.extractor = BlastingExtractor(wall, path, round(t_step * 1e9), min_speed)
        self.last_stamp = -1
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        t = topic("nozzle/pose")
        self.create_subscription(PoseStamped, t.name, self._on_pose, qos_profile(t.qos))

    def _on_pose(self, msg: PoseStamped) -> None:
        try:
            stamp, pose = pose_from_msg(msg)
        except MessageError as e:
            self.health.reject("pose", e.reason, e.detail)
            return
        if stamp <= self.last_stamp:
            self.health.reject("pose", "stamp_not_increasing", str(stamp))
            return
        self.last_stamp = stamp
        self.health.accept("pose")
        self.out.publish(self.extractor.feed(stamp, pose.position, pose.orientation))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-blasting``."""
    return run_node(BlastingNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""blasting_extractor: blasting angle, path error, section and path variation from the nozzle
pose and a configured wall plane and expected path. The pose may be any tool pose in any frame
(e.g. the UR driver's TCP pose in its base frame) given ``base_pose`` and ``tool_offset``."""

from __future__ import annotations

from typing import Any, Unpack

from rclpy.node import Node

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import Pose
from pcrc_nodes.core.config.base import validate
from pcrc_nodes.core.config.geometry import BlastingGeometry
from pcrc_nodes.core.observe.extract import BlastingExtractor
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    SignalPublisher,
    declare,
    declare_future_tolerance,
    run_node,
    subscribe,
)

__all__ = ["BlastingNode", "main"]


class BlastingNode(Node):
    """nozzle/pose -> blasting_angle, path_error, section, path_variation."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("blasting_extractor", **kwargs)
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
        base = declare(
            self,
            "base_pose",
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            "pose of the incoming pose's frame in the wall frame, T_wall_base: x y z (m) qx qy qz"
            " qw (for the UR driver's tcp_pose_broadcaster/pose: its 'base' frame)",
        )
        tool = declare(
            self,
            "tool_offset",
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            "pose of the nozzle tip in the frame the incoming pose describes, T_tcp_nozzle:"
            " x y z (m) qx qy qz qw (identity when the pendant's TCP is the nozzle tip)",
        )
        self.pose_frame = declare(
            self,
            "pose_frame",
            "",
            "header frame_id the incoming poses must carry ('' accepts any; 'base' for the UR"
            " driver): a pose in another frame is rejected, not misread",
        )
        geometry = validate(
            {
                "wall_origin": list(origin),
                "wall_u": list(u),
                "wall_v": list(v),
                "path_vertices": list(verts),
                "path_sections": list(sections),
                "min_speed": min_speed,
                "t_step": t_step,
                "base_pose": list(base),
                "tool_offset": list(tool),
                "pose_frame": self.pose_frame,
            },
            BlastingGeometry,
            "blasting_extractor parameters",
        )  # the same model `load_blasting` checks a parameter file with; ConfigError otherwise
        wall, path, frames = geometry.wall(), geometry.path(), geometry.frames()
        self.extractor = BlastingExtractor(wall, path, round(t_step * 1e9), min_speed, frames)
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self._on_pose = subscribe(
            self,
            "nozzle/pose",
            self._pose,
            self.health,
            future_tolerance=declare_future_tolerance(self),
            check=self._check_frame if self.pose_frame else None,
        ).callback

    def _check_frame(self, msg: Any) -> None:
        if msg.header.frame_id != self.pose_frame:
            raise MessageError("wrong_frame", repr(msg.header.frame_id))

    def _pose(self, stamp: int, pose: Pose, now_ns: int) -> None:
        self.health.accept("pose")
        self.out.publish(self.extractor.feed(stamp, pose.position, pose.orientation))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-blasting``."""
    return run_node(BlastingNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

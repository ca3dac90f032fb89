"""manipulability_extractor: UR-10 manipulability w from ``joint_states`` (Pinocchio, the
``ur10_robot.urdf`` of example-robot-data) onto ``pcrc/signals``."""

from __future__ import annotations

from typing import Unpack

from rclpy.node import Node

from pcrc_msgs_py.values import JointPositions
from pcrc_nodes.core.observe.extract import ManipulabilityExtractor
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, UR10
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

__all__ = ["ManipulabilityNode", "main"]


class ManipulabilityNode(Node):
    """joint_states -> manipulability."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("manipulability_extractor", **kwargs)
        frame = declare(self, "tool_frame", "tool0", "URDF frame whose Jacobian is used")
        self.joints = tuple(declare(self, "joints", list(JOINT_NAMES), "joint names in URDF order"))
        try:
            self.extractor = ManipulabilityExtractor(UR10(frame=frame))
        except ValueError as e:
            raise ConfigError(f"parameter tool_frame: {e}") from None
        self.health = Health(self)
        self.out = SignalPublisher(self.health)
        self._on_joints = subscribe(
            self,
            "joint_states",
            self._joints,
            self.health,
            future_tolerance=declare_future_tolerance(self),
        ).callback

    def _joints(self, stamp: int, joints: JointPositions, now_ns: int) -> None:
        q = joints.select(self.joints)  # a MessageError here is counted by subscribe
        self.health.accept("joint_states")
        self.out.publish(self.extractor.feed(stamp, q))


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-manipulability``."""
    return run_node(ManipulabilityNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

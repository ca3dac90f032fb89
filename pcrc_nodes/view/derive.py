"""What the bridge derives from the robot's streams: frame transforms and the 3-D scene.

ROS-free: it reads any message object with the fields of ``sensor_msgs/JointState`` and
``geometry_msgs/PoseStamped`` (rclpy's or rosbags'), so the live bridge and the bag exporter
share it. A joint state gives ``wall -> base_link -> <links>`` (plus ``wall -> nozzle`` from
the last nozzle pose); the scene adds the wall, the expected path, the arm and the blasting
point. Bad input (a missing joint, NaN, a zero quaternion) is counted and skipped.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, SceneUpdate, Vector3
from numpy.typing import NDArray

from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw
from pcrc_nodes.view.frames import (
    BASE_FRAME,
    WORLD_FRAME,
    RobotFrames,
    Transform,
    transform_from_matrix,
)
from pcrc_nodes.view.scene import CellGeometry, scene_update, timestamp

__all__ = ["Deriver", "frame_transforms", "stamp_ns"]

FloatArray = NDArray[np.float64]


def stamp_ns(msg: Any) -> int:
    """A message's header stamp in nanoseconds."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def frame_transforms(stamp: int, frames: list[Transform]) -> FrameTransforms:
    """`Transform`s as one ``foxglove.FrameTransforms`` stamped ``stamp`` (ns)."""
    ts = timestamp(stamp)
    return FrameTransforms(
        transforms=[
            FrameTransform(
                timestamp=ts,
                parent_frame_id=f.parent,
                child_frame_id=f.child,
                translation=Vector3(x=f.translation[0], y=f.translation[1], z=f.translation[2]),
                rotation=Quaternion(
                    x=f.rotation[0], y=f.rotation[1], z=f.rotation[2], w=f.rotation[3]
                ),
            )
            for f in frames
        ]
    )


class Deriver:
    """Frames and scene of one ANBOT cell, fed joint states and nozzle poses as they come."""

    def __init__(self, geometry: CellGeometry | None = None) -> None:
        self.geometry = geometry or CellGeometry.anbot()
        self.robot = RobotFrames(self.geometry.base)
        self.nozzle: Transform | None = None
        self._nozzle_T: FloatArray | None = None
        self.link_poses: dict[str, FloatArray] | None = None
        #: inputs skipped, by reason
        self.rejected: dict[str, int] = {}

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def on_pose(self, msg: Any) -> bool:
        """Remember the nozzle pose (``PoseStamped``); False, counted, if it is not finite."""
        p, o = msg.pose.position, msg.pose.orientation
        pos = np.array([p.x, p.y, p.z], dtype=float)
        quat = np.array([o.x, o.y, o.z, o.w], dtype=float)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(quat))) or not quat.any():
            self._reject("bad_pose")
            return False
        quat = quat / np.linalg.norm(quat)
        T = np.eye(4)
        T[:3, :3] = matrix_from_quat_xyzw(quat)
        T[:3, 3] = pos
        self._nozzle_T = T
        self.nozzle = transform_from_matrix(msg.header.frame_id or WORLD_FRAME, "nozzle", T)
        return True

    def frames(self, msg: Any) -> list[Transform] | None:
        """The transforms for one ``JointState`` (None, counted, if it lacks a UR-10 joint or
        holds a non-finite position)."""
        try:
            q = self.robot.joint_vector(list(msg.name), list(msg.position))
        except ValueError:
            self._reject("bad_joint_state")
            return None
        self.link_poses = self.robot.link_poses(q)
        out = [self.robot.base_transform()]
        out += [transform_from_matrix(BASE_FRAME, n, T) for n, T in self.link_poses.items()]
        if self.nozzle is not None:
            out.append(self.nozzle)
        return out

    def scene(self, stamp: int) -> SceneUpdate:
        """The scene with the last arm pose and blasting point, stamped ``stamp`` (ns)."""
        point = nozzle = None
        if self._nozzle_T is not None:
            nozzle = self._nozzle_T[:3, 3]
            uv = blasting_point(nozzle, self._nozzle_T[:3, 2], self.geometry.wall)
            point = None if uv is None else self.geometry.wall.to_world(uv)
        return scene_update(self.geometry, stamp, self.link_poses, point, nozzle)

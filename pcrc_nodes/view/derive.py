"""What the bridge derives from the robot's streams: frame transforms, the 3-D scene, F_G.

ROS-free: it reads any message object with the fields of ``sensor_msgs/JointState``,
``geometry_msgs/PoseStamped`` and ``sensor_msgs/Image`` (rclpy's or rosbags'), so the live bridge
and the bag exporter share it. A `CellKind` says what a cell's robot is: the ANBOT's UR-10
(``wall -> base_link -> <links>``, plus ``wall -> nozzle`` from the last nozzle pose, the
blasting point where the nozzle's axis meets the wall) or the Jexo exoskeleton (``wall ->
jexo_aim -> <links>`` of ``config/urdf/jexo.urdf``, plus ``wall -> laser_point`` where the
forward-kinematics laser beam meets the wall). The scene adds the wall, the expected paths,
the arm and the blasting (laser) point. `GripForce` is the Jexo's F_G, the tared sum of a raw
grip frame, as the assist node computes it. Bad input (a missing joint, NaN, a zero
quaternion, a frame before any tare) is counted and skipped.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from typing import Any, NamedTuple

import numpy as np
from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, SceneUpdate, Vector3
from numpy.typing import NDArray

from pcrc_nodes import cell_kinds
from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw
from pcrc_nodes.view.frames import (
    WORLD_FRAME,
    LinkFrames,
    RobotFrames,
    Transform,
    transform_from_matrix,
)
from pcrc_nodes.view.scene import CellGeometry, scene_update, timestamp

__all__ = [
    "GRIP_FORCE_SCHEMA",
    "CellKind",
    "Deriver",
    "GripForce",
    "frame_transforms",
    "kind_for_topics",
    "stamp_ns",
]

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


class CellKind(NamedTuple):
    """What a cell's robot is, for the derived frames and scene."""

    name: str
    geometry: CellGeometry
    frames: Callable[[CellGeometry], LinkFrames]
    #: the pose topic (relative to the namespace) the deriver reads, None if none
    pose_topic: str | None
    #: the child frame of the pose (ANBOT) or of the beam's wall point (Jexo)
    point_frame: str
    #: the link whose origin and z axis are the beam (the Jexo's laser); None: the pose's
    beam_link: str | None = None
    #: a topic (relative) only this kind of cell has, to recognise it in a graph or a bag
    marker_topic: str | None = None
    #: whether its raw grip frames give F_G (``view/grip_force``: the Jexo's tared grip sum)
    grip_force: bool = False

    @classmethod
    def anbot(cls, geometry: CellGeometry | None = None) -> CellKind:
        """The ANBOT cell: the UR-10, its nozzle pose and the blasting point."""
        return cls(
            "anbot",
            geometry or CellGeometry.anbot(),
            lambda g: RobotFrames(g.base),
            "nozzle/pose",
            "nozzle",
        )

    @classmethod
    def jexo(cls, _geometry: CellGeometry | None = None) -> CellKind:
        """The Jexo exoskeleton cell: its URDF, the laser beam and point from its joints (its
        geometry is its own: an ANBOT ``geometry`` does not apply)."""
        from pcrc_nodes.view.jexo import LASER_FRAME, JexoFrames

        return cls(
            "jexo",
            CellGeometry.jexo(),
            lambda _g: JexoFrames(),
            None,
            "laser_point",
            beam_link=LASER_FRAME,
            marker_topic=cell_kinds.JEXO.marker_topic,
            grip_force=True,
        )


def kind_for_topics(
    topics: Collection[str], namespace: str, geometry: CellGeometry | None = None
) -> CellKind:
    """The frames and scene of the cell kind (`pcrc_nodes.cell_kinds`) of the graph (or bag) under
    ``namespace``: the Jexo's if it has the Jexo's laser pose, else the ANBOT's (with
    ``geometry``)."""
    kind: CellKind = cell_kinds.for_topics(topics, namespace).part("view")(geometry)
    return kind


class Deriver:
    """Frames and scene of one cell, fed joint states (and nozzle poses) as they come."""

    def __init__(self, geometry: CellGeometry | None = None, kind: CellKind | None = None) -> None:
        self.kind = kind or CellKind.anbot(geometry)
        self.geometry = self.kind.geometry
        self.robot = self.kind.frames(self.geometry)
        self.nozzle: Transform | None = None
        self._nozzle_T: FloatArray | None = None
        #: the last beam (Jexo): its origin and where it meets the wall, wall frame
        self.beam: tuple[FloatArray, FloatArray] | None = None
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
        frame = msg.header.frame_id or WORLD_FRAME
        self.nozzle = transform_from_matrix(frame, self.kind.point_frame, T)
        return True

    def frames(self, msg: Any) -> list[Transform] | None:
        """The transforms for one ``JointState`` (None, counted, if it lacks a joint of the
        robot or holds a non-finite position)."""
        try:
            q = self.robot.joint_vector(list(msg.name), list(msg.position))
        except ValueError:
            self._reject("bad_joint_state")
            return None
        self.link_poses = self.robot.link_poses(q)
        base = self.robot.base_frame
        out = [self.robot.base_transform()]
        out += [transform_from_matrix(base, n, T) for n, T in self.link_poses.items()]
        if self.kind.beam_link is not None:
            B = self.robot.base @ self.link_poses[self.kind.beam_link]
            uv = blasting_point(B[:3, 3], B[:3, 2], self.geometry.wall)
            self.beam = None
            if uv is not None:
                P = B.copy()
                P[:3, 3] = self.geometry.wall.to_world(uv)
                self.beam = (B[:3, 3], P[:3, 3])
                out.append(transform_from_matrix(WORLD_FRAME, self.kind.point_frame, P))
        if self.nozzle is not None:
            out.append(self.nozzle)
        return out

    def scene(self, stamp: int) -> SceneUpdate:
        """The scene with the last arm pose and blasting point, stamped ``stamp`` (ns)."""
        point = nozzle = None
        if self.beam is not None:
            nozzle, point = self.beam
        elif self.kind.beam_link is not None and self._nozzle_T is not None:
            point = self._nozzle_T[:3, 3]  # a recorded laser point, no joint state yet
        elif self._nozzle_T is not None:
            nozzle = self._nozzle_T[:3, 3]
            uv = blasting_point(nozzle, self._nozzle_T[:3, 2], self.geometry.wall)
            point = None if uv is None else self.geometry.wall.to_world(uv)
        return scene_update(self.geometry, stamp, self.link_poses, point, nozzle)


#: The JSON schema of the derived ``<ns>/view/grip_force`` channel.
GRIP_FORCE_SCHEMA: dict[str, Any] = {
    "title": "pcrc.GripForce",
    "description": "F_G: the tared sum of a raw TMMAS grip frame (sum - tare_sum)",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
        },
        "F_G": {"type": "number", "description": "tared sum (raw P units)"},
        "sum": {"type": "number", "description": "sum of the frame's cells"},
        "tare_sum": {"type": "number", "description": "the bare bar's sum (grip/tare_sum)"},
    },
}


class GripForce:
    """F_G of the Jexo's raw grip frames: sum(frame) - tare, the assist node's formula."""

    def __init__(self) -> None:
        self.tare: float | None = None
        self.rejected: dict[str, int] = {}

    def on_tare(self, msg: Any) -> None:
        """A ``grip/tare_sum`` JointState (name ``tare_sum``)."""
        values = dict(zip(msg.name, msg.position, strict=False))
        t = values.get("tare_sum")
        if t is None or not np.isfinite(t):
            self.rejected["bad_tare"] = self.rejected.get("bad_tare", 0) + 1
            return
        self.tare = float(t)

    def on_frame(self, msg: Any) -> dict[str, Any] | None:
        """The F_G message of one raw frame (``sensor_msgs/Image``, mono8); None before a
        tare (counted)."""
        if self.tare is None:
            self.rejected["no_tare"] = self.rejected.get("no_tare", 0) + 1
            return None
        total = float(np.frombuffer(bytes(msg.data), dtype=np.uint8).astype(np.int64).sum())
        return {
            "timestamp": {"sec": int(msg.header.stamp.sec), "nsec": int(msg.header.stamp.nanosec)},
            "F_G": total - self.tare,
            "sum": total,
            "tare_sum": self.tare,
        }

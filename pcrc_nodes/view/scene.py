"""The ANBOT cell's 3-D scene: the wall, the expected path, the blasting point and the arm.

`CellGeometry` is plain data (the wall plane and size, the expected path, where the robot
stands), by default the simulated ANBOT cell's (`pcrc_nodes.core.sim.anbot`), optionally read
from the ``blasting`` section of a standard ROS 2 parameter file (``config/params/anbot.yaml``),
the same values the blasting extractor uses. `scene_update` turns it, with the link poses and
the current blasting point, into a Foxglove ``SceneUpdate``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from foxglove.messages import (
    Color,
    CubePrimitive,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector3,
)
from numpy.typing import NDArray

from pcrc_nodes.core.config.geometry import load_blasting
from pcrc_nodes.core.observe.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.observe.kinematics import quat_xyzw_from_matrix
from pcrc_nodes.core.sim.anbot import BASE, EXPECTED_LOOP, WALL, WALL_SIZE
from pcrc_nodes.view.frames import BASE_FRAME, WORLD_FRAME

__all__ = ["ARM_CHAIN", "CellGeometry", "scene_update", "timestamp"]

FloatArray = NDArray[np.float64]

#: The links the arm's drawn skeleton runs through, base to nozzle.
ARM_CHAIN = (
    "base",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
    "tool0",
)
#: Half the thickness of the drawn wall slab, m (drawn behind the plane, away from the robot).
_WALL_DEPTH = 0.02

_BLUE = Color(r=0.12, g=0.35, b=0.95, a=1.0)
_RED = Color(r=0.95, g=0.15, b=0.1, a=1.0)
_GREY = Color(r=0.6, g=0.6, b=0.62, a=1.0)
_WALL_COLOUR = Color(r=0.85, g=0.8, b=0.7, a=0.6)


class CellGeometry(NamedTuple):
    """Where the wall, its expected path and the robot are, in the wall frame."""

    wall: WallPlane
    size: tuple[float, float]
    path: ExpectedPath
    base: FloatArray

    @classmethod
    def anbot(cls) -> CellGeometry:
        """The simulated ANBOT cell (what ``pcrc sim anbot`` plays)."""
        return cls(WALL, WALL_SIZE, EXPECTED_LOOP, BASE)

    @classmethod
    def from_params_file(cls, path: Path) -> CellGeometry:
        """The wall and path of a parameter file's ``blasting`` node (any namespace wildcard),
        the rest as in `anbot`; raises `ConfigError` naming the file and the key."""
        geometry = load_blasting(path)
        default = cls.anbot()
        return cls(geometry.wall(), default.size, geometry.path(), default.base)

    def path_points(self) -> FloatArray:
        """The expected path's vertices in 3-D (N x 3, wall frame)."""
        return np.array([self.wall.to_world(p) for p in self.path.vertices])

    def wall_pose(self) -> tuple[FloatArray, FloatArray]:
        """Centre (3,) and orientation (x, y, z, w) of the drawn wall slab: its x along u,
        y along v, z along the normal; the slab lies just behind the plane."""
        w, h = self.size
        n = self.wall.normal
        centre = self.wall.origin + self.wall.u * w / 2 + self.wall.v * h / 2 - n * _WALL_DEPTH
        R = np.column_stack([self.wall.u, self.wall.v, n])
        return centre, quat_xyzw_from_matrix(R)


def timestamp(ns: int) -> Timestamp:
    """A Foxglove timestamp from nanoseconds."""
    return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def _p(x: Sequence[float] | FloatArray) -> Point3:
    return Point3(x=float(x[0]), y=float(x[1]), z=float(x[2]))


def _pose(p: Sequence[float] | FloatArray, q: Sequence[float] | FloatArray) -> Pose:
    return Pose(
        position=Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
        orientation=Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])),
    )


_IDENTITY = (0.0, 0.0, 0.0, 1.0)


def scene_update(
    geometry: CellGeometry,
    stamp_ns: int,
    link_poses: Mapping[str, FloatArray] | None,
    blasting_point: FloatArray | None,
    nozzle: FloatArray | None = None,
) -> SceneUpdate:
    """The whole scene at ``stamp_ns``: wall and path (wall frame), the arm's skeleton through
    the link origins (base_link frame) and the blasting point with the nozzle's jet to it."""
    ts = timestamp(stamp_ns)
    centre, q = geometry.wall_pose()
    w, h = geometry.size
    entities = [
        SceneEntity(
            timestamp=ts,
            frame_id=WORLD_FRAME,
            id="wall",
            cubes=[
                CubePrimitive(
                    pose=_pose(centre, q),
                    size=Vector3(x=w, y=h, z=2 * _WALL_DEPTH),
                    color=_WALL_COLOUR,
                )
            ],
        ),
        SceneEntity(
            timestamp=ts,
            frame_id=WORLD_FRAME,
            id="expected_path",
            lines=[
                LinePrimitive(
                    type=LinePrimitiveLineType.LineStrip,
                    pose=_pose((0, 0, 0), _IDENTITY),
                    thickness=0.015,
                    points=[_p(x) for x in geometry.path_points()],
                    color=_BLUE,
                )
            ],
        ),
    ]
    if link_poses is not None:
        origins = [link_poses[n][:3, 3] for n in ARM_CHAIN if n in link_poses]
        entities.append(
            SceneEntity(
                timestamp=ts,
                frame_id=BASE_FRAME,
                id="arm",
                lines=[
                    LinePrimitive(
                        type=LinePrimitiveLineType.LineStrip,
                        pose=_pose((0, 0, 0), _IDENTITY),
                        thickness=0.07,
                        points=[_p(o) for o in origins],
                        color=_GREY,
                    )
                ],
                spheres=[
                    SpherePrimitive(
                        pose=_pose(o, _IDENTITY),
                        size=Vector3(x=0.1, y=0.1, z=0.1),
                        color=_GREY,
                    )
                    for o in origins
                ],
            )
        )
    if blasting_point is not None:
        jet = []
        if nozzle is not None:
            jet = [
                LinePrimitive(
                    type=LinePrimitiveLineType.LineStrip,
                    pose=_pose((0, 0, 0), _IDENTITY),
                    thickness=0.01,
                    points=[_p(nozzle), _p(blasting_point)],
                    color=_RED,
                )
            ]
        entities.append(
            SceneEntity(
                timestamp=ts,
                frame_id=WORLD_FRAME,
                id="blasting_point",
                spheres=[
                    SpherePrimitive(
                        pose=_pose(blasting_point, _IDENTITY),
                        size=Vector3(x=0.05, y=0.05, z=0.05),
                        color=_RED,
                    )
                ],
                lines=jet,
            )
        )
    return SceneUpdate(entities=entities)

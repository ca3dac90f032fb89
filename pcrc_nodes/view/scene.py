"""A cell's 3-D scene: the wall, the expected path(s), the blasting (laser) point and the arm.

`CellGeometry` is plain data (the wall plane and its drawn extent, the expected paths, where the
robot stands, which links its drawn skeleton runs through): `CellGeometry.anbot` is the
simulated ANBOT cell's (`pcrc_nodes.core.sim.anbot`), `CellGeometry.jexo` the Jexo
exoskeleton cell's (`pcrc_nodes.core.jexo`: both loops from `guidance`, the shoulder's aim
point from `pointing`); the ANBOT's is optionally read from the ``blasting`` section of a
standard ROS 2 parameter file (``config/params/anbot.yaml``), the same values the blasting
extractor uses. `scene_update` turns it, with the link poses and the current blasting point,
into a Foxglove ``SceneUpdate``.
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
from pcrc_nodes.core.jexo.guidance import PATHS
from pcrc_nodes.core.jexo.pointing import AIM0
from pcrc_nodes.core.observe.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.observe.kinematics import quat_xyzw_from_matrix
from pcrc_nodes.core.sim.anbot import BASE, EXPECTED_LOOP, WALL, WALL_SIZE
from pcrc_nodes.view.frames import BASE_FRAME, WORLD_FRAME
from pcrc_nodes.view.jexo import BASE_FRAME as JEXO_BASE_FRAME

__all__ = ["ARM_CHAIN", "JEXO_CHAIN", "CellGeometry", "scene_update", "timestamp"]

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


#: The Jexo's drawn skeleton: shoulder, elbow, hand (links of ``config/urdf/jexo.urdf``).
JEXO_CHAIN = ("jexo_shoulder", "jexo_forearm", "jexo_hand")


class CellGeometry(NamedTuple):
    """Where the wall, its expected paths and the robot are, in the wall frame."""

    wall: WallPlane
    #: the drawn wall's width and height along u and v, m
    size: tuple[float, float]
    path: ExpectedPath
    #: the pose of the robot's base frame in the wall frame
    base: FloatArray
    #: where the drawn wall starts, (u, v) m
    corner: tuple[float, float] = (0.0, 0.0)
    #: further expected paths (the Jexo's second loop)
    extra_paths: tuple[ExpectedPath, ...] = ()
    #: the links the drawn arm runs through, and the frame their poses are given in
    chain: tuple[str, ...] = ARM_CHAIN
    base_frame: str = BASE_FRAME

    @classmethod
    def anbot(cls) -> CellGeometry:
        """The simulated ANBOT cell (what ``pcrc sim anbot`` plays)."""
        return cls(WALL, WALL_SIZE, EXPECTED_LOOP, BASE)

    @classmethod
    def jexo(cls) -> CellGeometry:
        """The simulated Jexo cell (``pcrc sim jexo``): the wall of ``jexo/laser/pose``
        (x right, y up, z toward the operator), both loops (closed), the shoulder's aim point."""
        wall = WallPlane(np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
        loops = [ExpectedPath(np.vstack([p, p[:1]])) for p in PATHS]
        base = np.eye(4)
        base[:2, 3] = AIM0
        lo = np.min(np.vstack(PATHS), axis=0) - 0.15
        hi = np.max(np.vstack(PATHS), axis=0) + 0.15
        size = (float(hi[0] - lo[0]), float(hi[1] - lo[1]))
        return cls(
            wall,
            size,
            loops[0],
            base,
            corner=(float(lo[0]), float(lo[1])),
            extra_paths=tuple(loops[1:]),
            chain=JEXO_CHAIN,
            base_frame=JEXO_BASE_FRAME,
        )

    @classmethod
    def from_params_file(cls, path: Path) -> CellGeometry:
        """The wall and path of a parameter file's ``blasting`` node (any namespace wildcard),
        the rest as in `anbot`; raises `ConfigError` naming the file and the key."""
        geometry = load_blasting(path)
        default = cls.anbot()
        return cls(geometry.wall(), default.size, geometry.path(), default.base)

    def path_points(self, k: int = 0) -> FloatArray:
        """Expected path ``k``'s vertices in 3-D (N x 3, wall frame)."""
        path = (self.path, *self.extra_paths)[k]
        return np.array([self.wall.to_world(p) for p in path.vertices])

    def all_path_points(self) -> list[FloatArray]:
        """Every expected path's vertices in 3-D."""
        return [self.path_points(k) for k in range(1 + len(self.extra_paths))]

    def wall_corners(self) -> list[FloatArray]:
        """The drawn wall's four corners in 3-D."""
        (c0, c1), (w, h) = self.corner, self.size
        return [self.wall.to_world((c0 + a, c1 + b)) for a, b in ((0, 0), (w, 0), (w, h), (0, h))]

    def wall_pose(self) -> tuple[FloatArray, FloatArray]:
        """Centre (3,) and orientation (x, y, z, w) of the drawn wall slab: its x along u,
        y along v, z along the normal; the slab lies just behind the plane."""
        (c0, c1), (w, h) = self.corner, self.size
        n = self.wall.normal
        u, v = self.wall.u, self.wall.v
        centre = self.wall.origin + u * (c0 + w / 2) + v * (c1 + h / 2) - n * _WALL_DEPTH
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
    """The whole scene at ``stamp_ns``: wall and paths (wall frame), the arm's skeleton through
    the link origins of ``geometry.chain`` (its base frame) and the blasting point with the
    nozzle's jet (the Jexo's laser beam) to it."""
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
                    points=[_p(x) for x in points],
                    color=_BLUE,
                )
                for points in geometry.all_path_points()
            ],
        ),
    ]
    if link_poses is not None:
        origins = [link_poses[n][:3, 3] for n in geometry.chain if n in link_poses]
        thick = 0.07 if geometry.chain == ARM_CHAIN else 0.04
        entities.append(
            SceneEntity(
                timestamp=ts,
                frame_id=geometry.base_frame,
                id="arm",
                lines=[
                    LinePrimitive(
                        type=LinePrimitiveLineType.LineStrip,
                        pose=_pose((0, 0, 0), _IDENTITY),
                        thickness=thick,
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

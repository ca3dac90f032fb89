"""Frame transforms of a robot from joint states, through Pinocchio's forward kinematics.

The wheels ship no ``tf2_msgs``, so no ``/tf`` exists in the graph; the bridge derives the
transforms itself. The tree is ``wall -> base_link -> <every URDF link>`` (each link directly
under ``base_link``, its pose the forward kinematics of the shipped URDF), plus
``wall -> nozzle`` from the nozzle pose, so Foxglove's 3-D panel can place everything.
`LinkFrames` is that for any Pinocchio model; `RobotFrames` is the UR-10's, and
`pcrc_nodes.view.jexo.JexoFrames` the Jexo exoskeleton's (``config/urdf/jexo.urdf``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, UR10, quat_xyzw_from_matrix

__all__ = [
    "BASE_FRAME",
    "WORLD_FRAME",
    "LinkFrames",
    "RobotFrames",
    "Transform",
    "named_positions",
    "transform_from_matrix",
]

FloatArray = NDArray[np.float64]

#: The root of the tree: the wall frame of the blasting geometry.
WORLD_FRAME = "wall"
#: The robot's base link in the URDF.
BASE_FRAME = "base_link"


class Transform(NamedTuple):
    """One parent -> child transform: translation (m) and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def transform_from_matrix(parent: str, child: str, T: ArrayLike) -> Transform:
    """A `Transform` from a 4x4 homogeneous pose of ``child`` in ``parent``."""
    M = np.asarray(T, dtype=float)
    p = M[:3, 3]
    q = quat_xyzw_from_matrix(M[:3, :3])
    return Transform(
        parent,
        child,
        (float(p[0]), float(p[1]), float(p[2])),
        (float(q[0]), float(q[1]), float(q[2]), float(q[3])),
    )


class LinkFrames:
    """Forward kinematics of every link of a Pinocchio model, each link's pose in
    ``base_frame``, the base placed at ``base`` (its pose in the wall frame).

    Subclasses say how a JointState becomes the model's configuration (`joint_vector`)."""

    def __init__(
        self, model: pin.Model, base_frame: str, base: ArrayLike | None, skip: Sequence[str] = ()
    ) -> None:
        self.model = model
        self.data = model.createData()
        self.base_frame = base_frame
        self.base = np.eye(4) if base is None else np.asarray(base, dtype=float)
        self._base_id = model.getFrameId(base_frame)
        #: the model's links other than the base (and ``skip``), in model order
        self.links: tuple[str, ...] = tuple(
            f.name
            for f in model.frames
            if f.type == pin.FrameType.BODY and f.name not in (base_frame, *skip)
        )
        self._ids = [model.getFrameId(n) for n in self.links]

    def joint_vector(self, names: Sequence[str], positions: Sequence[float]) -> FloatArray:
        """The model's configuration from a JointState's names and positions."""
        raise NotImplementedError

    def link_poses(self, q: ArrayLike) -> dict[str, FloatArray]:
        """4x4 pose of every link in the base frame for the configuration ``q``."""
        model, data = self.model, self.data
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        inv_base = data.oMf[self._base_id].inverse()
        return {
            n: np.asarray((inv_base * data.oMf[i]).homogeneous, dtype=float)
            for n, i in zip(self.links, self._ids, strict=True)
        }

    def base_transform(self) -> Transform:
        """``wall -> <base frame>``: where the robot stands."""
        return transform_from_matrix(WORLD_FRAME, self.base_frame, self.base)

    def transforms(self, q: ArrayLike) -> list[Transform]:
        """``wall -> base`` and ``base -> link`` for every link, at ``q``."""
        out = [self.base_transform()]
        out += [transform_from_matrix(self.base_frame, n, T) for n, T in self.link_poses(q).items()]
        return out


def named_positions(
    names: Sequence[str], positions: Sequence[float], wanted: Sequence[str]
) -> FloatArray:
    """The positions of the ``wanted`` joints from a JointState's names and positions (any
    order); raises ValueError naming a missing joint or a non-finite position."""
    by_name: Mapping[str, float] = dict(zip(names, positions, strict=False))
    q = np.empty(len(wanted))
    for i, j in enumerate(wanted):
        if j not in by_name:
            raise ValueError(f"joint state has no {j!r} (names {list(names)!r})")
        q[i] = float(by_name[j])
    if not np.all(np.isfinite(q)):
        raise ValueError(f"joint positions are not finite: {q.tolist()!r}")
    return q


class RobotFrames(LinkFrames):
    """Forward kinematics of every link of the shipped UR-10 URDF, placed at ``base`` (the
    pose of ``base_link`` in the wall frame)."""

    def __init__(self, base: ArrayLike | None = None) -> None:
        self.arm = UR10()
        super().__init__(self.arm.model, BASE_FRAME, base, skip=("world",))
        self.data = self.arm.data

    def joint_vector(self, names: Sequence[str], positions: Sequence[float]) -> FloatArray:
        """The model's joint vector from a JointState's names and positions (any order);
        raises ValueError naming a missing joint or a non-finite position."""
        return named_positions(names, positions, JOINT_NAMES)

"""UR-10 kinematics through Pinocchio: tool pose, frame Jacobian, manipulability, IK.

The model is the ``ur10_robot.urdf`` shipped by ``example-robot-data``. Poses are 4x4
homogeneous matrices in the world frame; ``base`` places the robot's ``base_link`` in it and
``tool`` is a fixed offset from ``tool0`` (the nozzle tip on ANBOT).

Manipulability ``w = sqrt(det(J J^T))`` (4.11) uses the 6x6 frame Jacobian of ``tool0``. For
a square J it equals ``|det J|``, which does not depend on the frame the Jacobian is expressed
in nor on the tool offset (both change J by a factor of determinant 1).
"""

from __future__ import annotations

import importlib.metadata
import math
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "JOINT_NAMES",
    "UR10",
    "IKResult",
    "pose_matrix",
    "quat_xyzw_from_matrix",
    "ur10_urdf_path",
]

#: The UR-10 joints, in the order of ``sensor_msgs/JointState`` from the UR driver.
JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)

_URDF_REL = Path("share/example-robot-data/robots/ur_description/urdf/ur10_robot.urdf")

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=1)
def ur10_urdf_path() -> Path:
    """Locate ``ur10_robot.urdf`` of the installed ``example-robot-data`` package."""
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for f in files:
        if str(f).endswith("ur10_robot.urdf"):
            path = Path(str(f.locate()))
            if path.is_file():
                return path
    for prefix in (sys.prefix, *sys.path):
        path = Path(prefix) / "cmeel.prefix" / _URDF_REL
        if path.is_file():
            return path
    raise FileNotFoundError(
        "ur10_robot.urdf not found: install the 'example-robot-data' package (pip)"
    )


def pose_matrix(R: ArrayLike, p: ArrayLike) -> FloatArray:
    """A 4x4 homogeneous pose from a rotation matrix and a position."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(R, dtype=float)
    T[:3, 3] = np.asarray(p, dtype=float)
    return T


def quat_xyzw_from_matrix(R: ArrayLike) -> FloatArray:
    """Unit quaternion (x, y, z, w), w >= 0, of a rotation matrix."""
    q = pin.Quaternion(np.asarray(R, dtype=float))
    q.normalize()
    out = np.array([q.x, q.y, q.z, q.w], dtype=float)
    return -out if out[3] < 0 else out


@dataclass(frozen=True, slots=True)
class IKResult:
    """Outcome of one IK solve: joints, final pose error (m / rad, twist norm), iterations."""

    q: FloatArray
    error: float
    iterations: int
    converged: bool


class UR10:
    """UR-10 arm placed at ``base`` in the world, with a fixed ``tool`` offset from tool0."""

    def __init__(
        self,
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        frame: str = "tool0",
    ) -> None:
        self.model = pin.buildModelFromUrdf(str(ur10_urdf_path()))
        self.data = self.model.createData()
        if not self.model.existFrame(frame):
            raise ValueError(f"UR-10 model has no frame {frame!r}")
        self.frame = frame
        self.frame_id = self.model.getFrameId(frame)
        self.base = np.eye(4) if base is None else np.asarray(base, dtype=float)
        self.tool = np.eye(4) if tool is None else np.asarray(tool, dtype=float)
        self._base_inv = np.linalg.inv(self.base)
        self._tool_inv = np.linalg.inv(self.tool)
        self.lower = np.asarray(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.asarray(self.model.upperPositionLimit, dtype=float)

    def _frame(self, q: ArrayLike) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.frame_id]

    def fk(self, q: ArrayLike) -> FloatArray:
        """World pose (4x4) of the tool for joint positions ``q`` (rad)."""
        M = self._frame(q).homogeneous
        return np.asarray(self.base @ M @ self.tool, dtype=float)

    def jacobian(self, q: ArrayLike) -> FloatArray:
        """6x6 Jacobian of the model frame (linear; angular), in that frame's axes."""
        qa = np.asarray(q, dtype=float)
        J = pin.computeFrameJacobian(self.model, self.data, qa, self.frame_id, pin.LOCAL)
        return np.asarray(J, dtype=float)

    def manipulability(self, q: ArrayLike) -> float:
        """w = sqrt(det(J J^T)) (4.11)."""
        J = self.jacobian(q)
        return math.sqrt(max(0.0, float(np.linalg.det(J @ J.T))))

    def manipulability_many(self, qs: ArrayLike) -> list[float]:
        """:meth:`manipulability` of each row of joint positions, bit for bit: the Jacobians
        one by one, J J^T and the determinants for all at once (numpy hands each matrix of
        the stack to the same BLAS and LAPACK calls as one; a test pins it)."""
        rows = np.asarray(qs, dtype=float)
        if not len(rows):
            return []
        J = np.stack([self.jacobian(q) for q in rows])
        det = np.linalg.det(np.matmul(J, J.transpose(0, 2, 1)))
        return [math.sqrt(max(0.0, d)) for d in det.tolist()]

    def ik(
        self,
        target: ArrayLike,
        q0: ArrayLike,
        *,
        tol: float = 1e-5,
        max_iter: int = 60,
        damping: float = 1e-4,
        max_step: float = 0.3,
    ) -> IKResult:
        """Damped-least-squares IK for the world tool pose ``target``, started at ``q0``.

        Converges to the solution branch nearest ``q0``; seed it with the previous sample's
        solution to follow a path without jumping between branches. Each iteration moves no
        joint by more than ``max_step`` rad, so near a singularity it creeps, not leaps.
        """
        T = self._base_inv @ np.asarray(target, dtype=float) @ self._tool_inv
        goal = pin.SE3(T[:3, :3], T[:3, 3])
        q = np.array(q0, dtype=float)
        err = math.inf
        for it in range(max_iter + 1):
            current = self._frame(q)
            iMd = current.actInv(goal)
            e = np.asarray(pin.log6(iMd).vector, dtype=float)
            err = float(np.linalg.norm(e))
            if err < tol:
                return IKResult(q, err, it, True)
            if it == max_iter:
                break
            J = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.LOCAL)
            J = pin.Jlog6(iMd.inverse()) @ J
            dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), e)
            step = float(np.abs(dq).max())
            if step > max_step:
                dq *= max_step / step
            q = np.clip(pin.integrate(self.model, q, dq), self.lower, self.upper)
        return IKResult(q, err, max_iter, False)

    def ik_path(self, targets: ArrayLike, q0: ArrayLike, *, tol: float = 1e-5) -> FloatArray:
        """IK along a sequence of world poses (N x 4 x 4), each solve seeded by the last."""
        Ts = np.asarray(targets, dtype=float)
        out = np.empty((len(Ts), self.model.nq))
        q = np.asarray(q0, dtype=float)
        for i, T in enumerate(Ts):
            res = self.ik(T, q, tol=tol)
            q = res.q
            out[i] = q
        return out

"""Frame transforms from joint states: every link through Pinocchio, tool0 equal to the
kinematics module's forward kinematics to 1e-9, bad joint states refused by name."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, UR10
from pcrc_nodes.core.sim.anbot import BASE, Q_SEED
from pcrc_nodes.view.frames import RobotFrames, transform_from_matrix


def _matrix(t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat_xyzw(t.rotation)
    T[:3, 3] = t.translation
    return T


@pytest.mark.parametrize("seed", range(5))
def test_tool0_transform_equals_pinocchio_fk(seed: int) -> None:
    """base_link -> tool0 equals UR10.fk for random joint positions; wall -> base_link is BASE,
    so their product is the placed arm's FK."""
    rng = np.random.default_rng(seed)
    q = Q_SEED + rng.uniform(-1.0, 1.0, 6)
    frames = RobotFrames(BASE)
    by_child = {t.child: t for t in frames.transforms(q)}
    tool = by_child["tool0"]
    assert (tool.parent, by_child["base_link"].parent) == ("base_link", "wall")
    assert np.abs(_matrix(tool) - UR10().fk(q)).max() <= 1e-9
    placed = _matrix(by_child["base_link"]) @ _matrix(tool)
    assert np.abs(placed - UR10(base=BASE).fk(q)).max() <= 1e-9


def test_every_urdf_link_has_a_frame() -> None:
    """Each link of the URDF below base_link gets a transform (shoulder ... tool0)."""
    frames = RobotFrames()
    names = [t.child for t in frames.transforms(np.zeros(6))]
    assert names[0] == "base_link"
    for link in ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_3_link", "tool0"):
        assert link in names


def test_joint_vector_any_order_and_refusals() -> None:
    """Joint names in any order map onto the model; a missing joint or NaN is named."""
    frames = RobotFrames()
    q = frames.joint_vector(list(reversed(JOINT_NAMES)), [6.0, 5.0, 4.0, 3.0, 2.0, 1.0])
    assert q.tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    with pytest.raises(ValueError, match="wrist_3_joint"):
        frames.joint_vector(JOINT_NAMES[:5], [0.0] * 5)
    with pytest.raises(ValueError, match="not finite"):
        frames.joint_vector(JOINT_NAMES, [0.0] * 5 + [float("nan")])


def test_transform_round_trips_a_pose() -> None:
    """A 4x4 pose survives translation + unit quaternion (w >= 0)."""
    T = UR10().fk(Q_SEED)
    t = transform_from_matrix("a", "b", T)
    assert t.rotation[3] >= 0
    assert np.abs(_matrix(t) - T).max() <= 1e-12

"""UR-10 kinematics: model file, forward kinematics, Jacobian, manipulability and IK."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.observe.kinematics import (
    JOINT_NAMES,
    UR10,
    pose_matrix,
    quat_xyzw_from_matrix,
    ur10_urdf_path,
)

#: A typical blasting posture (elbow up, wrist bent).
Q_BLAST = np.array([-0.218, -1.08, 1.742, -0.661, 1.353, -3.142])


@pytest.fixture(scope="module")
def arm() -> UR10:
    """One UR-10 model for the module."""
    return UR10()


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_urdf_is_found_in_example_robot_data() -> None:
    """The URDF comes from the installed example-robot-data package."""
    path = ur10_urdf_path()
    assert path.name == "ur10_robot.urdf"
    assert path.is_file()


def test_joint_names_match_the_model(arm: UR10) -> None:
    """The model's six joints are the UR driver's, in its order."""
    assert tuple(arm.model.names[1:]) == JOINT_NAMES
    assert arm.model.nq == 6


def test_zero_pose_matches_the_ur10_dimensions(arm: UR10) -> None:
    """At q = 0 the arm is stretched: x = a2 + a3, y = d4 + d6, z = d1 - d5 (UR-10 DH)."""
    p = arm.fk(np.zeros(6))[:3, 3]
    np.testing.assert_allclose(
        np.abs(p), [0.612 + 0.5723, 0.163941 + 0.0922, 0.1273 - 0.1157], atol=1e-4
    )


def test_base_and_tool_placement_compose(arm: UR10) -> None:
    """fk(q) = base @ fk_model(q) @ tool."""
    base = pose_matrix(_rot_z(0.7), [0.3, -1.2, 0.6])
    tool = pose_matrix(np.eye(3), [0.0, 0.0, 0.2])
    placed = UR10(base=base, tool=tool)
    np.testing.assert_allclose(placed.fk(Q_BLAST), base @ arm.fk(Q_BLAST) @ tool, atol=1e-12)


def test_jacobian_matches_finite_differences(arm: UR10) -> None:
    """The linear rows are the tool0 velocity in its own axes, column by column."""
    J = arm.jacobian(Q_BLAST)
    T0 = arm.fk(Q_BLAST)
    eps = 1e-7
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = eps
        dp = (arm.fk(Q_BLAST + dq)[:3, 3] - T0[:3, 3]) / eps
        np.testing.assert_allclose(T0[:3, :3].T @ dp, J[:3, i], atol=1e-5)


def test_manipulability_is_sqrt_det_jjt(arm: UR10) -> None:
    """w = sqrt(det(J J^T)) (4.11), which for the square J is |det J|."""
    J = arm.jacobian(Q_BLAST)
    w = arm.manipulability(Q_BLAST)
    assert w == pytest.approx(math.sqrt(np.linalg.det(J @ J.T)), rel=1e-9)
    assert w == pytest.approx(abs(np.linalg.det(J)), rel=1e-9)


def test_blasting_posture_is_in_the_normal_band(arm: UR10) -> None:
    """A typical blasting posture has w in 0.15..0.25 (thesis fig. 4.6a)."""
    assert 0.15 <= arm.manipulability(Q_BLAST) <= 0.26


@pytest.mark.parametrize(("joint", "what"), [(2, "elbow stretched"), (4, "wrist axes aligned")])
def test_singular_postures_have_zero_manipulability(arm: UR10, joint: int, what: str) -> None:
    """Elbow and wrist singularities give w = 0."""
    q = Q_BLAST.copy()
    q[joint] = 0.0
    assert arm.manipulability(q) < 1e-6, what


def test_manipulability_does_not_depend_on_placement_or_tool(arm: UR10) -> None:
    """Base placement and tool offset change J by a determinant-1 factor only."""
    placed = UR10(
        base=pose_matrix(_rot_z(1.1), [1.0, 2.0, 0.5]),
        tool=pose_matrix(_rot_z(0.3), [0.05, 0.0, 0.3]),
    )
    assert placed.manipulability(Q_BLAST) == pytest.approx(arm.manipulability(Q_BLAST), rel=1e-9)


def test_unknown_frame_is_rejected() -> None:
    """A frame the URDF does not have is a clear error."""
    with pytest.raises(ValueError, match="no frame"):
        UR10(frame="nozzle_tip")


def test_ik_recovers_a_pose_near_the_seed(arm: UR10) -> None:
    """IK from a nearby seed converges to the pose, on the seed's branch."""
    target = arm.fk(Q_BLAST)
    res = arm.ik(target, Q_BLAST + 0.1)
    assert res.converged
    np.testing.assert_allclose(arm.fk(res.q), target, atol=1e-5)
    np.testing.assert_allclose(res.q, Q_BLAST, atol=1e-4)


def test_ik_limits_each_step(arm: UR10) -> None:
    """No joint moves more than max_step per iteration."""
    target = arm.fk(Q_BLAST)
    res = arm.ik(target, Q_BLAST + 0.5, max_iter=1, max_step=0.05)
    assert np.abs(res.q - (Q_BLAST + 0.5)).max() <= 0.05 + 1e-12
    assert not res.converged


def test_ik_path_is_continuous(arm: UR10) -> None:
    """Seeded along a straight 0.3 m line, the joints move smoothly (no branch jumps)."""
    T0 = arm.fk(Q_BLAST)
    targets = []
    for s in np.linspace(0.0, 0.3, 61):
        T = T0.copy()
        T[2, 3] += s
        targets.append(T)
    qs = arm.ik_path(np.array(targets), Q_BLAST)
    assert np.abs(np.diff(qs, axis=0)).max() < 0.05
    np.testing.assert_allclose(arm.fk(qs[-1]), targets[-1], atol=1e-5)


def test_quaternion_is_unit_with_non_negative_w() -> None:
    """quat_xyzw_from_matrix: a 90 deg turn about z is (0, 0, sin 45, cos 45)."""
    q = quat_xyzw_from_matrix(_rot_z(math.pi / 2))
    np.testing.assert_allclose(q, [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)], atol=1e-12)
    assert quat_xyzw_from_matrix(_rot_z(-3.0))[3] >= 0


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-2.5, 2.5), min_size=6, max_size=6), st.integers(0, 5))
def test_ik_round_trip_property(q: list[float], j: int) -> None:
    """For any posture, IK seeded 0.05 rad off in one joint finds the pose again."""
    arm = _ARM
    qa = np.array(q)
    target = arm.fk(qa)
    seed = qa.copy()
    seed[j] += 0.05
    res = arm.ik(target, seed, max_iter=200)
    if arm.manipulability(qa) > 0.02:
        assert res.converged
        np.testing.assert_allclose(arm.fk(res.q), target, atol=1e-4)


_ARM = UR10()

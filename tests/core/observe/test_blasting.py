"""Blasting geometry: wall plane, blasting point and angle, path variation, expected path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pcrc_nodes.core.observe.blasting import (
    ExpectedPath,
    PathVariation,
    PoseFrames,
    WallPlane,
    blasting_angle_deg,
    blasting_point,
    matrix_from_quat_xyzw,
    nozzle_axis,
    pose_from_xyz_quat,
)
from pcrc_nodes.core.observe.extract import BlastingExtractor
from pcrc_nodes.core.observe.kinematics import quat_xyzw_from_matrix

WALL = WallPlane()


def _axis(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """A nozzle axis into the wall (+y) turned right by yaw and down by pitch."""
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    return np.array([math.sin(y) * math.cos(p), math.cos(y) * math.cos(p), -math.sin(p)])


def test_default_wall_is_the_xz_plane_facing_the_robot() -> None:
    """u = x, v = z, normal -y (out of the wall, at the robot)."""
    np.testing.assert_allclose(WALL.normal, [0.0, -1.0, 0.0])
    np.testing.assert_allclose(WALL.to_wall([0.3, 0.0, 1.2]), [0.3, 1.2])
    np.testing.assert_allclose(WALL.to_world([0.3, 1.2]), [0.3, 0.0, 1.2])
    assert WALL.distance([0.0, -0.4, 0.0]) == pytest.approx(0.4)


@pytest.mark.parametrize(
    ("u", "v", "match"),
    [([2.0, 0.0, 0.0], [0.0, 0.0, 1.0], "unit"), ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], "orthogonal")],
)
def test_bad_wall_axes_are_rejected(u: list[float], v: list[float], match: str) -> None:
    """Wall axes must be orthonormal."""
    with pytest.raises(ValueError, match=match):
        WallPlane(np.zeros(3), np.array(u), np.array(v))


def test_perpendicular_nozzle_hits_straight_ahead() -> None:
    """A nozzle 0.4 m in front of (0.5, 0.9) pointing into the wall blasts (0.5, 0.9) at 90 deg."""
    p = [0.5, -0.4, 0.9]
    np.testing.assert_allclose(blasting_point(p, _axis(0, 0), WALL), [0.5, 0.9])  # type: ignore[arg-type]
    assert blasting_angle_deg(_axis(0, 0), WALL) == pytest.approx(90.0)


@pytest.mark.parametrize(("yaw", "pitch"), [(30.0, 0.0), (0.0, 30.0), (-30.0, 0.0)])
def test_tilted_nozzle_angle_and_point(yaw: float, pitch: float) -> None:
    """Tilting 30 deg off the normal gives a 60 deg blasting angle and shifts the point."""
    d = _axis(yaw, pitch)
    assert blasting_angle_deg(d, WALL) == pytest.approx(60.0)
    b = blasting_point([0.5, -0.4, 0.9], d, WALL)
    assert b is not None
    shift = 0.4 * math.tan(math.radians(30.0))
    expected = [0.5 + math.copysign(shift, yaw) if yaw else 0.5, 0.9 - shift if pitch else 0.9]
    np.testing.assert_allclose(b, expected, atol=1e-12)


def test_parallel_or_backward_nozzle_has_no_point() -> None:
    """No blasting point when the axis is parallel to the wall or points away from it."""
    assert blasting_point([0.5, -0.4, 0.9], [1.0, 0.0, 0.0], WALL) is None
    assert blasting_point([0.5, -0.4, 0.9], [0.0, -1.0, 0.0], WALL) is None
    assert blasting_angle_deg([1.0, 0.0, 0.0], WALL) == pytest.approx(0.0)


def test_nozzle_axis_is_the_z_axis_of_the_orientation() -> None:
    """The quaternion's +z axis, through matrix_from_quat_xyzw (normalising first)."""
    np.testing.assert_allclose(nozzle_axis([0.0, 0.0, 0.0, 2.0]), [0.0, 0.0, 1.0])
    # 90 deg about x turns +z into -y
    s = math.sqrt(0.5)
    np.testing.assert_allclose(nozzle_axis([s, 0.0, 0.0, s]), [0.0, -1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match="zero norm"):
        matrix_from_quat_xyzw([0.0, 0.0, 0.0, 0.0])


@given(
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
        lambda q: sum(x * x for x in q) > 0.01
    )
)
def test_quaternion_round_trip(q: list[float]) -> None:
    """matrix -> quaternion -> matrix is the identity (Pinocchio's conversion the other way)."""
    R = matrix_from_quat_xyzw(q)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(matrix_from_quat_xyzw(quat_xyzw_from_matrix(R)), R, atol=1e-9)


def test_path_variation_of_a_straight_line_is_zero() -> None:
    """Moving straight on: p = 0 at every sample."""
    pv = PathVariation()
    assert [pv.update(0.1 * k, [0.05 * k, 1.0]) for k in range(10)] == [0.0] * 10


def test_path_variation_of_a_right_angle_turn_is_90() -> None:
    """A sharp corner gives p = 90 deg once."""
    pv = PathVariation()
    pts = [[0.0, 0.0], [0.05, 0.0], [0.10, 0.0], [0.10, 0.05], [0.10, 0.10]]
    out = [pv.update(0.1 * k, p) for k, p in enumerate(pts)]
    assert out[3] == pytest.approx(90.0)
    assert out[4] == pytest.approx(0.0)


def test_path_variation_of_a_reversal_is_zero() -> None:
    """(4.31) takes |v_t . v_t-1|: going back along the same line is no variation."""
    pv = PathVariation()
    out = [pv.update(0.1 * k, [x, 0.0]) for k, x in enumerate([0.0, 0.05, 0.10, 0.05, 0.0])]
    assert max(out) == pytest.approx(0.0, abs=1e-6)


def test_path_variation_ignores_jitter_but_not_a_stop_and_turn() -> None:
    """Sub-threshold jitter gives p = 0; moving off in a new direction after stopping gives 90."""
    pv = PathVariation(min_speed=0.02)
    pts = [[0.0, 0.0], [0.05, 0.0], [0.10, 0.0], [0.1005, 0.0004], [0.1002, -0.0003], [0.1, 0.05]]
    out = [pv.update(0.1 * k, p) for k, p in enumerate(pts)]
    assert out[3] == 0.0
    assert out[4] == 0.0
    assert out[5] == pytest.approx(90.0, abs=1.0)


def test_path_variation_resets_without_a_point() -> None:
    """A missing blasting point resets the history."""
    pv = PathVariation()
    pv.update(0.0, [0.0, 0.0])
    pv.update(0.1, [0.05, 0.0])
    assert pv.update(0.2, None) == 0.0
    pv.update(0.3, [0.1, 0.0])
    assert pv.update(0.4, [0.1, 0.05]) == 0.0  # no previous velocity after the reset


def test_rectangle_loop_sections_and_length() -> None:
    """The loop starts top-left and runs top (1), right (2), bottom (3), left (4)."""
    loop = ExpectedPath.rectangle_loop(0.2, 0.6, 0.8, 0.6)
    assert loop.length == pytest.approx(2.8)
    np.testing.assert_allclose(loop.at(0.0), [0.2, 1.2])
    assert [loop.section_at(s) for s in (0.4, 1.1, 1.8, 2.5)] == [1, 2, 3, 4]
    assert loop.section([0.6, 1.3]) == 1
    assert loop.section([1.1, 0.9]) == 2
    assert loop.section([0.6, 0.55]) == 3
    assert loop.section([0.1, 0.9]) == 4


def test_distance_to_the_expected_path() -> None:
    """Distance to the nearest segment, inside and outside the loop, and at a corner."""
    loop = ExpectedPath.rectangle_loop(0.2, 0.6, 0.8, 0.6)
    assert loop.distance([0.6, 1.25]) == pytest.approx(0.05)
    assert loop.distance([0.6, 1.17]) == pytest.approx(0.03)
    assert loop.distance([1.03, 1.24]) == pytest.approx(0.05)
    near = loop.nearest([0.6, 1.3])
    assert near.s == pytest.approx(0.4)
    np.testing.assert_allclose(near.point, [0.6, 1.2])


@pytest.mark.parametrize(
    ("vertices", "sections", "match"),
    [
        ([[0.0, 0.0]], None, "at least two"),
        ([[0.0, 0.0], [0.0, 0.0]], None, "zero-length"),
        ([[0.0, 0.0], [1.0, 0.0]], [1, 2], "section labels"),
    ],
)
def test_bad_expected_paths_are_rejected(
    vertices: list[list[float]], sections: list[int] | None, match: str
) -> None:
    """Too few vertices, zero-length segments and wrong label counts are errors."""
    with pytest.raises(ValueError, match=match):
        ExpectedPath(vertices, sections)


@given(
    st.floats(-1.0, 2.0),
    st.floats(-1.5, -0.1),
    st.floats(-1.0, 3.0),
    st.floats(-75.0, 75.0),
    st.floats(-75.0, 75.0),
)
def test_blasting_point_lies_on_the_axis(
    x: float, y: float, z: float, yaw: float, pitch: float
) -> None:
    """For any nozzle in front of the wall aiming at it, the point is on the wall and on the
    axis, and the angle is 90 deg minus the angle to the normal."""
    p = np.array([x, y, z])
    d = _axis(yaw, pitch)
    b = blasting_point(p, d, WALL)
    assert b is not None
    hit = WALL.to_world(b)
    assert WALL.distance(hit) == pytest.approx(0.0, abs=1e-9)
    along = hit - p
    np.testing.assert_allclose(np.cross(along, d), 0.0, atol=1e-9)
    off_normal = math.degrees(math.acos(min(1.0, abs(float(d @ WALL.normal)))))
    assert blasting_angle_deg(d, WALL) == pytest.approx(90.0 - off_normal, abs=1e-6)


@given(st.floats(0.0, 2.8), st.floats(-0.2, 0.2))
def test_path_error_of_an_offset_point_is_the_offset(s: float, offset: float) -> None:
    """A point displaced along the outward normal of a side, away from the corners, is
    exactly that far from the loop."""
    loop = ExpectedPath.rectangle_loop(0.2, 0.6, 0.8, 0.6)
    corners = (0.0, 0.8, 1.4, 2.2, 2.8)
    if min(abs(s - c) for c in corners) < abs(offset) + 0.01:
        return
    side = loop.section_at(s)
    normal = {1: (0.0, 1.0), 2: (1.0, 0.0), 3: (0.0, -1.0), 4: (-1.0, 0.0)}[side]
    point = loop.at(s) + offset * np.array(normal)
    assert loop.distance(point) == pytest.approx(abs(offset), abs=1e-9)
    assert loop.section(point) == side


def test_pose_frames_map_a_base_frame_tcp_pose_exactly() -> None:
    """A hand-computable case: base 1, 2, 3 m off the wall origin, turned 90 deg about z; a TCP
    pose at the base origin, unrotated; the nozzle 0.1 m along the TCP's x: the nozzle sits at
    (1, 2.1, 3) in the wall frame with its axes turned 90 deg about z."""
    s2 = math.sqrt(0.5)
    frames = PoseFrames(
        pose_from_xyz_quat([1.0, 2.0, 3.0, 0.0, 0.0, s2, s2]),
        pose_from_xyz_quat([0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    )
    p, R = frames.nozzle_in_wall([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(p, [1.0, 2.1, 3.0], atol=1e-15)
    np.testing.assert_allclose(R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)


def test_extractor_through_frames_equals_the_wall_frame_pose() -> None:
    """The ANBOT nozzle pose expressed as the UR driver publishes it (TCP = tool0_controller in
    the controller's base frame, nozzle 0.2 m beyond the TCP) gives the same blasting point,
    angle and path error as the wall-frame pose, to 1e-12."""
    from pcrc_nodes.core.sim.anbot import BASE, EXPECTED_LOOP, Q_SEED, arm

    T_wall_nozzle = arm().fk(Q_SEED)
    rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])  # the controller's base = base_link turned 180 deg
    T_wall_base = BASE @ rz_pi
    T_tcp_nozzle = np.eye(4)
    T_tcp_nozzle[:3, 3] = [0.0, 0.0, 0.2]
    T_base_tcp = np.linalg.inv(T_wall_base) @ T_wall_nozzle @ np.linalg.inv(T_tcp_nozzle)

    def seven(T: np.ndarray) -> list[float]:
        return [*T[:3, 3], *quat_xyzw_from_matrix(T[:3, :3])]

    frames = PoseFrames(pose_from_xyz_quat(seven(T_wall_base)), T_tcp_nozzle)
    direct = BlastingExtractor(WALL, EXPECTED_LOOP, 100_000_000)
    mapped = BlastingExtractor(WALL, EXPECTED_LOOP, 100_000_000, frames=frames)
    q_wall = quat_xyzw_from_matrix(T_wall_nozzle[:3, :3])
    b0, a0 = direct.point(T_wall_nozzle[:3, 3], q_wall)
    b1, a1 = mapped.point(T_base_tcp[:3, 3], quat_xyzw_from_matrix(T_base_tcp[:3, :3]))
    assert b0 is not None and b1 is not None
    np.testing.assert_allclose(b1, b0, atol=1e-12)
    assert a1 == pytest.approx(a0, abs=1e-10)
    out0 = {n: v for _, n, v in direct.feed(10, T_wall_nozzle[:3, 3], q_wall)}
    pose_b = (T_base_tcp[:3, 3], quat_xyzw_from_matrix(T_base_tcp[:3, :3]))
    out1 = {n: v for _, n, v in mapped.feed(10, *pose_b)}
    assert out1["path_error"] == pytest.approx(out0["path_error"], abs=1e-12)
    # without the frames the same driver pose is misread: the transform matters
    wrong, _ = direct.point(*pose_b)
    assert wrong is None or float(np.linalg.norm(np.asarray(wrong) - b0)) > 0.1


def test_identity_frames_pass_poses_unchanged() -> None:
    """Identity frames are dropped: the extractor reads poses as wall-frame nozzle poses."""
    assert PoseFrames().identity
    assert (
        BlastingExtractor(WALL, ExpectedPath([(0, 0), (1, 0)]), 1, frames=PoseFrames()).frames
        is None
    )


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0], "not unit"),
        ([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], "expected 7 finite numbers"),
        ([0.0, 0.0, float("nan"), 0.0, 0.0, 0.0, 1.0], "expected 7 finite numbers"),
    ],
)
def test_bad_frame_poses_are_rejected(values: list[float], match: str) -> None:
    """A frame pose needs seven finite numbers with a unit quaternion."""
    with pytest.raises(ValueError, match=match):
        pose_from_xyz_quat(values, "base_pose")


def test_pose_frames_refuse_a_non_rigid_transform() -> None:
    """A scaled matrix is not a frame."""
    with pytest.raises(ValueError, match="rigid transform"):
        PoseFrames(base=2.0 * np.eye(4))

"""The blasting extractor node's frame parameters: declared with descriptors, applied to the
UR driver's base-frame TCP pose, and a pose in another frame rejected and counted."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.context import Context
from rclpy.parameter import Parameter

from pcrc_msgs_py import drivers
from pcrc_nodes.core.observe.kinematics import quat_xyzw_from_matrix
from pcrc_nodes.core.sim.anbot import BASE, Q_SEED, arm
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.blasting_node import BlastingNode

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

#: the UR controller's base frame in the ANBOT wall frame: base_link turned 180 deg about z
T_WALL_BASE = BASE @ np.diag([-1.0, -1.0, 1.0, 1.0])


def _seven(T: np.ndarray) -> list[float]:
    return [float(x) for x in (*T[:3, 3], *quat_xyzw_from_matrix(T[:3, :3]))]


def test_frame_parameters_have_descriptors(context: Context) -> None:
    """base_pose, tool_offset and pose_frame are read-only and described."""
    node = BlastingNode(context=context)
    try:
        for name in ("base_pose", "tool_offset", "pose_frame"):
            d = node.describe_parameter(name)
            assert d.read_only and d.description
        assert list(node.get_parameter("base_pose").value) == [0.0] * 6 + [1.0]
    finally:
        node.destroy_node()


def test_base_frame_tcp_pose_gives_the_wall_frame_path_error(context: Context) -> None:
    """A tcp_pose_broadcaster-style pose (frame 'base') through the node's frames gives the
    path error of the nozzle's wall-frame pose; a pose in frame 'wall' is rejected."""
    T_wall_nozzle = arm().fk(Q_SEED)
    T_base_tcp = np.linalg.inv(T_WALL_BASE) @ T_wall_nozzle
    params = [
        Parameter("base_pose", value=_seven(T_WALL_BASE)),
        Parameter("pose_frame", value="base"),
    ]
    node = BlastingNode(context=context, parameter_overrides=params)
    plain = BlastingNode(context=context)
    got: dict[str, float] = {}
    want: dict[str, float] = {}
    node.out.publish = lambda s: got.update({n: v for _, n, v in s})  # type: ignore[method-assign]
    plain.out.publish = lambda s: want.update({n: v for _, n, v in s})  # type: ignore[method-assign]
    try:
        q_b = quat_xyzw_from_matrix(T_base_tcp[:3, :3])
        node._on_pose(drivers.pose_msg(10**9, "base", T_base_tcp[:3, 3], q_b))
        q_w = quat_xyzw_from_matrix(T_wall_nozzle[:3, :3])
        plain._on_pose(drivers.pose_msg(10**9, "wall", T_wall_nozzle[:3, 3], q_w))
        assert node.health.accepted["pose"] == 1
        assert got["path_error"] == pytest.approx(want["path_error"], abs=1e-12)
        assert got["blasting_angle"] == pytest.approx(want["blasting_angle"], abs=1e-9)
        node._on_pose(drivers.pose_msg(2 * 10**9, "wall", T_wall_nozzle[:3, 3], q_w))
        assert node.health.rejected["pose.wrong_frame"] == 1
    finally:
        node.destroy_node()
        plain.destroy_node()


def test_bad_base_pose_is_a_clear_error(context: Context) -> None:
    """A non-unit quaternion in base_pose stops the node with the parameter named."""
    params = [Parameter("base_pose", value=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0])]
    with pytest.raises(ConfigError, match="base_pose: quaternion"):
        BlastingNode(context=context, parameter_overrides=params)


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("path_vertices", [0.2, 1.2, 1.0, 1.2, 1.0], "path_vertices: expected u, v pairs"),
        ("path_sections", [1, 2], "path_sections: expected one label per path segment"),
        ("wall_u", [1.0, 1.0, 0.0], "wall"),
        ("base_pose", [0.0, 0.0, 0.0], "base_pose"),
    ],
)
def test_bad_geometry_parameters_are_refused_as_the_parameter_file_would_be(
    context: Context, name: str, value: list[float], match: str
) -> None:
    """The node validates its parameters with the same model as `load_blasting` (one located
    line per problem), so a node and a parameter file fail alike."""
    params = [Parameter(name, value=value)]
    with pytest.raises(ConfigError, match=match) as e:
        BlastingNode(context=context, parameter_overrides=params)
    assert str(e.value).startswith("blasting_extractor parameters: ")

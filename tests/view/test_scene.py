"""The ANBOT scene: geometry from the shipped parameter file equals the simulator's, a broken
file is refused by name, the SceneUpdate and the ROS markers carry the wall and the path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from foxglove.messages import SceneUpdate
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from pcrc_nodes.core.observe.kinematics import UR10
from pcrc_nodes.core.sim.anbot import Q_SEED
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.view.bridge import marker_array
from pcrc_nodes.view.frames import RobotFrames
from pcrc_nodes.view.scene import CellGeometry, scene_update

ROOT = Path(__file__).resolve().parents[2]


def _decode(update: SceneUpdate):
    schema = SceneUpdate.get_schema()
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
    return cls.FromString(update.encode())


def test_shipped_params_equal_the_simulated_cell() -> None:
    """config/params/anbot.yaml's wall and path are the simulator's (one geometry, two places)."""
    shipped = CellGeometry.from_params_file(ROOT / "config/params/anbot.yaml")
    sim = CellGeometry.anbot()
    assert np.array_equal(shipped.path.vertices, sim.path.vertices)
    assert np.array_equal(shipped.wall.normal, sim.wall.normal)
    assert np.array_equal(shipped.wall.origin, sim.wall.origin)


def test_broken_params_file_is_named(tmp_path: Path) -> None:
    """No blasting section, or a path without vertices: ConfigError naming file and key."""
    f = tmp_path / "p.yaml"
    f.write_text("/**/arbiter:\n  ros__parameters: {require_switch: true}\n")
    with pytest.raises(ConfigError, match=r"p\.yaml: no 'blasting"):
        CellGeometry.from_params_file(f)
    f.write_text("/**/blasting:\n  ros__parameters: {wall_u: [1.0, 0.0, 0.0]}\n")
    with pytest.raises(ConfigError, match="path_vertices"):
        CellGeometry.from_params_file(f)


def test_scene_has_wall_path_arm_and_blasting_point() -> None:
    """The SceneUpdate decodes with its own schema; the arm ends at tool0's FK, the path runs
    through the expected loop's corners on the wall plane."""
    g = CellGeometry.anbot()
    poses = RobotFrames(g.base).link_poses(Q_SEED)
    point = np.array([0.6, 0.0, 0.9])
    msg = _decode(scene_update(g, 5_000_000_123, poses, point, np.array([0.6, -0.4, 0.9])))
    by_id = {e.id: e for e in msg.entities}
    assert set(by_id) == {"wall", "expected_path", "arm", "blasting_point"}
    assert by_id["wall"].cubes[0].size.x == pytest.approx(g.size[0])
    path = [(p.x, p.z) for p in by_id["expected_path"].lines[0].points]
    assert path == [tuple(v) for v in g.path.vertices.tolist()]
    tip = by_id["arm"].lines[0].points[-1]
    assert np.allclose([tip.x, tip.y, tip.z], UR10().fk(Q_SEED)[:3, 3], atol=1e-12)
    assert by_id["arm"].frame_id == "base_link"
    assert (by_id["arm"].timestamp.seconds, by_id["arm"].timestamp.nanos) == (5, 123)
    sphere = by_id["blasting_point"].spheres[0].pose.position
    assert (sphere.x, sphere.y, sphere.z) == (0.6, 0.0, 0.9)


def test_markers_carry_wall_and_path() -> None:
    """The ROS MarkerArray: a cube of the wall's size and the path's line strip, frame wall."""
    g = CellGeometry.anbot()
    wall, path = marker_array(g).markers
    assert (wall.header.frame_id, wall.scale.x, wall.scale.y) == ("wall", 1.2, 1.8)
    assert [(p.x, p.z) for p in path.points] == [tuple(v) for v in g.path.vertices.tolist()]


def test_jexo_scene_and_markers_carry_both_loops_arm_and_laser_point() -> None:
    """The Jexo's SceneUpdate (same code as ANBOT's): the wall, both loops closed on the wall
    plane, the arm from the shoulder to the hand in jexo_aim, the laser point where the
    beam meets the wall; its MarkerArray holds the wall and both loops."""
    from pcrc_nodes.core.jexo.guidance import PATHS
    from pcrc_nodes.core.jexo.pointing import JOINT_NAMES, joint_positions
    from pcrc_nodes.view.derive import CellKind, Deriver

    deriver = Deriver(kind=CellKind.jexo())
    q = joint_positions(np.array([0.9, -0.2]), 0.5)
    js = type("JS", (), {"name": list(JOINT_NAMES), "position": list(q)})()
    assert deriver.frames(js) is not None
    msg = _decode(deriver.scene(1_000_000_000))
    by_id = {e.id: e for e in msg.entities}
    assert set(by_id) == {"wall", "expected_path", "arm", "blasting_point"}
    loops = [[(p.x, p.y, p.z) for p in line.points] for line in by_id["expected_path"].lines]
    for loop, path in zip(loops, PATHS, strict=True):
        assert loop == [(x, y, 0.0) for x, y in [*path.tolist(), path[0].tolist()]]
    assert by_id["arm"].frame_id == "jexo_aim"
    assert len(by_id["arm"].lines[0].points) == 3
    point = by_id["blasting_point"].spheres[0].pose.position
    assert np.allclose([point.x, point.y, point.z], [0.9, -0.2, 0.0], atol=1e-9)
    beam = by_id["blasting_point"].lines[0].points
    assert np.allclose([beam[0].x, beam[0].y, beam[0].z], [0.5, -0.36, 0.5], atol=1e-9)
    wall = by_id["wall"].cubes[0]
    g = CellGeometry.jexo()
    corners = np.array(g.wall_corners())
    assert corners[:, :2].min(axis=0) == pytest.approx(np.vstack(PATHS).min(axis=0) - 0.15)
    assert wall.pose.position.z == pytest.approx(-0.02)  # behind the plane, away from the operator
    wall_m, *paths = marker_array(g).markers
    assert wall_m.header.frame_id == "wall" and len(paths) == 2
    assert [(p.x, p.y) for p in paths[1].points][:4] == [tuple(v) for v in PATHS[1].tolist()]

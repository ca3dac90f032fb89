"""Driver profiles: the UR driver profile loads, applies to the ANBOT cells as parameters and
remappings on the right nodes, matches the simulated cell's geometry, and bad profiles fail
with the file and the key."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.observe.blasting import pose_from_xyz_quat
from pcrc_nodes.core.sim.anbot import BASE
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import load_cell, node_command
from pcrc_nodes.launch.driver import apply_driver, load_driver


def _commands(cell_name: str, profile: str) -> dict[str, list[str]]:
    cell, path = load_cell(cell_name)
    applied = apply_driver(cell, load_driver(profile)[0])
    return {n.name: node_command(applied, n, path.parent) for n in applied.nodes}


def _has(cmd: list[str], flag: str, value: str) -> bool:
    return any(a == flag and b == value for a, b in itertools.pairwise(cmd))


def test_ur_profile_on_the_closed_loop_cell() -> None:
    """The blasting extractor reads the TCP pose in 'base' through the frames, the mux drives
    forward_velocity_controller with 6 zero velocities as its stop, no node uses sim time."""
    cmds = _commands("anbot_closed_loop", "ur_robot_driver")
    blasting, mux = cmds["blasting"], cmds["mux"]
    assert _has(blasting, "-r", "nozzle/pose:=/tcp_pose_broadcaster/pose")
    assert _has(blasting, "-p", "pose_frame:=base")
    assert any(a.startswith("base_pose:=[0.8,-1.15,0.6,") for a in blasting)
    assert _has(mux, "-p", "output_topic:=/forward_velocity_controller/commands")
    assert _has(mux, "-p", "msg_type:=float64_multi_array")
    assert _has(mux, "-p", "sources:=[operator,planner]")  # the cell's own, kept
    for cmd in cmds.values():
        assert _has(cmd, "-p", "use_sim_time:=false")


def test_ur_profile_on_the_c1_cell_remaps_joint_states_and_wrench() -> None:
    """On the C1 cell the manipulability and force extractors read the driver's topics."""
    cmds = _commands("anbot_grit_blasting", "ur_robot_driver")
    manip = next(c for c in cmds.values() if c[0].endswith("pcrc-manipulability"))
    force = next(c for c in cmds.values() if c[0].endswith("pcrc-force"))
    assert _has(manip, "-r", "joint_states:=/joint_states")
    assert _has(force, "-r", "handlebar/wrench:=/force_torque_sensor_broadcaster/wrench")


def test_servo_profile_sends_twists_to_moveit_servo() -> None:
    """The MoveIt Servo variant: a TwistStamped mux on /servo_node/delta_twist_cmds."""
    mux = _commands("anbot_closed_loop", "ur_robot_driver_servo")["mux"]
    assert _has(mux, "-p", "msg_type:=twist_stamped")
    assert _has(mux, "-p", "output_topic:=/servo_node/delta_twist_cmds")


@pytest.mark.parametrize("profile", ["ur_robot_driver", "ur_robot_driver_servo"])
def test_profile_base_pose_is_the_simulated_cells_base(profile: str) -> None:
    """The shipped base_pose is the simulated ANBOT's base_link placement turned 180 deg about
    z (the UR controller's 'base' frame), to 1e-12."""
    prof, _ = load_driver(profile)
    base = pose_from_xyz_quat(prof.nodes["pcrc-blasting"].parameters["base_pose"])  # type: ignore[arg-type]
    np.testing.assert_allclose(base, BASE @ np.diag([-1.0, -1.0, 1.0, 1.0]), atol=1e-12)


def test_bad_profiles_name_the_file_and_the_key(tmp_path: Path) -> None:
    """An unknown executable, an unknown key and a missing profile are clear errors."""
    p = tmp_path / "bad.yaml"
    p.write_text("driver: x\nnodes:\n  pcrc-nosuch: {remappings: {a: b}}\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: nodes: .*pcrc-nosuch"):
        load_driver(str(p))
    p.write_text("driver: x\nnodes:\n  pcrc-mux: {remap: {a: b}}\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: nodes\.pcrc-mux\.remap"):
        load_driver(str(p))
    with pytest.raises(ConfigError, match="no such driver profile; shipped: ur_robot_driver"):
        load_driver("nosuch")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        # a 5000-digit integer: Python's int() limit was an uncaught ValueError (exit 70)
        ("nodes:\n  pcrc-mux:\n    parameters: {big: " + "9" * 5000 + "}\n", "cannot hold"),
        # empty and malformed names only failed once the node started (a half-started cell)
        ('nodes:\n  pcrc-mux:\n    remappings: {"": ""}\n', "'' is not a valid ROS 2 name"),
        ('nodes:\n  pcrc-mux:\n    remappings: {cmd_out: "bad name!"}\n', "'bad name!'"),
        ("nodes:\n  pcrc-mux:\n    remappings: {cmd_out: /a//b}\n", "'/a//b'"),
        ("nodes: " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    ],
)
def test_crafted_profiles_are_one_line_config_errors(tmp_path: Path, text: str, match: str) -> None:
    """Crafted driver profiles (probe of issue 22): a ConfigError naming the file, one line."""
    f = tmp_path / "crafted.yaml"
    f.write_text("driver: crafted\n" + text, encoding="utf-8")
    with pytest.raises(ConfigError, match=match) as e:
        load_driver(str(f))
    assert str(f) in str(e.value) and "\n" not in str(e.value).strip()

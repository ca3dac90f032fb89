"""Cell files: every shipped cell loads; broken cells fail before anything starts."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, load_cell, node_command

SHIPPED = sorted(p.stem for p in (ROOT / "config" / "cells").glob("*.yaml"))


def test_four_case_studies_have_cells() -> None:
    """A cell ships for each case study."""
    assert set(SHIPPED) >= {
        "anbot_role_change",
        "anbot_grit_blasting",
        "smart_hoist",
        "teleop_maze",
    }


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_cell_loads_and_builds_ros_args(name: str) -> None:
    """Every node gets its name, the namespace, the parameter files and use_sim_time."""
    cell, path = load_cell(name)
    for spec in cell.nodes:
        cmd = node_command(cell, spec, path.parent)
        assert Path(cmd[0]).exists()
        assert cmd[1] == "--ros-args"
        assert f"__node:={spec.name}" in cmd
        assert f"__ns:={cell.namespace}" in cmd
        assert "use_sim_time:=true" in cmd


def _write(tmp: Path, data: dict) -> Path:
    p = tmp / "cell.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


BASE = {
    "cell": "t",
    "namespace": "/t",
    "case_study": "config/anbot_role_change.yaml",
    "nodes": [{"name": "arbiter", "executable": "pcrc-arbiter"}],
}


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"nodes": []}, "at least one node"),
        ({"namespace": "no-slash"}, "namespace"),
        ({"case_study": "config/nope.yaml"}, "nope.yaml"),
        ({"nodes": [{"name": "a", "executable": "no-such-exe-pcrc"}]}, "no-such-exe-pcrc"),
        ({"nodes": [{"name": "a", "executable": "pcrc-arbiter"}] * 2}, "unique"),
        ({"parameter_files": ["config/anbot_role_change.yaml"]}, "not a ROS 2 parameter file"),
        ({"restart": {"policy": "sometimes"}}, "restart.policy"),
        ({"extra": 1}, "extra"),
        # the cell's name names its log folder: no path out of out/logs, no name too long
        ({"cell": "../../outside"}, "cell: expected a string matching"),
        ({"cell": "x" * 65}, "cell: expected a string matching"),
        ({"nodes": [{"name": "a" * 65, "executable": "pcrc-arbiter"}]}, "nodes[0].name: expected"),
        ({"namespace": "/" + "n" * 200}, "namespace: expected at most 200 characters, got 201"),
    ],
)
def test_broken_cell_is_rejected_naming_file_and_key(
    tmp_path: Path, change: dict, match: str
) -> None:
    """Each broken cell raises ConfigError naming the file and the problem."""
    p = _write(tmp_path, {**BASE, **change})
    with pytest.raises(ConfigError) as e:
        load_cell(str(p))
    assert str(p) in str(e.value) or "nope.yaml" in str(e.value)
    assert match in str(e.value)


def test_unknown_cell_name_lists_shipped_cells() -> None:
    """A typo names the cells that exist."""
    with pytest.raises(ConfigError, match="anbot_role_change"):
        load_cell("anbot_role_chnage")

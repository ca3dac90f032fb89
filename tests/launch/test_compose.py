"""Composed cells: the cell file's ``compose`` key is validated with the cell, the default
grouping keeps the arbiter alone, and each group is one ``pcrc-container`` command whose nodes
get exactly the ROS arguments their own processes would."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, load_cell, node_command
from pcrc_nodes.launch.compose import groups_of, units
from pcrc_nodes.nodes.container import parse_members

C1 = "anbot_grit_blasting"


def _write(tmp: Path, compose: object) -> Path:
    cell = yaml.safe_load((ROOT / "config" / "cells" / f"{C1}.yaml").read_text())
    cell["compose"] = compose
    cell["case_study"] = str(ROOT / cell["case_study"])
    cell["parameter_files"] = [str(ROOT / f) for f in cell["parameter_files"]]
    p = tmp / "cell.yaml"
    p.write_text(yaml.safe_dump(cell))
    return p


def test_default_grouping_keeps_the_arbiter_alone() -> None:
    """The shipped cells say compose: true: the arbiter alone, the nine other nodes together
    (as --compose gives on a cell without groups); --no-compose: a process per node."""
    cell, path = load_cell(C1)
    assert cell.compose is True
    assert units(cell, path.parent) == units(cell, path.parent, compose=True)
    us = units(cell, path.parent, compose=True)
    assert [(u.name, u.composed) for u in us] == [("container", True), ("arbiter", False)]
    assert us[0].nodes == tuple(n.name for n in cell.nodes if n.name != "arbiter")
    assert us[0].restart == cell.restart
    assert [u.nodes for u in units(cell, path.parent, compose=False)] == [
        (n.name,) for n in cell.nodes
    ]


def test_cell_groups_short_and_long_form(tmp_path: Path) -> None:
    """Groups as lists get names group1...; a group's own restart policy applies to it;
    nodes in no group keep a process of their own; --no-compose overrides the file."""
    groups = [
        ["tracker_w", "tracker_theta", "tracker_p", "tracker_F", "aggregator"],
        {
            "name": "extract",
            "nodes": ["blasting", "manipulability"],
            "restart": {"policy": "never"},
        },
    ]
    cell, path = load_cell(str(_write(tmp_path, groups)))
    us = units(cell, path.parent)
    assert [u.name for u in us] == ["switches", "extract", "force", "group1", "arbiter"]
    by = {u.name: u for u in us}
    assert by["extract"].restart.policy == "never"
    assert by["group1"].restart.policy == "on-failure"
    assert groups_of(cell, compose=False) == []


def test_group_command_passes_each_node_its_own_arguments() -> None:
    """The container's --node chunks are the nodes' own command lines minus the executable."""
    cell, path = load_cell(C1)
    group = units(cell, path.parent, compose=True)[0]
    assert Path(group.cmd[0]).name == "pcrc-container"
    name, members = parse_members(group.cmd[1:])
    assert name == "container"
    by_name = {n.name: n for n in cell.nodes}
    for m in members:
        own = node_command(cell, by_name[m.name], path.parent)
        assert Path(own[0]).name == m.executable
        assert list(m.ros_args) == own[1:]


@pytest.mark.parametrize(
    ("compose", "match"),
    [
        ([["tracker_w", "nobody"]], "'nobody' is not a node of this cell"),
        (
            [["tracker_w"], ["tracker_w", "aggregator"]],
            "'tracker_w' is in groups group1 and group2",
        ),
        ([{"name": "arbiter", "nodes": ["aggregator"]}], "group name 'arbiter' is also a node"),
        ([{"name": "g", "nodes": []}], r"compose\[0\]\.nodes: expected at least 1 item, got 0"),
        ("yes please", "compose: expected a valid boolean, got 'yes please' \\(str\\)"),
        # a group's name names its process's log file: a name past the file system's limit
        # would fail only at start
        ([{"name": "g" * 65, "nodes": ["aggregator"]}], r"compose\[0\]\.name: expected a string"),
        ([{"name": "g", "nodes": ["aggregator"], "restart": {"policy": "never", "x": 1}}], "x"),
        ([{"name": "g", "nodes": "aggregator"}], r"compose\[0\]\.nodes: expected a valid list"),
        ([5], r"compose\[0\]: expected a valid dictionary"),
    ],
)
def test_bad_groups_are_refused_before_start(tmp_path: Path, compose: object, match: str) -> None:
    """Unknown or twice-grouped nodes, clashing names and empty groups are config errors."""
    with pytest.raises(ConfigError, match=match):
        load_cell(str(_write(tmp_path, compose)))


def test_players_cannot_be_composed(tmp_path: Path) -> None:
    """A player shuts its context down when its stream ends: it is refused in a group."""
    cell = {
        "cell": "t",
        "case_study": str(ROOT / "config" / "anbot_role_change.yaml"),
        "nodes": [
            {"name": "arbiter", "executable": "pcrc-arbiter"},
            {"name": "player", "executable": "pcrc-signal-player", "case_study": False},
        ],
        "compose": [["arbiter", "player"]],
    }
    p = tmp_path / "cell.yaml"
    p.write_text(yaml.safe_dump(cell))
    with pytest.raises(ConfigError, match=r"player \(pcrc-signal-player\) cannot be composed"):
        load_cell(str(p))

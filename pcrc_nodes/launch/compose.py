"""Composed cells: which nodes share a process (a ``pcrc-container``), and its command line.

The default grouping (``compose: true`` in a cell file, or ``pcrc up CELL --compose``) puts
each arbiter in a process of its own and every other composable node of the cell in one
group: the arbiter is what the command mux trusts, so a crash elsewhere (a native extension,
a bug in an extractor) must not take it down, and a dead group only starves the arbiter of
fresh confidence, which it answers with ROBOT (fail safe). The rest share one Python, one DDS
participant and one executor, which is where the per-process CPU and memory went.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pcrc_nodes.launch.cell import (
    ARBITER,
    COMPOSABLE,
    Cell,
    ComposeGroup,
    RestartPolicy,
    find_executable,
    node_command,
)

__all__ = ["COMPOSABLE", "CONTAINER", "Unit", "default_groups", "group_command", "units"]

#: the executable that runs a composed group
CONTAINER = "pcrc-container"


@dataclass(frozen=True)
class Unit:
    """One supervised process: a node alone, or a composed group of nodes."""

    name: str
    nodes: tuple[str, ...]
    cmd: list[str]
    restart: RestartPolicy
    composed: bool


def default_groups(cell: Cell) -> list[ComposeGroup]:
    """Each arbiter alone, every other composable node in one group named ``container``."""
    rest = [n.name for n in cell.nodes if n.executable in COMPOSABLE and n.executable != ARBITER]
    return [ComposeGroup(name="container", nodes=rest)] if len(rest) > 1 else []


def groups_of(cell: Cell, compose: bool | None = None) -> list[ComposeGroup]:
    """The groups to run: ``compose`` False: none; True: the cell's groups, or the default
    grouping if the cell names none; None: as the cell file says."""
    if compose is False:
        return []
    if isinstance(cell.compose, list):
        return list(cell.compose)
    if compose or cell.compose:
        return default_groups(cell)
    return []


def group_command(cell: Cell, group: ComposeGroup, base: Path) -> list[str]:
    """The ``pcrc-container`` command line running ``group``: each node with exactly the ROS
    arguments its own process would get."""
    by_name = {n.name: n for n in cell.nodes}
    cmd = [find_executable(CONTAINER) or CONTAINER, "--group", group.name]
    for name in group.nodes:
        spec = by_name[name]
        cmd += ["--node", name, spec.executable, *node_command(cell, spec, base)[1:]]
    return cmd


def units(cell: Cell, base: Path, compose: bool | None = None) -> list[Unit]:
    """Every process of ``cell``, in node order: groups where their first node stands."""
    groups = groups_of(cell, compose)
    group_of = {n: g for g in groups for n in g.nodes}
    out: list[Unit] = []
    for spec in cell.nodes:
        g = group_of.get(spec.name)
        if g is None:
            out.append(
                Unit(spec.name, (spec.name,), node_command(cell, spec, base), cell.restart, False)
            )
        elif g.nodes[0] == spec.name:
            cmd = group_command(cell, g, base)
            out.append(Unit(g.name, tuple(g.nodes), cmd, g.restart or cell.restart, True))
    return out

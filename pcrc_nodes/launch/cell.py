"""Cell descriptions (``config/cells/*.yaml``): which nodes, with which parameters, in which
namespace. Validated on load; a bad cell never starts a half-working graph."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    field_validator,
    model_validator,
)

from pcrc_nodes.core.config.safe_yaml import load_yaml
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError

__all__ = [
    "ARBITER",
    "COMPOSABLE",
    "ROOT",
    "Cell",
    "ComposeGroup",
    "NodeSpec",
    "RestartPolicy",
    "find_executable",
    "load_cell",
    "node_command",
    "resolve",
]

#: The project root (where config/ lives); relative paths in cells resolve against the
#: current directory first, then here.
ROOT = Path(__file__).resolve().parents[2]

ParamValue = bool | int | float | str | list[float] | list[int] | list[str]

#: Executables whose node can run in a composed group (``pcrc-container``): executable ->
#: ``module:NodeClass``. The players (``pcrc-sim``, ``pcrc-signal-player``) are not: they shut
#: their context down when their stream ends, which would stop the whole group.
COMPOSABLE: dict[str, str] = {
    "pcrc-tracker": "pcrc_nodes.nodes.tracker_node:TrackerNode",
    "pcrc-aggregator": "pcrc_nodes.nodes.aggregator_node:AggregatorNode",
    "pcrc-arbiter": "pcrc_nodes.nodes.arbiter_node:ArbiterNode",
    "pcrc-manipulability": "pcrc_nodes.nodes.manipulability_node:ManipulabilityNode",
    "pcrc-force": "pcrc_nodes.nodes.force_node:ForceNode",
    "pcrc-blasting": "pcrc_nodes.nodes.blasting_node:BlastingNode",
    "pcrc-switches": "pcrc_nodes.nodes.switch_node:SwitchNode",
    "pcrc-hoist": "pcrc_nodes.nodes.hoist_node:HoistNode",
    "pcrc-grip-publisher": "pcrc_nodes.nodes.grip_publisher:GripPublisher",
    "pcrc-orientation": "pcrc_nodes.nodes.orientation_node:OrientationNode",
    "pcrc-grip-reaction": "pcrc_nodes.nodes.reaction_node:ReactionNode",
}
#: The executable that keeps its own process under the default grouping (``compose: true``)
ARBITER = "pcrc-arbiter"

_NAME = r"^[A-Za-z][A-Za-z0-9_]*$"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RestartPolicy(_Strict):
    """What to do when a node dies."""

    policy: Literal["never", "on-failure"] = "never"
    max_restarts: Annotated[int, Field(ge=0, le=100)] = 3


class ComposeGroup(_Strict):
    """Nodes that run in one process and one context (``pcrc-container``); restarted as a
    whole by ``restart`` (default: the cell's policy)."""

    name: Annotated[str, Field(pattern=_NAME)]
    nodes: Annotated[list[str], Field(min_length=1)]
    restart: RestartPolicy | None = None


class NodeSpec(_Strict):
    """One node process."""

    name: Annotated[str, Field(pattern=_NAME)]
    executable: str
    parameters: dict[str, ParamValue] = Field(default_factory=dict)
    parameter_files: list[str] = Field(default_factory=list)
    remappings: dict[str, str] = Field(default_factory=dict)
    case_study: bool = True  # pass the cell's case_study parameter

    @field_validator("executable")
    @classmethod
    def _exists(cls, v: str) -> str:
        if find_executable(v) is None:
            raise ValueError(f"executable {v!r} is neither beside this Python nor on PATH")
        return v


class Cell(_Strict):
    """A whole cell: namespace, case study, nodes."""

    cell: str
    description: str = ""
    namespace: Annotated[str, Field(pattern=r"^(/[A-Za-z][A-Za-z0-9_]*)*$")] = ""
    case_study: str
    use_sim_time: bool = True
    parameter_files: list[str] = Field(default_factory=list)
    restart: RestartPolicy = Field(default_factory=RestartPolicy)
    nodes: list[NodeSpec]
    #: false: every node its own process; true: the default grouping (each arbiter alone,
    #: every other composable node in one group); or the groups (``[[a, b], ...]`` or
    #: ``{name, nodes, restart}`` each); nodes in no group keep their own process
    compose: Annotated[
        Annotated[bool, Tag("on")] | Annotated[list[ComposeGroup], Tag("groups")],
        Discriminator(lambda v: "groups" if isinstance(v, list) else "on"),
    ] = False

    @field_validator("compose", mode="before")
    @classmethod
    def _short_groups(cls, v: object) -> object:
        if isinstance(v, list):
            return [
                {"name": f"group{i + 1}", "nodes": g} if isinstance(g, list) else g
                for i, g in enumerate(v)
            ]
        return v

    @model_validator(mode="after")
    def _groups_name_nodes(self) -> Cell:
        if not isinstance(self.compose, list):
            return self
        by_name = {n.name: n for n in self.nodes}
        seen: dict[str, str] = {}
        for g in self.compose:
            if g.name in by_name:
                raise ValueError(f"compose: group name {g.name!r} is also a node's name")
            for n in g.nodes:
                if n not in by_name:
                    raise ValueError(
                        f"compose: group {g.name}: {n!r} is not a node of this cell"
                        f" (nodes: {', '.join(by_name)})"
                    )
                if n in seen:
                    raise ValueError(f"compose: node {n!r} is in groups {seen[n]} and {g.name}")
                if by_name[n].executable not in COMPOSABLE:
                    raise ValueError(
                        f"compose: group {g.name}: {n} ({by_name[n].executable}) cannot be"
                        f" composed; composable: {', '.join(COMPOSABLE)}"
                    )
                seen[n] = g.name
        names = [g.name for g in self.compose]
        if len(set(names)) != len(names):
            raise ValueError(f"compose: group names must be unique: {names}")
        return self

    @field_validator("nodes")
    @classmethod
    def _unique(cls, v: list[NodeSpec]) -> list[NodeSpec]:
        names = [n.name for n in v]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"node names must be unique, repeated: {dupes}")
        if not v:
            raise ValueError("a cell needs at least one node")
        return v


def find_executable(name: str) -> str | None:
    """A console script beside the running interpreter (the venv), else on PATH."""
    here = Path(sys.executable).parent / name
    if here.is_file() and os.access(here, os.X_OK):
        return str(here)
    return shutil.which(name)


def resolve(path: str, base: Path | None = None) -> Path:
    """A config path: absolute, else relative to ``base``, the cwd, or the project root."""
    p = Path(path)
    if p.is_absolute():
        return p
    for root in (base, Path.cwd(), ROOT):
        if root is not None and (root / p).exists():
            return (root / p).resolve()
    return (ROOT / p).resolve()


def load_cell(name_or_path: str) -> tuple[Cell, Path]:
    """Load a cell by path or by name (``config/cells/<name>.yaml``); validates every file it
    names (case study, parameter files) before anything starts."""
    p = Path(name_or_path)
    if not p.suffix:
        p = ROOT / "config" / "cells" / f"{name_or_path}.yaml"
    if not p.exists() or p.is_dir():
        known = sorted(f.stem for f in (ROOT / "config" / "cells").glob("*.yaml"))
        what = "is a directory, not a cell file" if p.is_dir() else "no such cell"
        raise ConfigError(f"{name_or_path}: {what}; shipped cells: {', '.join(known)}")
    data = load_yaml(p, "cell file")
    try:
        cell = Cell.model_validate(data)
    except ValidationError as e:
        lines = [
            f"{p}: {'.'.join(str(x) for x in err['loc'])}: {err['msg'].removeprefix('Value error, ')}"
            for err in e.errors()
        ]
        raise ConfigError("\n".join(lines)) from None
    try:
        load_case_study(resolve(cell.case_study, p.parent))
    except ConfigError as e:
        raise ConfigError(f"{p}: case_study: {e}") from None
    for f in [*cell.parameter_files, *(f for n in cell.nodes for f in n.parameter_files)]:
        fp = resolve(f, p.parent)
        try:
            params = load_yaml(fp, "parameter file")
        except ConfigError as e:
            raise ConfigError(f"{p}: parameter file {f}: {e}") from None
        if not isinstance(params, dict) or not all(
            isinstance(v, dict) and "ros__parameters" in v for v in params.values()
        ):
            raise ConfigError(
                f"{p}: parameter_files: {fp} is not a ROS 2 parameter file"
                " (expected 'node_name: ros__parameters: ...')"
            )
    return cell, p


def node_command(cell: Cell, spec: NodeSpec, base: Path) -> list[str]:
    """The command line that starts ``spec`` as its own process."""
    exe = find_executable(spec.executable) or spec.executable
    cmd = [exe, "--ros-args", "-r", f"__node:={spec.name}"]
    if cell.namespace:
        cmd += ["-r", f"__ns:={cell.namespace}"]
    for f in [*cell.parameter_files, *spec.parameter_files]:
        cmd += ["--params-file", str(resolve(f, base))]
    if spec.case_study:
        cmd += ["-p", f"case_study:={resolve(cell.case_study, base)}"]
    cmd += ["-p", f"use_sim_time:={'true' if cell.use_sim_time else 'false'}"]
    for k, v in spec.parameters.items():
        cmd += ["-p", f"{k}:={_param(v)}"]
    for src, dst in spec.remappings.items():
        cmd += ["-r", f"{src}:={dst}"]
    return cmd


def _param(v: ParamValue) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ",".join(_param(x) for x in v) + "]"
    return str(v)

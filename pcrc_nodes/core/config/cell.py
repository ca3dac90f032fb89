"""Cell files (``config/cells/*.yaml``), driver profiles (``config/drivers/*.yaml``) and
ROS 2 parameter files: the strict models and their cross-field rules.

Two rules depend on the installation, not on the file: that an executable exists, and which
executables can run composed. The launcher passes them as validation context
(``{"find_executable": callable, "composable": collection}``, see `pcrc_nodes.launch.cell`);
without it (schema export, tests of the file format) those two checks are skipped.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Collection, Mapping
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    RootModel,
    ValidationInfo,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from pcrc_nodes.core.config.base import StrictModel, tag

__all__ = [
    "Cell",
    "ComposeGroup",
    "DriverNode",
    "DriverProfile",
    "NodeParameters",
    "NodeSpec",
    "ParamValue",
    "ParameterFile",
    "RestartPolicy",
]

#: a node or group name: a ROS 2 name token, at most 64 characters (it names a process's log
#: file too, and a name past the file system's limit would fail only at start)
_NAME = r"^[A-Za-z][A-Za-z0-9_]{0,63}$"
#: a cell's name: it names the log folder (``out/logs/<cell>-<time>``), so no ``/`` and no
#: leading dot (a crafted name cannot put logs outside that folder), at most 64 characters
_CELL = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
#: a topic name a remapping may name: ROS 2 name tokens (letters, digits, ``_``) separated by
#: ``/``, optionally absolute (``/``) or private (``~/``), or ``__node`` / ``__ns``
_TOPIC = re.compile(r"^(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def _remap_names(v: dict[str, str]) -> dict[str, str]:
    """Both sides of every remapping a valid ROS 2 name (an empty or malformed one would only
    fail once the node starts, leaving a half-started cell)."""
    for k, to in v.items():
        if k in ("__node", "__ns"):
            continue  # rcl checks a node name or namespace itself, before the middleware
        for side in (k, to):
            if not _TOPIC.fullmatch(side):
                raise ValueError(f"remapping {k!r} -> {to!r}: {side!r} is not a valid ROS 2 name")
    return v


_SCALAR_SCHEMA: list[dict[str, Any]] = [
    {"type": "boolean"},
    {"type": "integer"},
    {"type": "number"},
    {"type": "string"},
]
_PARAM_SCHEMA: dict[str, Any] = {
    "anyOf": [*_SCALAR_SCHEMA, {"type": "array", "items": {"anyOf": _SCALAR_SCHEMA}}]
}


def _kind(v: object) -> str | None:
    """'bool', 'number' or 'str' for a ROS parameter scalar, None for anything else."""
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int) or (isinstance(v, float) and not math.isnan(v)):
        return "number"
    return "str" if isinstance(v, str) else None


def _param_value(v: object) -> object:
    """A ROS 2 parameter value: a bool, number or string, or a list of one of those."""
    if _kind(v) is not None:
        return v
    if isinstance(v, list):
        kinds = {_kind(x) for x in v}
        if None not in kinds and len(kinds) <= 1:
            return v
        raise ValueError(
            "expected a list of bools, of numbers or of strings (one kind, as ROS 2 arrays),"
            f" got a list of {', '.join(sorted({type(x).__name__ for x in v}))}"
        )
    raise ValueError(
        "expected a ROS 2 parameter value (bool, number, string or a list of one of those),"
        f" got {type(v).__name__}"
    )


def _param_tree(v: object) -> object:
    """A parameter value, or a mapping of names to values or mappings (ROS 2 parameter files
    may nest: ``qos: {depth: 5}`` is parameter ``qos.depth``)."""
    if isinstance(v, dict):
        for k, x in v.items():
            if not isinstance(k, str):
                raise ValueError(f"parameter names are strings, got {k!r}")
            _param_tree(x)
        return v
    return _param_value(v)


#: a ROS 2 parameter value as a cell or driver profile sets it (``-p name:=value``)
ParamValue = Annotated[
    bool | int | float | str | list[float] | list[int] | list[str] | list[bool],
    PlainValidator(_param_value),
    WithJsonSchema(_PARAM_SCHEMA),
]


def _context(info: ValidationInfo, key: str) -> Any:
    return info.context.get(key) if isinstance(info.context, dict) else None


class RestartPolicy(StrictModel):
    """What to do when a node dies."""

    policy: Literal["never", "on-failure"] = "never"
    max_restarts: Annotated[int, Field(ge=0, le=100)] = 3


class ComposeGroup(StrictModel):
    """Nodes that run in one process and one context (``pcrc-container``); restarted as a
    whole by ``restart`` (default: the cell's policy)."""

    name: Annotated[str, Field(pattern=_NAME)]
    nodes: Annotated[list[str], Field(min_length=1)]
    restart: RestartPolicy | None = None


class NodeSpec(StrictModel):
    """One node process."""

    name: Annotated[str, Field(pattern=_NAME)]
    executable: str
    parameters: dict[str, ParamValue] = Field(default_factory=dict)
    parameter_files: list[str] = Field(default_factory=list)
    remappings: dict[str, str] = Field(default_factory=dict)
    case_study: bool = True  # pass the cell's case_study parameter

    _remappings = field_validator("remappings")(_remap_names)

    @field_validator("executable")
    @classmethod
    def _exists(cls, v: str, info: ValidationInfo) -> str:
        find: Callable[[str], str | None] | None = _context(info, "find_executable")
        if find is not None and find(v) is None:
            raise ValueError(f"executable {v!r} is neither beside this Python nor on PATH")
        return v


class Cell(StrictModel):
    """A whole cell: namespace, case study, nodes."""

    cell: Annotated[str, Field(pattern=_CELL)]
    description: str = ""
    namespace: Annotated[str, Field(pattern=r"^(/[A-Za-z][A-Za-z0-9_]*)*$", max_length=200)] = ""
    case_study: str
    use_sim_time: bool = True
    parameter_files: list[str] = Field(default_factory=list)
    restart: RestartPolicy = Field(default_factory=RestartPolicy)
    nodes: list[NodeSpec]
    #: false: every node its own process; true: the default grouping (each arbiter alone,
    #: every other composable node in one group); or the groups (``[[a, b], ...]`` or
    #: ``{name, nodes, restart}`` each); nodes in no group keep their own process
    compose: Annotated[
        Annotated[bool, tag("bool")] | Annotated[list[ComposeGroup], tag("groups")],
        Discriminator(lambda v: "<groups>" if isinstance(v, list) else "<bool>"),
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

    @model_validator(mode="after")
    def _groups_name_nodes(self, info: ValidationInfo) -> Cell:
        if not isinstance(self.compose, list):
            return self
        composable: Collection[str] | None = _context(info, "composable")
        by_name = {n.name: n for n in self.nodes}
        seen: dict[str, str] = {}
        for i, g in enumerate(self.compose):
            if g.name in by_name:
                raise ValueError(f"compose[{i}].name: group name {g.name!r} is also a node's name")
            for j, n in enumerate(g.nodes):
                where = f"compose[{i}].nodes[{j}]"
                if n not in by_name:
                    close = difflib.get_close_matches(n, list(by_name), n=1)
                    hint = f"; did you mean {close[0]!r}?" if close else ""
                    raise ValueError(
                        f"{where}: {n!r} is not a node of this cell{hint}"
                        f" (nodes: {', '.join(by_name)})"
                    )
                if n in seen:
                    raise ValueError(f"{where}: node {n!r} is in groups {seen[n]} and {g.name}")
                if composable is not None and by_name[n].executable not in composable:
                    raise ValueError(
                        f"{where}: {n} ({by_name[n].executable}) cannot be composed;"
                        f" composable: {', '.join(composable)}"
                    )
                seen[n] = g.name
        names = [g.name for g in self.compose]
        if len(set(names)) != len(names):
            raise ValueError(f"compose: group names must be unique: {names}")
        return self


class DriverNode(StrictModel):
    """What a driver profile sets on the nodes of one executable."""

    parameters: dict[str, ParamValue] = Field(default_factory=dict)
    remappings: dict[str, str] = Field(default_factory=dict)

    _remappings = field_validator("remappings")(_remap_names)


class DriverProfile(StrictModel):
    """A driver profile: per pcrc executable, parameters and remappings."""

    driver: str
    description: str = ""
    use_sim_time: bool | None = None
    nodes: dict[str, DriverNode]

    @field_validator("nodes")
    @classmethod
    def _executables(cls, v: dict[str, DriverNode], info: ValidationInfo) -> dict[str, DriverNode]:
        find: Callable[[str], str | None] | None = _context(info, "find_executable")
        unknown = sorted(k for k in v if find is not None and find(k) is None)
        if unknown:
            raise ValueError(
                f"not pcrc executables (neither beside this Python nor on PATH): {unknown}"
            )
        if not v:
            raise ValueError("a driver profile needs at least one executable")
        return v


class NodeParameters(StrictModel):
    """One node's section of a ROS 2 parameter file."""

    ros__parameters: dict[
        str, Annotated[object, PlainValidator(_param_tree), WithJsonSchema({})]
    ] = Field(default_factory=dict)


class ParameterFile(RootModel[dict[str, NodeParameters]]):
    """A standard ROS 2 parameter file: ``node_name: ros__parameters: {name: value}``."""

    model_config = ConfigDict(strict=True, frozen=True)
    yaml11_bools: ClassVar[bool] = True  # as ROS 2 reads parameter files

    @model_validator(mode="before")
    @classmethod
    def _shape(cls, v: object) -> object:
        if not isinstance(v, dict) or not all(
            isinstance(x, dict) and "ros__parameters" in x for x in v.values()
        ):
            raise ValueError(
                "not a ROS 2 parameter file (expected 'node_name: ros__parameters: ...')"
            )
        return v

    def section(self, node: str) -> tuple[str, Mapping[str, object]] | None:
        """The key and parameters of the (last) section whose key ends in ``node``, with any
        namespace wildcard (``/**/blasting``, ``/anbot/blasting``, ``blasting``), or None."""
        found = None
        for key, value in self.root.items():
            if key.rsplit("/", 1)[-1] == node:
                found = (key, value.ros__parameters)
        return found

"""Cell descriptions (``config/cells/*.yaml``): which nodes, with which parameters, in which
namespace. Validated on load; a bad cell never starts a half-working graph."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from pcrc_nodes.core.config.base import load
from pcrc_nodes.core.config.cell import (
    Cell,
    ComposeGroup,
    NodeSpec,
    ParameterFile,
    ParamValue,
    RestartPolicy,
)
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.registry import COMPOSABLE
from pcrc_nodes.resources import share_dir

__all__ = [
    "ARBITER",
    "COMPOSABLE",
    "ROOT",
    "Cell",
    "ComposeGroup",
    "NodeSpec",
    "ParamValue",
    "RestartPolicy",
    "find_executable",
    "load_cell",
    "node_command",
    "resolve",
    "validation_context",
]

#: The folder holding the shipped config/ (`pcrc_nodes.resources.share_dir`: the checkout, a
#: wheel's or a colcon install's share/pcrc); relative paths in cells resolve against the
#: current directory first, then here.
ROOT = share_dir()

#: The executable that keeps its own process under the default grouping (``compose: true``)
ARBITER = "pcrc-arbiter"


def validation_context() -> dict[str, object]:
    """What the config models check against this installation: that executables exist and
    which ones can be composed (`pcrc_nodes.core.config.cell`)."""
    return {"find_executable": find_executable, "composable": COMPOSABLE}


def find_executable(name: str) -> str | None:
    """A console script beside the running interpreter (the venv), else where a colcon
    install puts it (``install/pcrc/lib/pcrc/``, beside its ``share/pcrc``), else on PATH."""
    for folder in (Path(sys.executable).parent, share_dir().parents[1] / "lib" / "pcrc"):
        here = folder / name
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
    cell = load(p, Cell, what="cell file", context=validation_context())
    try:
        load_case_study(resolve(cell.case_study, p.parent))
    except ConfigError as e:
        raise ConfigError(_within(p, "case_study", e)) from None
    for f in [*cell.parameter_files, *(f for n in cell.nodes for f in n.parameter_files)]:
        try:
            load(resolve(f, p.parent), ParameterFile, what="parameter file")
        except ConfigError as e:
            raise ConfigError(_within(p, "parameter_files", e)) from None
    return cell, p


def _within(cell_file: Path, key: str, error: ConfigError) -> str:
    """The lines of an error in a file the cell names, each prefixed with the cell and key."""
    return "\n".join(f"{cell_file}: {key}: {line}" for line in str(error).splitlines())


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

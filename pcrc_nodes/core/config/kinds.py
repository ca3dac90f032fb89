"""Every kind of configuration file pcrc reads, by name: its model, and how to tell it from a
path. Used by ``pcrc config schema KIND`` (JSON Schema for editor completion) and
``pcrc config check FILE``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel

from pcrc_nodes.core.config.casestudy import CaseStudy
from pcrc_nodes.core.config.cell import Cell, DriverProfile, ParameterFile
from pcrc_nodes.core.config.expect import AuthorityExpectations, Expectations
from pcrc_nodes.core.config.geometry import BlastingGeometry

__all__ = ["KINDS", "guess_kind", "json_schema"]

#: kind name -> (model, where such files live)
KINDS: dict[str, tuple[type[BaseModel], str]] = {
    "case-study": (CaseStudy, "config/*.yaml"),
    "cell": (Cell, "config/cells/*.yaml"),
    "driver": (DriverProfile, "config/drivers/*.yaml"),
    "params": (ParameterFile, "config/params/*.yaml, config/grip.yaml"),
    "blasting": (BlastingGeometry, "the blasting section of config/params/anbot.yaml"),
    "expectations": (Expectations, "bags/*.expect.yaml (role changes)"),
    "jexo-expectations": (AuthorityExpectations, "bags/jexo_*.expect.yaml (authority changes)"),
}


def guess_kind(path: Path, data: Any) -> str:
    """The kind of the file at ``path`` whose parsed YAML is ``data``."""
    parent = path.resolve().parent.name
    if path.name.endswith(".expect.yaml"):
        is_jexo = isinstance(data, dict) and "authority_changes" in data
        return "jexo-expectations" if is_jexo else "expectations"
    if parent == "cells" or (isinstance(data, dict) and "cell" in data and "nodes" in data):
        return "cell"
    if parent == "drivers" or (isinstance(data, dict) and "driver" in data):
        return "driver"
    if (
        isinstance(data, dict)
        and data
        and all(isinstance(v, dict) and "ros__parameters" in v for v in data.values())
    ):
        return "params"
    return "case-study"


def json_schema(kind: str) -> dict[str, Any]:
    """The JSON Schema of a kind (``additionalProperties: false`` where unknown keys are
    refused), titled with its file location."""
    model, where = KINDS[kind]
    schema = model.model_json_schema()
    schema.setdefault("description", f"pcrc {kind} file ({where})")
    return schema

"""Case-study configuration: the models live in the one config layer
(`pcrc_nodes.core.config.casestudy`); this module reads and validates case-study files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pcrc_nodes.core.config.base import load, validate
from pcrc_nodes.core.config.casestudy import (
    MAX_WINDOW,
    MIN_T_STEP,
    CaseStudy,
    ComponentSpec,
    ConfidenceSpec,
    RoleChangeSpec,
    SignalSpec,
    TermSpec,
)

__all__ = [
    "MAX_WINDOW",
    "MIN_T_STEP",
    "CaseStudy",
    "ComponentSpec",
    "ConfidenceSpec",
    "RoleChangeSpec",
    "SignalSpec",
    "TermSpec",
    "load_case_study",
    "parse_case_study",
]


def parse_case_study(data: Any, source: str = "<config>") -> CaseStudy:
    """Validate a mapping into a CaseStudy; raises ConfigError naming source, key and reason."""
    return validate(data, CaseStudy, source)


def load_case_study(path: str | Path) -> CaseStudy:
    """Read and validate a case-study YAML file: a path, or the name of a shipped one
    (``anbot_role_change`` for ``config/anbot_role_change.yaml``, `pcrc_nodes.resources`)."""
    p = Path(path)
    if not p.exists() and len(p.parts) == 1 and str(path):
        from pcrc_nodes.resources import config_dir

        shipped = config_dir() / (p.name if p.suffix else f"{p.name}.yaml")
        if shipped.is_file():
            p = shipped
    return load(p, CaseStudy, what="case study")

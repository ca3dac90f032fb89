"""Expectations shipped beside each bag: the decisions a replay must reproduce."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pcrc_nodes.core.config.base import validate
from pcrc_nodes.core.config.expect import AuthorityExpectations, Expectations
from pcrc_nodes.core.config.safe_yaml import load_yaml
from pcrc_nodes.core.model.pipeline import TickResult, summarise
from pcrc_nodes.errors import ConfigError

__all__ = [
    "CheckResult",
    "check",
    "expectations",
    "load_authority_expectations",
    "load_expectations",
    "write_expectations",
]


@dataclass(frozen=True)
class CheckResult:
    """The in-process replay of one shipped bag against its expectations."""

    key: str
    ticks: int
    duration: float
    seconds: float
    problems: list[str]


def expectations(results: Sequence[TickResult], **meta: Any) -> dict[str, Any]:
    """The decisions of a run: model role changes (Omega sign) with times, minimum
    confidence, per-component minima, tick span."""
    s = summarise(results)
    return {
        **meta,
        "ticks": len(results),
        "t_first": round(results[0].t, 6),
        "t_last": round(results[-1].t, 6),
        "initial_authority": s.initial_authority.value,
        "role_changes": [{"t": round(c.t, 6), "to": c.to.value} for c in s.changes],
        "min_confidence": round(s.min_confidence, 9),
        "min_phi": {k: round(v, 9) for k, v in s.min_phi.items()},
        "robot_time": round(s.robot_time, 6),
    }


def check(
    results: Sequence[TickResult],
    expected: dict[str, Any],
    *,
    tick: float = 0.1,
    slack_ticks: int = 1,
    value_tol: float = 1e-6,
) -> list[str]:
    """Differences between ``results`` and ``expected`` beyond the allowed slack (empty when
    they agree): role changes must match one to one within ``slack_ticks`` ticks, with no
    extra transitions."""
    got = expectations(results)
    problems: list[str] = []
    exp_changes, got_changes = expected["role_changes"], got["role_changes"]
    if len(exp_changes) != len(got_changes):
        problems.append(
            f"{len(got_changes)} role changes, expected {len(exp_changes)}:"
            f" got {got_changes}, expected {exp_changes}"
        )
    else:
        for e, g in zip(exp_changes, got_changes, strict=True):
            if e["to"] != g["to"] or abs(e["t"] - g["t"]) > slack_ticks * tick + 1e-6:
                problems.append(f"role change {g} differs from expected {e}")
    if got["initial_authority"] != expected["initial_authority"]:
        problems.append(f"initial authority {got['initial_authority']}")
    if slack_ticks == 0:
        if abs(got["min_confidence"] - expected["min_confidence"]) > value_tol:
            problems.append(
                f"min confidence {got['min_confidence']} != {expected['min_confidence']}"
            )
        for k, v in expected["min_phi"].items():
            if abs(got["min_phi"].get(k, float("nan")) - v) > value_tol:
                problems.append(f"min phi.{k} {got['min_phi'].get(k)} != {v}")
    return problems


def write_expectations(path: Path, data: dict[str, Any]) -> None:
    """Write an expectations file (YAML, with a header saying what it is)."""
    head = (
        "# Decisions a replay of the bag beside this file must reproduce (written by\n"
        "# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).\n"
    )
    path.write_text(head + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")


def load_expectations(path: Path) -> dict[str, Any]:
    """Read a role-change expectations file, validated (`Expectations`), as the plain mapping
    `check` compares with."""
    data = load_yaml(path, "expectations file", strict_bools=True)
    if not isinstance(data, dict) or "role_changes" not in data:
        raise ConfigError(f"{path}: not a pcrc expectations file (no 'role_changes')")
    return validate(data, Expectations, str(path)).model_dump()


def load_authority_expectations(path: Path) -> dict[str, Any]:
    """Read a Jexo authority expectations file, validated (`AuthorityExpectations`), as the
    plain mapping ``pcrc_nodes.bags.jexo.check`` compares with."""
    data = load_yaml(path, "expectations file", strict_bools=True)
    if not isinstance(data, dict) or "authority_changes" not in data:
        raise ConfigError(f"{path}: not a Jexo expectations file (no 'authority_changes')")
    return validate(data, AuthorityExpectations, str(path)).model_dump()

"""The search space of a fit: free parameters of a case study, named by their path.

A YAML file (documented in docs/guides/fit.md)::

    parameters:
      role_change.c_thresh: {low: 0.55, high: 0.9}
      components.a.penalties[0].zero_at: {low: 0.02, high: 0.08}
      components.a.rewards[0].tau: {low: 0.005, high: 0.05, log: true}

Any numeric field of the case-study schema may be named: a coefficient (``tau``, ``c``, ``s``,
``d``, ``g``, ``h``, ``width``), a penalty boundary (``zero_at``, ``max_at``), a window
(``horizon``), a weight (``confidence.weights.NAME``, ``confidence.c_min``) or a threshold
(``role_change.c_thresh``, ``w1max`` .. ``w3max``, ``alpha``, ``beta``, ``min_dwell``).
kA and kB are not in the schema: they stay derived from c_thresh (5.24). Setting a logistic
boundary drops that term's printed ``c`` and ``s`` (they would win over the boundaries), so
they are derived from the boundaries (SPEC 2); setting a bell ``width`` drops its ``h``.
``role_change.t_step`` and ``horizon`` of the role change may not be searched here:
``t_step`` changes the tick grid the cached signals are on.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from typing import Any

from pydantic import Field, model_validator

from pcrc_nodes.core.config.base import Finite, StrictModel, load, validate
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.errors import ConfigError

__all__ = ["Parameter", "SearchSpace", "apply", "check_space", "load_space", "parse_path"]

_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
#: paths a fit may not search, and why
_FIXED = {"role_change.t_step": "it sets the tick grid the cached signals are extracted on"}
#: setting the key drops these siblings (else the printed coefficients would win)
_DROPS = {"zero_at": ("c", "s"), "max_at": ("c", "s"), "width": ("h",)}


class Parameter(StrictModel):
    """One free parameter: its range and scale."""

    low: Finite
    high: Finite
    log: bool = False

    @model_validator(mode="after")
    def _range(self) -> Parameter:
        if not self.low < self.high:
            raise ValueError(f"low = {self.low:g} must be below high = {self.high:g}")
        if self.log and not self.low > 0:
            raise ValueError(f"a log scale needs low > 0, got {self.low:g}")
        return self


class SearchSpace(StrictModel):
    """The free parameters, by path."""

    parameters: Mapping[str, Parameter] = Field(min_length=1)


def parse_path(path: str) -> list[str | int]:
    """``components.a.penalties[0].zero_at`` -> ``['components', 'a', 'penalties', 0, 'zero_at']``."""
    out: list[str | int] = []
    for part in path.split("."):
        m = _PART.fullmatch(part)
        if m is None:
            raise ValueError(f"{path!r}: {part!r} is not a key or key[index]")
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def _resolve(data: Any, keys: list[str | int], path: str) -> tuple[Any, str | int]:
    """The container holding the last key of ``keys`` and that key (ValueError naming the
    first key that is not there)."""
    node = data
    for i, k in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(k, int):
            if not isinstance(node, list) or k >= len(node):
                raise ValueError(f"{path!r}: no element [{k}] there")
        elif not isinstance(node, dict) or (k not in node and not last):
            raise ValueError(f"{path!r}: no key {k!r} there")
        if last:
            return node, k
        node = node[k]
    raise ValueError(f"{path!r}: empty path")


def _numeric_field(case: CaseStudy, keys: list[str | int], path: str) -> None:
    """ValueError unless ``path`` names a numeric field of the schema."""
    from pcrc_nodes.core.config.casestudy import (
        ComponentSpec,
        ConfidenceSpec,
        RoleChangeSpec,
        TermSpec,
    )

    numeric: dict[type, set[str]] = {
        RoleChangeSpec: set(RoleChangeSpec.model_fields) - {"t_step"},
        TermSpec: {"tau", "horizon", "c", "s", "zero_at", "max_at", "d", "g", "h", "width"},
        ComponentSpec: {"initial"},
        ConfidenceSpec: {"c_min"},
    }
    data = case.model_dump(mode="json", exclude_none=True)
    container, last = _resolve(data, keys, path)
    if keys[:2] == ["confidence", "weights"] and len(keys) == 3:
        if last not in case.confidence.weights:
            raise ValueError(
                f"{path!r}: no weight {last!r} (weights: {sorted(case.confidence.weights)})"
            )
        return
    owner: type | None = None
    if keys[0] == "role_change" and len(keys) == 2:
        owner = RoleChangeSpec
    elif keys[0] == "confidence" and len(keys) == 2:
        owner = ConfidenceSpec
    elif keys[0] == "components" and len(keys) == 3:
        owner = ComponentSpec
    elif keys[0] == "components" and len(keys) == 5 and keys[2] in ("rewards", "penalties"):
        owner = TermSpec
    if owner is None or last not in numeric[owner]:
        raise ValueError(f"{path!r} is not a numeric parameter of the case-study schema")
    if last in ("alpha", "beta") and last not in container:
        raise ValueError(f"{path!r}: the case study derives it from {last}_at; search that instead")
    del container


def apply(case: CaseStudy, values: Mapping[str, float], source: str = "<candidate>") -> CaseStudy:
    """The case study with ``values`` set at their paths, validated by the schema
    (ConfigError naming the broken constraint)."""
    data = copy.deepcopy(case.model_dump(mode="json", exclude_none=True))
    for path, v in values.items():
        keys = parse_path(path)
        container, last = _resolve(data, keys, path)
        container[last] = float(v)
        for drop in _DROPS.get(str(last), ()):
            if isinstance(container, dict) and not any(
                f"{'.'.join(path.split('.')[:-1])}.{drop}" == p for p in values
            ):
                container.pop(drop, None)
    return validate(data, CaseStudy, source)


def check_space(space: SearchSpace, case: CaseStudy, source: str) -> None:
    """ConfigError, one line per problem: a path not in the schema, or a range whose ends
    break a schema constraint (candidates inside the range that break one are pruned)."""
    problems: list[str] = []
    for path, p in space.parameters.items():
        if path in _FIXED:
            problems.append(f"{source}: parameters.{path}: may not be searched: {_FIXED[path]}")
            continue
        try:
            keys = parse_path(path)
            _numeric_field(case, keys, path)
        except ValueError as e:
            problems.append(f"{source}: parameters: {e}")
            continue
        for end in (p.low, p.high):
            try:
                apply(case, {path: end})
            except ConfigError as e:
                why = str(e).splitlines()[0].split(": ", 1)[-1]
                problems.append(
                    f"{source}: parameters.{path}: {end:g} breaks a case-study constraint: {why}"
                )
                break
    if problems:
        raise ConfigError("\n".join(problems))


def load_space(path: str, case: CaseStudy) -> SearchSpace:
    """Read a search space and check it against the case study."""
    space = load(path, SearchSpace, what="search space")
    check_space(space, case, str(path))
    return space

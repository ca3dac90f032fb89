"""Random mutations of every shipped config file give a usable object or a ConfigError whose
every line names the file, never another exception (Hypothesis)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from pcrc_nodes.core.config.base import validate
from pcrc_nodes.core.config.casestudy import CaseStudy
from pcrc_nodes.core.config.cell import Cell, DriverProfile, ParameterFile
from pcrc_nodes.core.config.expect import AuthorityExpectations, Expectations
from pcrc_nodes.core.config.geometry import BlastingGeometry
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, validation_context


def _shipped(pattern: str, *, jexo: bool | None = None) -> list[tuple[str, Any]]:
    out = []
    for p in sorted(ROOT.glob(pattern)):
        if jexo is not None and p.name.startswith("jexo_") != jexo:
            continue
        out.append((str(p.relative_to(ROOT)), yaml.safe_load(p.read_text(encoding="utf-8"))))
    return out


_PARAMS = [f for f in _shipped("config/*.yaml") if Path(f[0]).name == "grip.yaml"]
_PARAMS += _shipped("config/params/*.yaml")
_BLASTING = [
    (name, data["/**/blasting"]["ros__parameters"])
    for name, data in _PARAMS
    if "/**/blasting" in data
]
#: kind -> (model, shipped files as (name, data))
KINDS: dict[str, tuple[type[BaseModel], list[tuple[str, Any]]]] = {
    "case-study": (CaseStudy, [f for f in _shipped("config/*.yaml") if f not in _PARAMS]),
    "cell": (Cell, _shipped("config/cells/*.yaml")),
    "driver": (DriverProfile, _shipped("config/drivers/*.yaml")),
    "params": (ParameterFile, _PARAMS),
    "blasting": (BlastingGeometry, _BLASTING),
    "expectations": (Expectations, _shipped("bags/*.expect.yaml", jexo=False)),
    "jexo-expectations": (AuthorityExpectations, _shipped("bags/*.expect.yaml", jexo=True)),
}

LEAVES = (
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats()
    | st.sampled_from([0, 1, -1, 0.5, 1e300, -1e-300, 2, 100])
    | st.text(max_size=6)
    | st.sampled_from(["bm", "a", "HUMAN", "logistic", "bell", "pcrc-arbiter", "tracker_a"])
)
VALUES = st.recursive(
    LEAVES,
    lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=6), c, max_size=3),
    max_leaves=6,
)


@st.composite
def mutated(draw: st.DrawFn, data: Any) -> Any:
    """``data`` with one to three random edits: a value replaced, a key or item deleted, a
    key added, each at a random depth."""
    data = copy.deepcopy(data)
    for _ in range(draw(st.integers(1, 3))):
        node = data
        while True:
            keys = list(node) if isinstance(node, dict) else list(range(len(node)))
            if not keys:
                break
            key = draw(st.sampled_from(keys))
            child = node[key]
            if isinstance(child, (dict, list)) and child and draw(st.integers(0, 3)) > 0:
                node = child
                continue
            op = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
            if op == "replace":
                node[key] = draw(VALUES)
            elif op == "delete":
                del node[key]
            elif isinstance(node, dict):
                node[draw(st.text(min_size=1, max_size=8))] = draw(VALUES)
            else:
                node.append(draw(VALUES))
            break
    return data


def _use(obj: BaseModel) -> None:
    """Build what pcrc builds from a valid object: that must not fail either."""
    if isinstance(obj, CaseStudy):
        for name in obj.components:
            obj.fluid_place(name)
        obj.confidence_model()
        obj.role_change.params()
    elif isinstance(obj, BlastingGeometry):
        obj.wall(), obj.path(), obj.frames()


@pytest.mark.parametrize("kind", sorted(KINDS))
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_shipped_file_is_valid_or_a_config_error(kind: str, data: st.DataObject) -> None:
    """Valid and usable, or ConfigError with every line naming the file; nothing else."""
    model, files = KINDS[kind]
    name, shipped = data.draw(st.sampled_from(files))
    doc = data.draw(mutated(shipped))
    try:
        obj = validate(doc, model, name, context=validation_context())
    except ConfigError as e:
        lines = str(e).splitlines()
        assert lines and all(line.startswith(f"{name}: ") for line in lines), lines
    else:
        _use(obj)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_has_shipped_files(kind: str) -> None:
    """The property above runs on real files of every kind."""
    model, files = KINDS[kind]
    assert files
    for name, doc in files:
        validate(doc, model, name, context=validation_context())


def test_case_study_files_are_not_parameter_files() -> None:
    """The case studies and the parameter files are told apart as the test assumes."""
    assert {Path(n).name for n, _ in KINDS["params"][1]} == {
        "grip.yaml",
        "anbot.yaml",
        "no_switch.yaml",
    }

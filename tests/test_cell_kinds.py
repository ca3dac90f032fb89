"""The cell-kind registry: every kind's parts resolve, and a bag, a cell and a scenario key are
recognised as the same kind by every route (topics, executables, scenario tables)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from pcrc_nodes import cell_kinds
from pcrc_nodes.bags.io.opener import list_topics
from pcrc_nodes.launch.cell import load_cell

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p.name[: -len(".expect.yaml")] for p in (ROOT / "bags").glob("*.expect.yaml"))
#: the fields of a kind that name a part
PARTS = [
    f.name
    for f in dataclasses.fields(cell_kinds.Kind)
    if f.type == "str" and f.name not in ("name", "title", "namespace")
]


@pytest.mark.parametrize("kind", cell_kinds.KINDS, ids=lambda k: k.name)
@pytest.mark.parametrize("part", PARTS)
def test_every_part_of_every_kind_resolves(kind: cell_kinds.Kind, part: str) -> None:
    """Each ``module:attribute`` of each kind imports and is callable."""
    assert callable(kind.part(part))


def test_a_part_that_is_not_callable_is_a_clear_error() -> None:
    broken = dataclasses.replace(cell_kinds.JEXO, view="pcrc_nodes.bags.jexo:SLACK_S")
    with pytest.raises(TypeError, match=r"kind jexo: view 'pcrc_nodes\.bags\.jexo:SLACK_S'"):
        broken.part("view")


def test_one_default_kind_and_distinct_names() -> None:
    assert [k for k in cell_kinds.KINDS if k.marker_topic is None] == [cell_kinds.default()]
    assert len({k.name for k in cell_kinds.KINDS}) == len(cell_kinds.KINDS)


def test_scenario_keys_are_the_shipped_bags_each_of_one_kind() -> None:
    """Every shipped bag is a scenario of exactly one kind, and every scenario has a bag."""
    keys = cell_kinds.scenario_keys()
    assert sorted(keys) == BAGS
    for key in keys:
        owners = [k.name for k in cell_kinds.KINDS if key in k.scenario_table()]
        assert len(owners) == 1, (key, owners)
    assert cell_kinds.for_scenario("no_such_bag") is None


@pytest.mark.parametrize("key", BAGS)
def test_a_bag_is_recognised_by_its_topics_as_its_scenarios_kind(key: str) -> None:
    """The topics of a shipped bag (any namespace, and its cell's namespace) give the kind its
    scenario key belongs to, and the kind of the cell it was recorded with."""
    topics = list_topics(ROOT / "bags" / key)
    kind = cell_kinds.for_scenario(key)
    assert kind is not None
    assert cell_kinds.for_topics(topics) is kind
    assert cell_kinds.for_topics(topics, kind.namespace) is kind
    cell = yaml.safe_load((ROOT / "bags" / f"{key}.expect.yaml").read_text())["cell"]
    assert cell_kinds.for_cell(n.executable for n in load_cell(cell)[0].nodes) is kind


def test_topics_under_another_namespace_are_not_the_marker() -> None:
    assert cell_kinds.for_topics({"/jexo/jexo/laser/pose"}, "/jexo") is cell_kinds.JEXO
    assert cell_kinds.for_topics({"/jexo/jexo/laser/pose"}, "/other") is cell_kinds.ROLE_CHANGE
    assert cell_kinds.for_topics(set()) is cell_kinds.ROLE_CHANGE


def test_a_cell_of_no_kind() -> None:
    assert cell_kinds.for_cell(["pcrc-blasting", "pcrc-manipulability"]) is None
    assert cell_kinds.for_cell(["pcrc-arbiter", "pcrc-jexo-assist"]) is cell_kinds.JEXO

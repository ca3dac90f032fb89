"""The generated reference pages equal what the code gives (pcrc_nodes/tools/docgen.py)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from rclpy.context import Context

from pcrc_nodes.tools import docgen
from tests.helpers.dds import ros_ctx, ros_domain_id  # noqa: F401

DOCS = docgen.ROOT / "docs"
_FIX = "the committed page is stale: run python -m pcrc_nodes.tools.docgen and commit it"


@pytest.mark.parametrize("page", sorted(docgen.PAGES))
def test_generated_page_is_committed(page: str) -> None:
    """Topics, CLI and config pages equal their generators' output."""
    assert (DOCS / page).read_text(encoding="utf-8") == docgen.PAGES[page](), _FIX


def test_schema_files_are_committed() -> None:
    """Every config kind's JSON Schema is committed as pcrc config schema prints it."""
    committed = {p.name for p in (DOCS / "reference" / "schemas").glob("*.json")}
    files = docgen.schema_files()
    assert committed == set(files), _FIX
    for name, text in files.items():
        assert (DOCS / "reference" / "schemas" / name).read_text(encoding="utf-8") == text, _FIX


def test_every_topic_has_a_row() -> None:
    """A topic added to the contract without regenerating the page fails here by name (each
    topic has a section of its own)."""
    from pcrc_msgs_py.contract import TOPICS

    page = (DOCS / "reference" / "topics.md").read_text(encoding="utf-8")
    missing = [name for name in TOPICS if f"## `{name}`" not in page]
    assert not missing, f"topics without a row: {missing}; {_FIX}"


def test_every_node_executable_is_documented() -> None:
    """Each node console script in pyproject.toml has a class in docgen.NODES."""
    scripts = tomllib.loads((docgen.ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    names = {
        n for n in scripts["project"]["scripts"] if n.startswith("pcrc-") and n != "pcrc-container"
    }
    assert names == set(docgen.NODES)


@pytest.mark.dds
@pytest.mark.slow
def test_parameters_page_is_committed(ros_ctx: Context, tmp_path: Path) -> None:  # noqa: F811
    """Each node built with a shipped cell's arguments declares exactly the parameters (name,
    type, default, range, description) the committed page lists."""
    text = docgen.parameters_page(docgen.node_parameters(ros_ctx, tmp_path))
    assert (DOCS / docgen.PARAMETERS_PAGE).read_text(encoding="utf-8") == text, _FIX

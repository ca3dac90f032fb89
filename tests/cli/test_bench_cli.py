"""`pcrc bench` finds the repository's benchmarks/ (not installed with the package), or says
clearly why it cannot."""

from __future__ import annotations

from pathlib import Path

import click
import pytest

import pcrc_nodes.resources as resources
from pcrc_nodes.cli.bench import benchmarks_root


def test_benchmarks_found_beside_the_sources(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """From any directory, the checkout pcrc runs from is where benchmarks/ is."""
    monkeypatch.chdir(tmp_path)
    root = benchmarks_root()
    assert root == resources.checkout() and (root / "benchmarks" / "runner.py").is_file()


def test_no_benchmarks_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An install without a checkout (and a cwd without one) gets one line saying what to do."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(resources, "checkout", lambda: None)  # a wheel install
    with pytest.raises(click.ClickException, match=r"no benchmarks/ found .* source checkout"):
        benchmarks_root()

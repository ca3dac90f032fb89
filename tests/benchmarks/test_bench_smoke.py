"""Smoke test of the benchmark runner: every benchmark in a tiny configuration gives its rows
with numeric values and the command that made them (no timing is asserted)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from benchmarks.runner import BENCHMARKS, run_all
from benchmarks.table import Level, Row

#: the rows each benchmark must give (name prefixes), whatever the machine measured
EXPECTED: dict[str, list[str]] = {
    "orientation": [
        "orientation svm",
        "orientation svm+pca",
        "orientation bayes",
        "orientation bayes+pca",
    ],
    "hops": [
        "hop bare rclpy",
        "hop raw-bytes relay",
        "hop tracker",
        "hop aggregator",
        "hop arbiter",
    ],
    "e2e": ["e2e signals->authority"],
    "mux": ["mux authority change", "hop mux"],
    "jexo": ["jexo: reaction onset in the data", "jexo: handover tick"],
    "replay": ["replay "],
    "load": [
        "live ANBOT C1 suite CPU+RSS (process per node)",
        "live ANBOT C1 suite CPU+RSS (composed)",
        "live ANBOT C1 suite composed / process per node",
        "tracker process CPU by input",
    ],
    "scale": [
        "tick cost 1 components",
        "tick cost 10 components",
        "tick cost 100 components",
        "tick cost 1000 components",
        "cells 1 x C4",
        "cells carried",
    ],
    "netns": ["e2e 1 host, UDPv4 only", "e2e 2 hosts"],
    "view": [
        "view bridge CPU, no client",
        "view bridge CPU, layout subscriptions",
        "view bridge CPU, every channel",
    ],
    "memory": ["evaluate memory"],
    "blend": ["hop mux blend vs switch"],
    "study": ["study switch ", "study blend ", "study lowest mean"],
    "fit": [
        "fit model-only trial, one core",
        "fit signal extraction",
        "fit local workers 1 -> 2",
        "fit Ray (local, 2 workers) vs local engine",
        "fit Optuna TPE + SQLite per trial",
    ],
}


def _check_rows(name: str, rows: list[Row]) -> None:
    for prefix in EXPECTED[name]:
        assert any(r.name.startswith(prefix) for r in rows), f"{name}: no row {prefix!r}"
    for r in rows:
        assert not r.note.startswith("error:"), f"{r.name}: {r.note}"
        assert r.values, f"{r.name}: no values"
        for k, v in r.values.items():
            assert isinstance(v, float), f"{r.name}.{k} = {v!r} is not a float"
            assert math.isfinite(v), f"{r.name}.{k} = {v}"
        assert r.unit and r.goal and r.command
        assert r.met is None or isinstance(r.met, bool)


def test_every_benchmark_is_listed() -> None:
    """The smoke test covers every benchmark the runner knows."""
    assert set(EXPECTED) == set(BENCHMARKS)


@pytest.mark.parametrize(
    "name",
    [
        "orientation",
        "replay",
        "memory",
        pytest.param("study", marks=pytest.mark.slow),
        pytest.param("fit", marks=pytest.mark.slow),
    ],
)
def test_core_benchmark_rows(name: str) -> None:
    """The benchmarks without DDS give every row with numeric values."""
    table = run_all([name], Level.SMOKE)
    _check_rows(name, table.rows)


#: the benchmarks over DDS and what each smoke run takes beside the other live tests (s, which
#: only orders the run: longest first, see tests/conftest.py)
DDS_SECONDS = {
    "load": 75,
    "view": 70,
    "jexo": 28,
    "scale": 20,
    "hops": 11,
    "netns": 10,
    "mux": 8,
    "e2e": 6,
    "blend": 2,
}
DDS_BENCHMARKS = list(DDS_SECONDS)
#: solo: `make test` runs this stage's row alone, not beside other live tests: its live session
#: must detect the injected reactions, and a stage started beside it took the CPU it needs (seen:
#: no onset detected, p50 nan). The others assert no timing: each is its own test (its own
#: process tree on a DDS domain it claims itself, with its own deadline from the runner), so
#: `make test` spreads them over its live workers beside the other live tests
SOLO = {"jexo"}


@pytest.mark.dds
@pytest.mark.parametrize(
    "name",
    [
        pytest.param(
            n,
            marks=[
                pytest.mark.slow(seconds=DDS_SECONDS[n]),
                pytest.mark.solo if n in SOLO else pytest.mark.xdist_group(n),
            ],
        )
        for n in DDS_BENCHMARKS
    ],
)
def test_dds_benchmark_rows(name: str) -> None:
    """The benchmarks over DDS (own domain, processes stopped) give every row with numbers."""
    _check_rows(name, run_all([name], Level.SMOKE).rows)


def test_table_json_and_markdown(tmp_path: Path) -> None:
    """The table writes JSON with every field of a row and renders as Markdown and rich."""
    from benchmarks.table import Table

    t = Table(command="python -m benchmarks --quick")
    t.add([Row("x", {"p50_ms": 0.1}, "ms", "< 1 ms", True, "python -m benchmarks --only x")])
    out = tmp_path / "b.json"
    t.write(out)
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["rows"][0] | {} == {
        "name": "x",
        "values": {"p50_ms": 0.1},
        "unit": "ms",
        "goal": "< 1 ms",
        "met": True,
        "command": "python -m benchmarks --only x",
        "note": "",
    }
    assert "| x | p50_ms 0.1 | ms | < 1 ms | yes |" in t.markdown()
    assert t.render().row_count == 1

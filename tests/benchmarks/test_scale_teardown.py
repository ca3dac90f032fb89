"""The scale stage's start-and-stop path, twice in one process: each round matches, measures
and tears down within its deadline, and leaves no process behind (it once hung for minutes
in Publisher.destroy after the 2-cell round)."""

from __future__ import annotations

import math

import psutil
import pytest

from benchmarks.scale import TEARDOWN_S, cells_at

# solo: `make test` runs this file alone, not beside other live tests:
# it starts 2 x 4 cells: most of the machine
pytestmark = [pytest.mark.dds, pytest.mark.slow, pytest.mark.solo]


@pytest.mark.timeout(240)
def test_scale_cells_start_and_stop_twice() -> None:
    """Two rounds of one C4 cell (process per node, then composed): ready, control values
    heard, teardown bounded, no orphans."""
    me = psutil.Process()
    for compose in (False, True):
        res = cells_at(1, 1.0, ready_timeout=90.0, compose=compose)
        assert res["processes"] == (3 if compose else 6)
        assert res["ready"], res["pending"]
        assert sum(len(v) for v in res["late_ms"].values()) > 0
        assert math.isfinite(res["teardown_s"]) and res["teardown_s"] < TEARDOWN_S
        assert me.children(recursive=True) == []

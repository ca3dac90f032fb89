"""The benchmark runner runs every stage in its own process with a deadline: a stage that
hangs is killed with what it started and reported as timed out, and the run goes on."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import psutil
import pytest

from benchmarks.runner import BENCHMARKS, DEADLINE_S, run_all, run_stage
from benchmarks.table import Level


def test_hanging_stage_is_killed_and_reported(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A stage still running at its deadline becomes a row 'timed out after N s'; its child
    process is gone too."""
    pidfile = tmp_path / "pid"
    monkeypatch.setenv("PCRC_TEST_PIDFILE", str(pidfile))
    t0 = time.monotonic()
    rows, notes = run_stage(
        "hang", Level.SMOKE, "cmd", 4.0, module="tests.benchmarks.hanging_stage"
    )
    took = time.monotonic() - t0
    assert [r.note for r in rows] == ["timed out after 4 s (killed)"]  # it wrote no logs
    assert rows[0].met is False and rows[0].values == {"deadline_s": 4.0}
    assert notes == {}
    assert took < 4.0 + 15.0  # the deadline, plus SIGTERM's grace and interpreter start-up
    pid = int(pidfile.read_text(encoding="utf-8"))
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_stage_rows_come_back_from_their_process() -> None:
    """A stage that finishes hands its rows and notes back through its result file."""
    table = run_all(["orientation"], Level.SMOKE, deadlines={"orientation": 120.0})
    assert [r.name for r in table.rows][:1] == ["orientation svm"]
    assert "orientation_seconds" in table.notes


def test_what_a_stage_leaves_running_is_ended_and_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A process a stage left behind (in its session, or in a session of its own) would take
    CPU from every later stage: the runner ends it and names it in the notes."""
    import psutil

    where = tmp_path / "pids"
    monkeypatch.setenv("PCRC_TEST_PIDFILE", str(where))
    rows, notes = run_stage(
        "leaving", Level.SMOKE, "cmd", 60.0, module="tests.benchmarks.leaving_stage"
    )
    assert [r.name for r in rows] == ["leaving"]
    assert notes["leaving_leftover_processes"] == ["sleep", "sleep"]
    for pid in map(int, where.read_text(encoding="utf-8").split()):
        assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_a_stage_logs_go_after_it_ran_and_stay_named_when_it_failed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The logs of what a stage started live in a folder of the runner's: removed once the
    stage has run (nothing piles up in /tmp), kept and named in the row when it errored."""
    where = tmp_path / "logs_path"
    monkeypatch.setenv("PCRC_TEST_PIDFILE", str(where))
    rows, _ = run_stage(
        "logging", Level.SMOKE, "cmd", 60.0, module="tests.benchmarks.logging_stage"
    )
    assert [r.name for r in rows] == ["logging"]
    logs = Path(where.read_text(encoding="utf-8"))
    assert not logs.exists() and not logs.parent.exists()  # the stage's folder is gone
    monkeypatch.setenv("PCRC_TEST_FAIL", "1")
    rows, _ = run_stage(
        "logging", Level.SMOKE, "cmd", 60.0, module="tests.benchmarks.logging_stage"
    )
    logs = Path(where.read_text(encoding="utf-8"))
    try:
        assert (logs / "node.log").read_text(encoding="utf-8") == "a node's log\n"
        assert [r.note for r in rows] == [
            f"error: RuntimeError('the stage failed'); the stage's logs: {logs.parent}"
        ]
    finally:
        shutil.rmtree(logs.parent)


def test_every_stage_has_a_deadline() -> None:
    """No stage runs without a deadline."""
    assert set(DEADLINE_S) == set(BENCHMARKS)
    assert all(0 < s <= q <= f for s, q, f in DEADLINE_S.values())

"""A benchmark stage that starts "processes" with logs and then finishes, or fails when
``$PCRC_TEST_FAIL`` is set: where the runner keeps a stage's logs (used by
test_runner_deadline.py)."""

from __future__ import annotations

import os
from pathlib import Path

from benchmarks.dds import logs_dir
from benchmarks.table import Level, Row


def run(level: Level, command: str) -> list[Row]:
    """Write a log file into a logs folder (its path to $PCRC_TEST_PIDFILE); one row."""
    logs = logs_dir("pcrc-bench-logging-")
    (logs / "node.log").write_text("a node's log\n", encoding="utf-8")
    Path(os.environ["PCRC_TEST_PIDFILE"]).write_text(str(logs), encoding="utf-8")
    if os.environ.get("PCRC_TEST_FAIL"):
        raise RuntimeError("the stage failed")
    return [
        Row(name="logging", values={"x": 1.0}, unit="", goal="report", met=None, command=command)
    ]

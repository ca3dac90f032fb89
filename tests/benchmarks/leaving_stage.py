"""A benchmark stage that leaves two processes running when it ends (one in its own session,
one in the stage's): what the runner ends before the next stage (used by
test_runner_deadline.py); their pids go to ``$PCRC_TEST_PIDFILE``."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from benchmarks.table import Level, Row


def run(level: Level, command: str) -> list[Row]:
    """Start ``sleep 300`` twice, one of them in a session of its own; one row."""
    a = subprocess.Popen(["sleep", "300"])
    b = subprocess.Popen(["sleep", "301"], start_new_session=True)
    Path(os.environ["PCRC_TEST_PIDFILE"]).write_text(f"{a.pid} {b.pid}", encoding="utf-8")
    return [
        Row(name="leaving", values={"x": 1.0}, unit="", goal="report", met=None, command=command)
    ]

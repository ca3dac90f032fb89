"""A benchmark stage that never finishes and leaves a child process running: what the
runner's deadline must end (used by test_runner_deadline.py)."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

from benchmarks.table import Level, Row


def run(level: Level, command: str) -> list[Row]:
    """Start a child that blocks (at most 600 s) (its pid goes to $PCRC_TEST_PIDFILE), then block forever."""
    import os

    child = subprocess.Popen(
        [sys.executable, "-c", "import signal; signal.alarm(600); signal.pause()"]
    )
    Path(os.environ["PCRC_TEST_PIDFILE"]).write_text(str(child.pid), encoding="utf-8")
    threading.Event().wait()
    raise AssertionError("unreachable")

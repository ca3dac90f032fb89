"""Child processes for tests: started with the test's DDS environment, their output collected
line by line, and always stopped (SIGINT, then SIGTERM, then SIGKILL) when the block ends."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from tests.helpers.dds import subprocess_env, wait_for

__all__ = ["PCRC", "Child", "child", "run_pcrc"]

#: argv prefix that runs the pcrc CLI with this interpreter (no reliance on PATH)
PCRC = [sys.executable, "-c", "import sys; from pcrc_nodes.cli.main import main; sys.exit(main())"]


class Child:
    """A running process whose stdout and stderr lines are gathered by reader threads."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self.proc = proc
        self.stdout: list[str] = []
        self.stderr: list[str] = []
        self._readers = [
            threading.Thread(target=self._read, args=(proc.stdout, self.stdout), daemon=True),
            threading.Thread(target=self._read, args=(proc.stderr, self.stderr), daemon=True),
        ]
        for t in self._readers:
            t.start()

    @staticmethod
    def _read(stream: object, into: list[str]) -> None:
        for line in stream:  # type: ignore[attr-defined]
            into.append(line)

    def wait_for_line(self, pattern: str, timeout: float, *, stream: str = "stderr") -> bool:
        """True once a line of ``stream`` matches ``pattern`` (regex), False after ``timeout``."""
        lines = self.stderr if stream == "stderr" else self.stdout
        rx = re.compile(pattern)
        return wait_for(lambda: any(rx.search(x) for x in list(lines)), timeout)

    def wait(self, timeout: float) -> int:
        """Wait for exit (bounded) and for the output to be read; return the exit status."""
        code = self.proc.wait(timeout=timeout)
        for t in self._readers:
            t.join(timeout=5.0)
        return code

    @property
    def out(self) -> str:
        """Everything read from stdout so far."""
        return "".join(self.stdout)

    @property
    def err(self) -> str:
        """Everything read from stderr so far."""
        return "".join(self.stderr)

    def stop(self, grace: float = 5.0) -> int:
        """SIGINT, then SIGTERM, then SIGKILL, each with a bounded wait; the exit status."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.proc.poll() is not None:
                break
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                continue
        return self.wait(grace)


@contextmanager
def child(
    argv: Sequence[str], env: dict[str, str] | None = None, cwd: str | None = None
) -> Iterator[Child]:
    """Start ``argv`` on the current DDS domain (or ``env``), in ``cwd``; stopped when the
    block ends."""
    proc = subprocess.Popen(
        list(argv),
        cwd=cwd,
        env=env if env is not None else subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
    )
    c = Child(proc)
    try:
        yield c
    finally:
        c.stop()


def run_pcrc(
    args: Sequence[str], *, timeout: float = 60.0, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """Run ``pcrc ARGS`` to completion (bounded by ``timeout``) on the current domain."""
    return subprocess.run(
        [*PCRC, *args],
        env=env if env is not None else subprocess_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
        stdin=subprocess.DEVNULL,
        check=False,
    )

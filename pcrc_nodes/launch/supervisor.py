"""Runs a cell's nodes as OS processes, each node alone or a composed group of nodes in one
(``pcrc-container``): start, watch, restart by policy (per process), stop."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from pcrc_nodes.errors import CONFIG_EXIT_CODE
from pcrc_nodes.launch.cell import Cell, RestartPolicy
from pcrc_nodes.launch.compose import units
from pcrc_nodes.launch.errors import NodeDiedError

__all__ = ["NodeDiedError", "Proc", "Supervisor"]


def _die_with_parent() -> None:
    """In the child: get SIGTERM when the supervisor dies, even by SIGKILL (Linux
    PR_SET_PDEATHSIG), so a killed launcher never leaves orphan nodes behind."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # not Linux: Ctrl-C and stop() still stop every child


@dataclass
class Proc:
    """One supervised process: a node, or a composed group (``nodes``)."""

    name: str
    cmd: list[str]
    log: Path
    restart: RestartPolicy = field(default_factory=RestartPolicy)
    nodes: tuple[str, ...] = ()
    popen: subprocess.Popen[bytes] | None = None
    restarts: int = 0
    started_at: float = 0.0
    history: list[int] = field(default_factory=list)


class Supervisor:
    """Starts the nodes of ``cell``, each in its own process or, composed, a group per process
    (``compose``: None as the cell file says, False process per node, True the cell's groups
    or the default grouping, see :mod:`pcrc_nodes.launch.compose`); logs each process to
    ``log_dir/<node or group>.log``."""

    def __init__(
        self,
        cell: Cell,
        base: Path,
        log_dir: Path,
        extra: list[tuple[str, list[str]]] | None = None,
        env: dict[str, str] | None = None,
        compose: bool | None = None,
    ) -> None:
        self.cell = cell
        self.log_dir = log_dir
        self.env = dict(os.environ if env is None else env)
        self.procs = [
            Proc(u.name, u.cmd, log_dir / f"{u.name}.log", u.restart, u.nodes)
            for u in units(cell, base, compose)
        ]
        self.procs += [
            Proc(name, cmd, log_dir / f"{name}.log", cell.restart, (name,))
            for name, cmd in extra or []
        ]
        self.events: list[str] = []

    def _spawn(self, p: Proc) -> None:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        fh = p.log.open("ab")
        p.popen = subprocess.Popen(
            p.cmd,
            stdout=fh,
            stderr=subprocess.STDOUT,
            env=self.env,
            start_new_session=True,
            preexec_fn=_die_with_parent,
        )
        fh.close()
        p.started_at = time.monotonic()

    def start(self) -> None:
        """Start every process."""
        for p in self.procs:
            self._spawn(p)

    def running(self) -> int:
        """How many processes are alive."""
        return sum(1 for p in self.procs if p.popen is not None and p.popen.poll() is None)

    def pid(self, name: str) -> int:
        """The current pid of node (or group) ``name``: a composed node's is its group's."""
        for p in self.procs:
            if (p.name == name or name in p.nodes) and p.popen is not None:
                return p.popen.pid
        raise KeyError(name)

    def wait_any(self, timeout: float) -> None:
        """Block until some process exits or ``timeout`` s pass (a bounded wait, no polling)."""
        live = [p.popen for p in self.procs if p.popen is not None and p.popen.poll() is None]
        if not live:
            return
        with contextlib.suppress(subprocess.TimeoutExpired):
            live[0].wait(timeout)

    def poll(self) -> list[str]:
        """Check every process; restart by policy (never after a configuration error, exit 2),
        else raise NodeDiedError. Returns new events."""
        new: list[str] = []
        for p in self.procs:
            if p.popen is None:
                continue
            code = p.popen.poll()
            if code is None:
                continue
            p.history.append(code)
            pol = p.restart
            # a configuration error (exit 2) would only fail again: never restarted
            restartable = code not in (0, CONFIG_EXIT_CODE)
            if pol.policy == "on-failure" and restartable and p.restarts < pol.max_restarts:
                p.restarts += 1
                kind = "group" if p.nodes and p.nodes != (p.name,) else "node"
                msg = f"{kind} {p.name} exited with {code}; restart {p.restarts}/{pol.max_restarts}"
                new.append(msg)
                self._spawn(p)
                continue
            p.popen = None
            raise NodeDiedError(p.name, code, p.log, p.nodes)
        self.events += new
        return new

    def stop(self, timeout: float = 5.0) -> dict[str, int | None]:
        """Stop every process like ros2 launch: SIGINT, then SIGTERM after ``timeout`` / 2
        (a child started with SIGINT ignored still stops), then SIGKILL after ``timeout``."""
        live = [p for p in self.procs if p.popen is not None and p.popen.poll() is None]
        start = time.monotonic()
        for sig, until in ((signal.SIGINT, timeout / 2), (signal.SIGTERM, timeout)):
            for p in live:
                assert p.popen is not None
                if p.popen.poll() is None:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(p.popen.pid, sig)
            for p in live:
                assert p.popen is not None
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.popen.wait(max(0.0, start + until - time.monotonic()))
        for p in live:
            assert p.popen is not None
            if p.popen.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.popen.pid, signal.SIGKILL)
                p.popen.wait()
        return {p.name: (p.popen.returncode if p.popen else None) for p in self.procs}

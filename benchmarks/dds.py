"""DDS isolation for the benchmarks: a claimed ROS_DOMAIN_ID, localhost discovery, a private
rclpy Context, bounded spins, and child processes that are always stopped."""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Container, Iterator, Sequence, Sized
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from pcrc_nodes.tools.domains import claim_domain, claimed_environment

__all__ = [
    "LOGS_ENV",
    "Procs",
    "claim_domain",
    "close_context",
    "context",
    "logs_dir",
    "open_context",
    "ros_env",
    "spin_until",
]

#: claim a domain and set it in os.environ for the block (shared with tests and demos)
ros_env = claimed_environment

#: the folder a stage's node logs go under (set by the runner for each stage process)
LOGS_ENV = "PCRC_BENCH_LOGS"


def logs_dir(prefix: str) -> Path:
    """A new folder for the logs of the processes a benchmark starts: under the runner's folder
    for this stage (``$PCRC_BENCH_LOGS``: removed after the stage unless it failed), else in
    the system's temporary folder (a benchmark module run on its own)."""
    return Path(tempfile.mkdtemp(prefix=prefix, dir=os.environ.get(LOGS_ENV) or None))


def open_context(domain: int) -> Any:
    """An initialised private rclpy Context on ``domain`` (no signal handlers)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    return ctx


def close_context(ctx: Any, nodes: Sequence[Any], executor: Any, timeout: float) -> float:
    """Tear down in the order that does not block: each node leaves its executor and is
    destroyed, then the executor, then the context; in a daemon thread with a deadline, so a
    teardown stuck in DDS is abandoned (the stage process exits anyway). Seconds taken, or
    ``inf`` when the deadline passed."""
    import threading

    import rclpy

    def teardown() -> None:
        for n in nodes:
            with suppress(Exception):
                executor.remove_node(n)
            n.destroy_node()
        executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=ctx)

    t0 = time.monotonic()
    th = threading.Thread(target=teardown, name="bench-teardown", daemon=True)
    th.start()
    th.join(timeout)
    return float("inf") if th.is_alive() else time.monotonic() - t0


@contextmanager
def context(domain: int) -> Iterator[Any]:
    """:func:`open_context` for a block; shut down on leaving it."""
    import rclpy

    ctx = open_context(domain)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def spin_until(executor: Any, done: Callable[[], bool], timeout: float) -> bool:
    """Spin ``executor`` until ``done()`` or ``timeout`` s; True if done."""
    deadline = time.monotonic() + timeout
    while not done():
        left = deadline - time.monotonic()
        if left <= 0:
            return done()
        executor.spin_once(timeout_sec=min(0.01, left))
    return True


def grown(box: Sized, n: int) -> Callable[[], bool]:
    """A :func:`spin_until` condition: ``box`` holds more than ``n`` items."""
    return lambda: len(box) > n


def holds(box: Container[object], item: object) -> Callable[[], bool]:
    """A :func:`spin_until` condition: ``item`` is in ``box``."""
    return lambda: item in box


class Procs:
    """Child processes started by one benchmark, each in its own process group; ``stop``
    ends exactly these (SIGINT, then SIGKILL after a grace period)."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: list[tuple[str, subprocess.Popen[bytes]]] = []

    def start(self, name: str, cmd: Sequence[str], env: dict[str, str] | None = None) -> int:
        """Start ``cmd``; its output goes to ``<log_dir>/<name>.log``. Returns the pid."""
        log = (self.log_dir / f"{name}.log").open("wb")
        p = subprocess.Popen(
            list(cmd),
            stdout=log,
            stderr=subprocess.STDOUT,
            env=dict(os.environ if env is None else env) | {"PYTHONUNBUFFERED": "1"},
            start_new_session=True,
        )
        log.close()
        self.procs.append((name, p))
        return p.pid

    def dead(self) -> list[str]:
        """Names of the processes that have exited."""
        return [n for n, p in self.procs if p.poll() is not None]

    def stop(self, grace: float = 5.0) -> None:
        """Stop every process this object started."""
        for _, p in self.procs:
            if p.poll() is None:
                with suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGINT)
        deadline = time.monotonic() + grace
        for _, p in self.procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                with suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=5.0)
        self.procs.clear()

    def __enter__(self) -> Procs:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

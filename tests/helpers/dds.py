"""DDS isolation for tests: a ROS_DOMAIN_ID of the test's own, localhost discovery, a private
initialised `rclpy.Context`, and bounded waits.

Domains are claimed with `pcrc_nodes.tools.domains.claim_domain` (an exclusive ``flock`` on a
file per domain id, 1..100), so parallel pytest runs, xdist workers and benchmarks never share
a domain; the claim is released when the context manager exits or the process dies.

Use::

    from tests.helpers.dds import ros_context, wait_for

    def test_x(ros_ctx):  # fixture (import it into your conftest: ``from tests.helpers.dds
        ...               # import ros_ctx, ros_domain_id  # noqa: F401``)

    with ros_context() as ctx:               # or the context manager
        env = subprocess_env()               # the same domain for child processes
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.signals import SignalHandlerOptions

from pcrc_nodes.tools.domains import DOMAIN_IDS, claim_domain, claimed_environment

__all__ = [
    "DOMAIN_IDS",
    "claim_domain",
    "ros_context",
    "ros_ctx",
    "ros_domain",
    "ros_domain_id",
    "spinning",
    "subprocess_env",
    "wait_for",
]


def subprocess_env(domain: int | None = None, base: dict[str, str] | None = None) -> dict[str, str]:
    """An environment for child processes on ``domain`` (default: the current one) with
    discovery limited to this host."""
    env = dict(os.environ if base is None else base)
    if domain is None:
        if "ROS_DOMAIN_ID" not in env:
            raise RuntimeError(
                "no DDS domain claimed: use ros_domain() / the ros_domain_id fixture"
            )
        domain = int(env["ROS_DOMAIN_ID"])
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env.pop("ROS_STATIC_PEERS", None)
    env["PYTHONUNBUFFERED"] = "1"
    return env


#: claim a domain and put it (localhost discovery) in ``os.environ``; restored after
ros_domain = claimed_environment


@contextmanager
def ros_context(domain: int | None = None) -> Iterator[Context]:
    """An initialised private `Context` on ``domain`` (default: a freshly claimed one);
    shut down after. No rclpy signal handlers are installed."""
    with ros_domain() if domain is None else _nothing(domain) as dom:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=dom, signal_handler_options=SignalHandlerOptions.NO)
        try:
            yield ctx
        finally:
            rclpy.try_shutdown(context=ctx)


@contextmanager
def _nothing(value: int) -> Iterator[int]:
    yield value


def wait_for(
    predicate: Callable[[], bool],
    timeout: float,
    spin: Executor | Callable[[float], object] | None = None,
    period: float = 0.02,
) -> bool:
    """True as soon as ``predicate()`` holds, False once ``timeout`` seconds pass.

    ``spin`` runs between checks: an executor (``spin_once``), a callable taking a timeout in
    seconds, or None to just wait (when other threads do the work).
    """
    deadline = time.monotonic() + timeout
    idle = threading.Event()
    while True:
        if predicate():
            return True
        left = deadline - time.monotonic()
        if left <= 0:
            return bool(predicate())
        step = min(period, left)
        if spin is None:
            idle.wait(step)
        elif isinstance(spin, Executor):
            spin.spin_once(timeout_sec=step)
        else:
            spin(step)


@contextmanager
def spinning(executor: Executor) -> Iterator[Executor]:
    """Spin ``executor`` in a background thread for the block's length (stopped after)."""
    halt = threading.Event()

    def _run() -> None:
        while not halt.is_set() and executor.context.ok():
            executor.spin_once(timeout_sec=0.02)

    thread = threading.Thread(target=_run, name="test-spin", daemon=True)
    thread.start()
    try:
        yield executor
    finally:
        halt.set()
        thread.join(timeout=5.0)


@pytest.fixture
def ros_domain_id() -> Iterator[int]:
    """A claimed domain id, set in the environment for the test's length."""
    with ros_domain() as domain:
        yield domain


@pytest.fixture
def ros_ctx(ros_domain_id: int) -> Iterator[Context]:
    """An initialised private rclpy `Context` on the test's own domain."""
    with ros_context(ros_domain_id) as ctx:
        yield ctx

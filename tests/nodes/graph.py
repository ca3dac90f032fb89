"""Test helpers for live graphs: an isolated DDS domain, a collector node, bounded waits."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile

from tests.helpers.dds import claim_domain, subprocess_env

__all__ = ["Collector", "isolated_env", "spin_until", "wait_until"]


#: domain claims held until the test process exits (released by the OS with their locks)
_HELD: list[ExitStack] = []


def isolated_env() -> dict[str, str]:
    """An environment with a DDS domain of its own (claimed with the shared lock files of
    tests/helpers/dds.py, so parallel runs never share one), discovery limited to this host."""
    stack = ExitStack()
    domain = stack.enter_context(claim_domain())
    _HELD.append(stack)
    return subprocess_env(domain, dict(os.environ))


@dataclass
class Collector:
    """A node in its own context that records messages from several topics."""

    context: Context
    node: Node
    executor: SingleThreadedExecutor
    received: dict[str, list[Any]] = field(default_factory=dict)

    def listen(self, msg_type: Any, name: str, qos: QoSProfile) -> list[Any]:
        """Record every ``msg_type`` message on ``name``; returns the live list."""
        box: list[Any] = self.received.setdefault(name, [])
        self.node.create_subscription(msg_type, name, box.append, qos)
        return box

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``done()`` or ``timeout`` s have passed; True if done."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if done():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return done()


@contextmanager
def collector(env: dict[str, str], name: str = "test_collector") -> Iterator[Collector]:
    """A Collector on the domain of ``env`` (set before its context starts)."""
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    os.environ.update({k: env[k] for k in saved})
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = Node(name, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        yield Collector(ctx, node, ex)
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def wait_until(done: Callable[[], bool], timeout: float, poll: Callable[[], None]) -> bool:
    """Call ``poll`` until ``done()`` or the deadline; True if done."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if done():
            return True
        poll()
    return done()


def spin_until(ex: SingleThreadedExecutor, done: Callable[[], bool], timeout: float) -> bool:
    """Spin ``ex`` until ``done()`` or ``timeout`` s have passed; True if done."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not done():
        ex.spin_once(timeout_sec=0.02)
    return done()

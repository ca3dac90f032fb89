"""Fixtures of the node tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from rclpy.context import Context

from tests.nodes.graph import isolated_env


@pytest.fixture
def context() -> Iterator[Context]:
    """A private rclpy context on a DDS domain of this test's own."""
    env = isolated_env()
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    yield ctx
    rclpy.try_shutdown(context=ctx)

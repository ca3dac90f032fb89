"""SIGTERM stops a node process cleanly wherever it lands, also while rclpy's context lock
is held: a clean run left an arbiter running 30 s after its launcher's parent-death SIGTERM.
The node's own Python SIGTERM handler called ``rclpy.try_shutdown()``, which takes the
context's lock; the main loop's ``rclpy.ok()`` holds that lock (a plain ``threading.Lock``)
every iteration, and a Python handler runs in the main thread, so a signal landing there
deadlocked the process. rclpy's own SIGTERM handler (installed by ``rclpy.init``) shuts the
context down from its own thread instead, so the node keeps it."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.nodes.graph import isolated_env

pytestmark = pytest.mark.dds  # starts a DDS participant

# A node whose first timer tick takes the default context's lock (as `rclpy.ok()` does in
# run_nodes' loop) and raises SIGTERM while holding it: the case that deadlocked.
_SCRIPT = """
import signal, sys
import rclpy
from rclpy.node import Node
from pcrc_nodes.nodes.common import run_node

class Lands(Node):
    def __init__(self):
        super().__init__("sigterm_probe")
        self.create_timer(0.01, self.tick)

    def tick(self):
        ctx = rclpy.get_default_context()
        with ctx._lock:
            signal.raise_signal(signal.SIGTERM)
            for _ in range(1000):  # bytecode boundaries for a Python handler to run at
                pass
        print("lock released", flush=True)

sys.exit(run_node(Lands, ["probe"]))
"""


def test_sigterm_while_the_context_lock_is_held_stops_the_node_cleanly() -> None:
    """Exit 0 within seconds, not a hang."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", _SCRIPT],
            env=isolated_env(),
            capture_output=True,
            text=True,
            timeout=30,
        )
    except subprocess.TimeoutExpired as e:
        raise AssertionError("the node deadlocked on SIGTERM (still running after 30 s)") from e
    assert done.returncode == 0, done.stderr
    assert "lock released" in done.stdout

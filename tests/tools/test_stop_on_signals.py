"""`stop_on_signals` turns SIGINT/SIGTERM into a set stop event wherever the signal lands,
also inside ``stop.wait()`` while it holds the event's lock: a Python handler calling
``stop.set()`` there deadlocked the recorder (the same lock, the same thread)."""

from __future__ import annotations

import subprocess
import sys

import pytest

# The main thread holds the event's lock (as Event.wait does for a few bytecodes) when the
# signal arrives; the event must be set once it lets go, and the old handler be back after.
_SCRIPT = """
import signal, sys, threading
from pcrc_nodes.tools.graph import stop_on_signals

before = signal.getsignal(signal.SIG{name})  # SIG_IGN when started in the background
stop = threading.Event()
with stop_on_signals(stop):
    with stop._cond:
        signal.raise_signal(signal.SIG{name})
        for _ in range(1000):  # bytecode boundaries for a Python handler to run at
            pass
    print("set" if stop.wait(10.0) else "not set", flush=True)
print("restored" if signal.getsignal(signal.SIG{name}) is before else "not restored")
"""


@pytest.mark.parametrize("name", ["INT", "TERM"])
def test_a_signal_inside_the_events_lock_sets_it_without_deadlock(name: str) -> None:
    """Stop set within the wait, handlers restored, exit 0: not a hang."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", _SCRIPT.format(name=name)],
            capture_output=True,
            text=True,
            timeout=30,
        )
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"SIG{name} deadlocked stop_on_signals (30 s)") from e
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["set", "restored"], done.stdout

"""CPU of ``pcrc view`` beside the live ANBOT suite (C1 cell, ``anbot_normal``, real rate).

Four windows in one run, side by side: the suite alone; the suite with the bridge and no
client; with a client subscribed to what the shipped layout shows (confidence, control value, authority, lock,
diagnostics, frame transforms and scene); and with a client subscribed to every channel. Each
window samples every process's CPU (% of one core) with psutil. The bridge is its own process,
so what it costs shows in its own row and the suite's figure says whether it slowed the cell.
The stage has a deadline of its own: whatever happens, it stops its processes within it.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from benchmarks.dds import ros_env
from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "view"
GOAL_CPU = 10.0
KEY = "anbot_normal"
NS = "/anbot"
#: the channels the shipped ANBOT layout subscribes (config/foxglove/anbot_grit_blasting.json)
LAYOUT_TOPICS = (
    f"{NS}/pcrc/confidence",
    f"{NS}/pcrc/control_value",
    f"{NS}/pcrc/authority",
    f"{NS}/pcrc/robot_in_control",
    "/diagnostics",
    f"{NS}/view/tf",
    f"{NS}/view/scene",
)
_VIEW = [sys.executable, "-c", "import sys; from pcrc_nodes.cli.main import main; sys.exit(main())"]


class _StopError(Exception):
    """Raised from run_live's tick callback to end the session early."""


class _Sampler:
    """psutil CPU of this process's descendants, averaged over a window, per pid."""

    def __init__(self) -> None:
        import psutil

        self._me = psutil.Process()
        self._procs: dict[int, Any] = {}
        self.names: dict[int, str] = {}

    def window(self, seconds: float, alive: threading.Event) -> dict[int, float]:
        import psutil

        samples: dict[int, list[float]] = {}
        end = time.monotonic() + seconds
        primed: set[int] = set()
        while time.monotonic() < end and not alive.is_set():
            for p in self._me.children(recursive=True):
                if p.pid not in self._procs:
                    try:
                        self.names[p.pid] = _label(" ".join(p.cmdline()))
                    except psutil.Error:
                        continue
                    self._procs[p.pid] = p
            for pid, p in list(self._procs.items()):
                try:
                    c = p.cpu_percent(None)
                except psutil.Error:
                    self._procs.pop(pid)
                    continue
                if pid in primed:  # the first reading covers the time before this window
                    samples.setdefault(pid, []).append(c)
                primed.add(pid)
            time.sleep(1.0)
        return {pid: sum(v) / len(v) for pid, v in samples.items() if v}


def _label(cmd: str) -> str:
    if " view " in f" {cmd} " and "pcrc_nodes.cli.main" in cmd:
        return "pcrc view"
    for part in cmd.split():
        base = part.rsplit("/", 1)[-1]
        if base.startswith("pcrc-"):
            return base
    return cmd.split()[0].rsplit("/", 1)[-1] if cmd else "?"


def run(level: Level, command: str) -> list[Row]:
    """Measure the three windows within the stage's deadline."""
    import os

    from pcrc_nodes.bags.live import run_live
    from pcrc_nodes.view.client import FoxgloveClient

    window = pick(level, 3.0, 12.0, 30.0)
    deadline = time.monotonic() + pick(level, 150.0, 240.0, 360.0)
    logs = Path(tempfile.mkdtemp(prefix="pcrc-bench-view-"))
    stop, started, failed = threading.Event(), threading.Event(), threading.Event()
    error: list[BaseException] = []

    def on_tick(_st: Any, _frac: float) -> None:
        started.set()
        if stop.is_set():
            raise _StopError

    def live() -> None:
        try:
            run_live(KEY, bag=None, logs=logs, rate=1.0, on_tick=on_tick, timeout=300.0)
        except _StopError:
            pass
        except BaseException as e:  # reported in the rows
            error.append(e)
            failed.set()
        finally:
            started.set()

    results: dict[str, dict[int, float]] = {}
    received: dict[str, float] = {}
    sampler = _Sampler()
    view: subprocess.Popen[str] | None = None
    client: FoxgloveClient | None = None
    with ros_env():
        th = threading.Thread(target=live, name="bench-view-live", daemon=True)
        th.start()
        try:
            started.wait(max(1.0, deadline - time.monotonic()))
            results["suite"] = sampler.window(window, failed)
            view = subprocess.Popen(
                [*_VIEW, "view", NS, "--port", "0"],
                env=dict(os.environ),
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
            )
            port = _read_port(view, deadline)
            results["idle"] = sampler.window(window, failed)
            received["idle"] = 0.0  # no client is connected in this window
            client = FoxgloveClient(f"ws://127.0.0.1:{port}")
            c = client
            c.poll_until(
                lambda: all(c.channel(t) for t in LAYOUT_TOPICS),
                max(1.0, min(60.0, deadline - time.monotonic())),
            )
            pumping = threading.Event()
            pump = threading.Thread(target=_pump, args=(c, pumping), daemon=True)
            c.subscribe(ch["id"] for t in LAYOUT_TOPICS if (ch := c.channel(t)))
            pump.start()
            n0 = _count(c)
            results["layout"] = sampler.window(window, failed)
            received["layout"] = (_count(c) - n0) / window
            c.subscribe(list(c.channels))
            n0 = _count(c)
            results["all"] = sampler.window(window, failed)
            received["all"] = (_count(c) - n0) / window
            pumping.set()
            pump.join(5.0)
        except BaseException as e:  # a failed stage is a row, never a crash
            error.append(e)
        finally:
            stop.set()
            if client is not None:
                try:
                    client.close()
                except Exception as e:  # already gone
                    error.append(e)
            if view is not None:
                view.terminate()
                try:
                    view.wait(10.0)
                except subprocess.TimeoutExpired:
                    view.kill()
                    view.wait(5.0)
            th.join(max(1.0, min(60.0, deadline - time.monotonic())))
    return _rows(results, received, sampler.names, window, error, command)


def _read_port(view: subprocess.Popen[str], deadline: float) -> int:
    assert view.stderr is not None
    while time.monotonic() < deadline:
        line = view.stderr.readline()
        if not line:
            raise RuntimeError(f"pcrc view exited with {view.wait(5.0)} before serving")
        m = re.search(r"ws://127\.0\.0\.1:(\d+)", line)
        if m:
            threading.Thread(target=view.stderr.read, daemon=True).start()  # keep the pipe open
            return int(m[1])
    raise TimeoutError("pcrc view did not start serving before the stage's deadline")


def _pump(client: Any, done: threading.Event) -> None:
    while not done.is_set():
        try:
            client.poll(0.1)
        except Exception:
            return


def _count(client: Any) -> int:
    return sum(len(v) for v in client.messages.values())


def _rows(
    results: dict[str, dict[int, float]],
    received: dict[str, float],
    names: dict[int, str],
    window: float,
    error: list[BaseException],
    command: str,
) -> list[Row]:
    def split(cpu: dict[int, float]) -> tuple[float, float]:
        mine = [c for p, c in cpu.items() if names.get(p) == "pcrc view"]
        view = sum(mine) if mine else float("nan")  # not found is not zero
        suite = sum(c for p, c in cpu.items() if names.get(p) not in ("pcrc view", "pcrc-sim"))
        return view, suite

    nan = float("nan")
    _, alone = split(results.get("suite", {})) if "suite" in results else (nan, nan)
    note = f"run_live({KEY!r}, rate=1.0) + pcrc view {NS}; windows of {window:g} s in one run"
    if error:
        note += f"; error: {error[0]!r}"
    rows = []
    for key, title, goal in (
        ("idle", "view bridge CPU, no client", "report"),
        ("layout", "view bridge CPU, layout subscriptions", f"<= {GOAL_CPU:g} % of one core"),
        ("all", "view bridge CPU, every channel", "report"),
    ):
        view_cpu, suite = split(results[key]) if key in results else (nan, nan)
        rows.append(
            Row(
                name=title,
                values={
                    "view_cpu_pct": view_cpu,
                    "suite_cpu_pct_alone": alone,
                    "suite_cpu_pct_beside_view": suite,
                    "client_msgs_per_s": received.get(key, nan),
                },
                unit="% of one core, msgs/s",
                goal=goal,
                met=(not error and bool(view_cpu <= GOAL_CPU)) if key == "layout" else None,
                command=command,
                note=note,
            )
        )
    return rows

"""CPU and memory of the live ANBOT suite (C1 cell, ``anbot_normal``) at real rate: the node
processes' CPU (% of one core, summed) and RSS, sampled with psutil while the simulator plays
joint states, nozzle pose, wrench and switches at their driver rates; nothing is recorded."""

from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from benchmarks.dds import ros_env
from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "load"
GOAL_CPU = 30.0
KEY = "anbot_normal"


class _StopError(Exception):
    """Raised from run_live's tick callback to end the session early."""


def run(level: Level, command: str) -> list[Row]:
    """Sample the live suite for a bounded window."""
    import psutil

    from pcrc_nodes.bags.live import run_live

    window = pick(level, 4.0, 12.0, 40.0)
    logs = Path(tempfile.mkdtemp(prefix="pcrc-bench-load-"))
    stop = threading.Event()
    started = threading.Event()
    error: list[BaseException] = []

    def on_tick(_st: Any, _frac: float) -> None:
        started.set()
        if stop.is_set():
            raise _StopError

    def worker() -> None:
        try:
            run_live(KEY, bag=None, logs=logs, rate=1.0, on_tick=on_tick, timeout=300.0)
        except _StopError:
            pass
        except BaseException as e:  # reported in the row
            error.append(e)
        finally:
            started.set()

    me = psutil.Process()
    cpu: dict[int, list[float]] = {}
    rss: dict[int, float] = {}
    names: dict[int, str] = {}
    with ros_env():
        th = threading.Thread(target=worker, name="bench-live", daemon=True)
        th.start()
        started.wait(120.0)
        procs: dict[int, psutil.Process] = {}
        t_end = time.monotonic() + window
        tick = threading.Event()
        while time.monotonic() < t_end and th.is_alive() and not error:
            for p in me.children(recursive=True):
                if p.pid not in procs:
                    try:
                        cmd = " ".join(p.cmdline())
                        p.cpu_percent(None)  # prime
                    except psutil.Error:
                        continue
                    procs[p.pid] = p
                    names[p.pid] = _label(cmd)
            for pid, p in list(procs.items()):
                try:
                    c = p.cpu_percent(None)
                    m = p.memory_info().rss
                except psutil.Error:
                    procs.pop(pid)
                    continue
                cpu.setdefault(pid, []).append(c)
                rss[pid] = max(rss.get(pid, 0.0), m / 2**20)
            tick.wait(1.0)
        stop.set()
        th.join(60.0)
    nodes = [pid for pid in cpu if names[pid] != "pcrc-sim"]
    sims = [pid for pid in cpu if names[pid] == "pcrc-sim"]

    def mean_cpu(pids: list[int]) -> float:
        # the first reading of each process covers only its priming interval: drop it
        return sum(sum(cpu[p][1:]) / max(1, len(cpu[p]) - 1) for p in pids)

    total = mean_cpu(nodes)
    per = sorted(((names[p], mean_cpu([p])) for p in nodes), key=lambda x: -x[1])
    return [
        Row(
            name="live ANBOT C1 suite CPU+RSS",
            values={
                "cpu_pct_one_core": total,
                "rss_mb": sum(rss[p] for p in nodes),
                "processes": float(len(nodes)),
                "sim_cpu_pct": mean_cpu(sims),
                "window_s": window,
            },
            unit="% of one core / MiB",
            goal=f"cpu < {GOAL_CPU:g} % of one core",
            met=not error and bool(nodes) and total < GOAL_CPU,
            command=command,
            note=f"run_live({KEY!r}, bag=None, rate=1.0); node processes only (simulator"
            f" apart); per node: {', '.join(f'{n} {c:.1f}%' for n, c in per)}"
            + (f"; error: {error[0]!r}" if error else ""),
        )
    ]


def _label(cmd: str) -> str:
    for part in cmd.split():
        base = part.rsplit("/", 1)[-1]
        if base.startswith("pcrc-"):
            return base
    return cmd.split()[0].rsplit("/", 1)[-1] if cmd else "?"

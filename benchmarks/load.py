"""CPU and memory of the live ANBOT suite (C1 cell, ``anbot_normal``) at real rate, process per
node and composed in the same run: the node processes' CPU (% of one core, summed), RSS and
PSS, sampled with psutil while the simulator plays joint states, nozzle pose, wrench and
switches at their driver rates; nothing is recorded."""

from __future__ import annotations

import dataclasses
import threading
import time
from typing import Any

from benchmarks.dds import logs_dir, ros_env
from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "load"
GOAL_CPU = 30.0
GOAL_RSS_MB = 400.0
KEY = "anbot_normal"


class _StopError(Exception):
    """Raised from run_live's tick callback to end the session early."""


def run(level: Level, command: str) -> list[Row]:
    """Sample the live suite for a bounded window, process per node and composed (the default
    grouping: the arbiter alone, the other nine nodes in one process), one after the other."""
    window = pick(level, 4.0, 12.0, 40.0)
    rows = [_suite(compose, window, command) for compose in (False, True)]
    # the composed suite again with every member keeping its own subscriptions: what one
    # decoding subscription per topic in the container saves (every tracker decoded every
    # signal); not in the smoke run, whose third suite start-up was a fifth of the stage
    if level is not Level.SMOKE:
        rows.append(_suite(True, window, command, share=False))
    by = {r.name: r for r in rows}
    per, comp = by[_NAME + " (process per node)"], by[_NAME + " (composed)"]
    unshared = by.get(_NAME + " (composed, inputs not shared)")
    shared_inputs = (
        {}
        if unshared is None
        else {
            "cpu_ratio_shared_inputs": comp.values["cpu_pct_one_core"]
            / max(1e-9, unshared.values["cpu_pct_one_core"])
        }
    )
    rows.append(
        Row(
            name="live ANBOT C1 suite composed / process per node",
            values={
                "cpu_ratio": comp.values["cpu_pct_one_core"]
                / max(1e-9, per.values["cpu_pct_one_core"]),
                "rss_ratio": comp.values["rss_mb"] / max(1e-9, per.values["rss_mb"]),
                "pss_ratio": comp.values["pss_mb"] / max(1e-9, per.values["pss_mb"]),
                **shared_inputs,
            },
            unit="ratio (same run)",
            goal="report",
            met=None,
            command=command,
            note="measured in this run, one after the other, same window;"
            " cpu_ratio_shared_inputs = composed / composed with PCRC_SHARE_INPUTS=0",
        )
    )
    rows.append(wakeup_cost(level, command))
    return rows


_NAME = "live ANBOT C1 suite CPU+RSS"


def _suite(compose: bool, window: float, command: str, share: bool = True) -> Row:
    """One live session of the C1 suite, sampled with psutil for ``window`` s (``share``
    False: the container's members keep their own input subscriptions)."""
    import os

    import psutil

    from pcrc_nodes.bags.live import run_live

    logs = logs_dir("pcrc-bench-load-")
    stop = threading.Event()
    started = threading.Event()
    error: list[BaseException] = []

    def on_tick(_st: Any, _frac: float) -> None:
        started.set()
        if stop.is_set():
            raise _StopError

    def worker() -> None:
        try:
            run_live(
                KEY,
                bag=None,
                logs=logs,
                rate=1.0,
                on_tick=on_tick,
                timeout=300.0,
                compose=compose,
            )
        except _StopError:
            pass
        except BaseException as e:  # reported in the row
            error.append(e)
        finally:
            started.set()

    me = psutil.Process()
    cpu: dict[int, list[float]] = {}
    rss: dict[int, float] = {}
    pss: dict[int, float] = {}
    names: dict[int, str] = {}
    with ros_env():
        old = os.environ.get("PCRC_SHARE_INPUTS")
        os.environ["PCRC_SHARE_INPUTS"] = "1" if share else "0"  # the node processes inherit it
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
                    mem = p.memory_full_info()
                except psutil.Error:
                    procs.pop(pid)
                    continue
                cpu.setdefault(pid, []).append(c)
                rss[pid] = max(rss.get(pid, 0.0), mem.rss / 2**20)
                pss[pid] = max(pss.get(pid, 0.0), getattr(mem, "pss", mem.rss) / 2**20)
            tick.wait(1.0)
        stop.set()
        th.join(60.0)
        if old is None:
            os.environ.pop("PCRC_SHARE_INPUTS", None)
        else:
            os.environ["PCRC_SHARE_INPUTS"] = old
    row = _suite_row(cpu, rss, pss, names, window, error, command, compose)
    if share:
        return row
    return dataclasses.replace(
        row,
        name=_NAME + " (composed, inputs not shared)",
        goal="report",
        met=None,
        note=row.note + "; PCRC_SHARE_INPUTS=0",
    )


def _suite_row(
    cpu: dict[int, list[float]],
    rss: dict[int, float],
    pss: dict[int, float],
    names: dict[int, str],
    window: float,
    error: list[BaseException],
    command: str,
    compose: bool,
) -> Row:
    nodes = [pid for pid in cpu if names[pid] != "pcrc-sim"]
    sims = [pid for pid in cpu if names[pid] == "pcrc-sim"]

    def mean_cpu(pids: list[int]) -> float:
        # the first reading of each process covers only its priming interval: drop it
        return sum(sum(cpu[p][1:]) / max(1, len(cpu[p]) - 1) for p in pids)

    total = mean_cpu(nodes)
    total_rss = sum(rss[p] for p in nodes)
    per = sorted(((names[p], mean_cpu([p])) for p in nodes), key=lambda x: -x[1])
    goal = f"cpu < {GOAL_CPU:g} % of one core" + (f", rss < {GOAL_RSS_MB:g} MiB" if compose else "")
    met = not error and bool(nodes) and total < GOAL_CPU
    if compose:
        met = met and total_rss < GOAL_RSS_MB
    return Row(
        name=_NAME + (" (composed)" if compose else " (process per node)"),
        values={
            "cpu_pct_one_core": total,
            "rss_mb": total_rss,
            "pss_mb": sum(pss[p] for p in nodes),
            "processes": float(len(nodes)),
            "sim_cpu_pct": mean_cpu(sims),
            "window_s": window,
        },
        unit="% of one core / MiB",
        goal=goal,
        met=met,
        command=command,
        note=f"run_live({KEY!r}, bag=None, rate=1.0, compose={compose}); node processes only"
        f" (simulator apart); RSS summed over processes (shared pages counted in each), PSS"
        f" shares them; per process: {', '.join(f'{n} {c:.1f}%' for n, c in per)}"
        + (f"; error: {error[0]!r}" if error else ""),
    )


def _label(cmd: str) -> str:
    parts = cmd.split()
    for i, part in enumerate(parts):
        base = part.rsplit("/", 1)[-1]
        if base == "pcrc-container" and parts[i + 1 : i + 2] == ["--group"]:
            return f"pcrc-container[{parts[i + 2]}]" if len(parts) > i + 2 else base
        if base.startswith("pcrc-"):
            return base
    return cmd.split()[0].rsplit("/", 1)[-1] if cmd else "?"


def wakeup_cost(level: Level, command: str) -> Row:
    """CPU of one tracker process (its own domain): idle, fed only ``/clock`` at 100 Hz
    (use_sim_time), and fed 300 Hz of signals on the wall clock: what each wake-up costs."""
    secs = pick(level, 1.5, 3.0, 6.0)
    phases = {"idle": (False, 0.0), "clock_100hz": (True, 0.0), "signals_300hz": (False, 300.0)}
    cpu = {name: _tracker_cpu(clock, hz, secs) for name, (clock, hz) in phases.items()}
    per_clock_ms = (cpu["clock_100hz"] - cpu["idle"]) / 100.0 * 10.0
    per_signal_ms = (cpu["signals_300hz"] - cpu["idle"]) / 300.0 * 10.0
    return Row(
        name="tracker process CPU by input",
        values={
            "idle_pct": cpu["idle"],
            "clock_100hz_pct": cpu["clock_100hz"],
            "signals_300hz_pct": cpu["signals_300hz"],
            "ms_per_clock_msg": per_clock_ms,
            "ms_per_signal_msg": per_signal_ms,
        },
        unit="% of one core / ms CPU",
        goal="explains the suite's CPU",
        met=None,
        command=command,
        note=f"one pcrc-tracker process (C4 case study), {secs:g} s per phase, psutil",
    )


def _tracker_cpu(clock: bool, hz: float, secs: float) -> float:
    import psutil
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from benchmarks.dds import Procs, context, spin_until
    from benchmarks.e2e import node_commands
    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_msgs_py.values import NamedValues, ns_to_stamp, to_named_values

    logs = logs_dir("pcrc-bench-wake-")
    _, cmd = node_commands()[0]
    cmd = [c if c != "use_sim_time:=false" else f"use_sim_time:={str(clock).lower()}" for c in cmd]
    with ros_env() as domain, Procs(logs) as procs, context(domain) as ctx:
        proc = psutil.Process(procs.start("tracker", cmd))
        node = Node("bench_wake", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        cp = node.create_publisher(
            Clock, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        sp = node.create_publisher(
            JointState, topic("pcrc/signals").name, qos_profile(topic("pcrc/signals").qos)
        )
        spin_until(ex, lambda: sp.get_subscription_count() > 0, 30.0)
        spin_until(ex, lambda: False, 1.0)  # let the process finish starting up
        proc.cpu_percent(None)
        pace = threading.Event()
        t0 = time.monotonic()
        next_clock = next_sig = t0
        while (now := time.monotonic()) - t0 < secs:
            if clock and now >= next_clock:
                cp.publish(Clock(clock=ns_to_stamp(time.time_ns())))
                next_clock += 0.01
            if hz and now >= next_sig:
                nv = NamedValues(time.time_ns(), ("path_error", "bm", "bb"), (0.01, 1.0, 1.0))
                sp.publish(to_named_values(nv))
                next_sig += 1.0 / hz
            pace.wait(0.0005)
        out = float(proc.cpu_percent(None))
        ex.shutdown()
        node.destroy_node()
    return out

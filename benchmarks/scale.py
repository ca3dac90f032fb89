"""Scale: the cost of a tracker tick against the number of task components (a synthetic case
study, 1 to 1000 components), and how many namespaced C4 cells (``anbot_role_change``, each
with its own simulator and its own remapped ``/clock``) one machine carries at real rate
before ticks slip (lateness of ``control_value`` stamps behind the cell's sim clock)."""

from __future__ import annotations

import os
import time
from typing import Any

from benchmarks.dds import close_context, logs_dir, open_context, ros_env, spin_until
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["cells_at", "idle_row", "run", "synthetic_case"]

NAME = "scale"
_T_STEP_MS = 100.0
#: a cell slips when control values fall this far behind its sim clock (p95: one scheduler
#: hiccup on a shared machine is not a slip; p99 and max are reported), or ticks go missing
SLIP_MS = 100.0
#: s allowed for our node's and context's teardown before it is abandoned
TEARDOWN_S = 10.0


def synthetic_case(n: int) -> Any:
    """A case study of ``n`` components, each with its own signal, a constant reward, an
    instantaneous logistic penalty and a windowed (2 s mean-change) one; the first critical."""
    from pcrc_nodes.core.model.casestudy import parse_case_study

    comps = {}
    for i in range(n):
        comps[f"c{i}"] = {
            "critical": i == 0,
            "rewards": [{"shape": "constant", "tau": 0.01}],
            "penalties": [
                {"shape": "logistic", "input": f"x{i}", "tau": 0.1, "c": 0.5, "s": 20.0},
                {
                    "shape": "logistic",
                    "input": f"x{i}",
                    "feature": "mean_change",
                    "horizon": 2.0,
                    "tau": 0.1,
                    "c": 0.01,
                    "s": 500.0,
                },
            ],
        }
    data = {
        "name": f"synthetic_{n}",
        "signals": {f"x{i}": {"unit": ""} for i in range(n)},
        "components": comps,
        "confidence": {"weights": {f"c{i}": 1.0 / max(1, n - 1) for i in range(1, n)}},
        "role_change": {"c_thresh": 0.7, "alpha": -0.366, "beta": -7.33},
    }
    return parse_case_study(data, source=f"<synthetic {n}>")


def tick_cost(n: int, ticks: int) -> dict[str, float]:
    """Median and p99 ms of Pipeline.step with ``n`` components, and of one FluidPlace.step."""
    import numpy as np

    from pcrc_nodes.core.model.pipeline import Pipeline

    case = synthetic_case(n)
    pipe = Pipeline(case)
    rng = np.random.default_rng(0)
    xs = rng.uniform(0.3, 0.7, size=(ticks, n))
    names = [f"x{i}" for i in range(n)]
    times = []
    for k in range(ticks):
        sig = dict(zip(names, xs[k].tolist(), strict=True))
        t0 = time.perf_counter_ns()
        pipe.step(k * 0.1, sig)
        times.append((time.perf_counter_ns() - t0) / 1e6)
    place = case.fluid_place("c0")
    one = []
    for k in range(ticks):
        sig = {"x0": float(xs[k, 0])}
        t0 = time.perf_counter_ns()
        place.step(k * 0.1, sig)
        one.append((time.perf_counter_ns() - t0) / 1e6)
    p50, p99 = percentiles(times)
    return {"p50_ms": p50, "p99_ms": p99, "place_p50_ms": percentiles(one)[0]}


def run(level: Level, command: str) -> list[Row]:
    """Rows for the component sweep and the cell count."""
    rows: list[Row] = []
    for n in (1, 10, 100, 1000):
        ticks = pick(level, 10, 40, 100) if n == 1000 else pick(level, 20, 100, 300)
        r = tick_cost(n, ticks)
        rows.append(
            Row(
                name=f"tick cost {n} components",
                values=r | {"per_component_us": r["p50_ms"] * 1e3 / n},
                unit="ms",
                goal=f"p99 < t_step ({_T_STEP_MS:g} ms)",
                met=r["p99_ms"] < _T_STEP_MS,
                command=command,
                note="Pipeline.step over every component + confidence + control value;"
                " place_p50_ms = one FluidPlace.step (what one tracker process ticks)",
            )
        )
    rows += cells(level, command, compose=False)
    rows += cells(level, command, compose=True)
    return rows


def cells(
    level: Level,
    command: str,
    compose: bool = False,
    counts: tuple[int, ...] | None = None,
) -> list[Row]:
    """1, 2, 4, 8 (quick: 1, 2; smoke: 1; or ``counts``) cells at rate 1.0, process per node
    or composed (each cell: the arbiter alone, its other nodes in one process); stop at the
    first that slips."""
    mode = "composed" if compose else "process per node"
    counts = counts or pick(level, (1,), (1, 2), (1, 2, 4, 8))
    window = pick(level, 3.0, 8.0, 15.0)
    rows: list[Row] = []
    carried = 0
    for k in counts:
        res = cells_at(k, window, compose=compose)
        late = [x for v in res["late_ms"].values() for x in v]
        p50, p95, p99 = percentiles(late, (50, 95, 99))
        expected = window * 10.0 * 0.8
        missing = sum(1 for v in res["late_ms"].values() if len(v) < expected)
        slipped = not res["ready"] or not late or p95 > SLIP_MS or missing > 0
        if not slipped:
            carried = k
        rows.append(
            Row(
                name=f"cells {k} x C4 at real rate ({mode})",
                values={
                    "late_p50_ms": p50,
                    "late_p95_ms": p95,
                    "late_p99_ms": p99,
                    "late_max_ms": max(late, default=float("nan")),
                    "cells_short_of_ticks": float(missing),
                    "ticks": float(len(late)),
                    "slipped": 1.0 if slipped else 0.0,
                    "cpu_pct_one_core": res["cpu_pct"],
                },
                unit="ms behind sim clock",
                goal=f"no slip (p95 <= {SLIP_MS:g} ms, every tick)",
                met=not slipped,
                command=command,
                note=f"{k} namespaced anbot_role_change cells + simulators ({res['processes']}"
                f" processes each, {mode}),"
                f" {window:g} s window; ready {'yes' if res['ready'] else 'NO'}"
                f" after {res['ready_s']:.1f} s"
                + (f" (still pending: {'; '.join(res['pending'][:4])})" if res["pending"] else "")
                + f"; teardown {res['teardown_s']:.1f} s (deadline {TEARDOWN_S:g} s);"
                f" cpu_pct_one_core: every process of the cells and simulators over the window,"
                f" of the machine's {os.cpu_count()} cores x 100 %"
                + (
                    " ("
                    + ", ".join(f"{n} {v:.0f} %" for n, v in sorted(res["cpu_by_kind"].items()))
                    + ")"
                    if res["cpu_by_kind"]
                    else ""
                )
                + f"; the measuring process (not counted) {res['measuring_cpu_pct']:.0f} %"
                + f"; load average {res['load'][0]:.1f} at the window's start,"
                f" {res['load'][1]:.1f} at its end",
            )
        )
        if slipped:
            break
    rows.append(
        Row(
            name=f"cells carried at real rate ({mode})",
            values={"cells": float(carried), "tried_up_to": float(counts[-1])},
            unit="cells",
            goal="report",
            met=None,
            command=command,
            note="largest count tried without slip (bounded sweep)",
        )
    )
    return rows


def cells_at(
    k: int,
    window: float,
    ready_timeout: float | None = None,
    compose: bool = False,
    play: bool = True,
) -> dict[str, Any]:
    """Start ``k`` namespaced C4 cells, measure the lateness of their control values for
    ``window`` s once every chain matched, and stop everything within a bounded time.
    ``play`` False: the simulators stay paused (the cells idle on their waiting ``/clock``),
    for what the cells spend without data."""
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock as ClockMsg
    from sensor_msgs.msg import JointState

    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_msgs_py.values import stamp_to_ns
    from pcrc_nodes.launch.cell import NodeSpec, load_cell, node_command
    from pcrc_nodes.launch.ready import ChainReadiness
    from pcrc_nodes.launch.supervisor import Supervisor
    from pcrc_nodes.nodes.common import make_executor

    logs = logs_dir(f"pcrc-bench-cells{k}-")
    base_cell, path = load_cell("anbot_role_change")
    sups: list[Any] = []
    feeders: list[Any] = []
    namespaces = [f"/bench{i}" for i in range(k)]
    late: dict[str, list[float]] = {ns: [] for ns in namespaces}
    clock: dict[str, int] = dict.fromkeys(namespaces, 0)
    ready, ready_s, pending, cpu_pct = False, 0.0, ["not started"], float("nan")
    measuring_pct = float("nan")
    load = (float("nan"), float("nan"))  # 1-min load average at the window's start and end
    by_label: dict[str, float] = {}
    with ros_env() as domain:
        ctx = open_context(domain)
        node = Node("bench_scale", context=ctx)
        # the executor the cells' own nodes spin in (events): the measuring node takes 2 x k
        # streams (every cell's /clock and control value) and must not be what falls behind
        ex = make_executor(ctx)
        ex.add_node(node)
        try:
            for ns in namespaces:
                remap = {"/clock": f"{ns}/clock"}
                cell = base_cell.model_copy(
                    update={
                        "namespace": ns,
                        "nodes": [
                            n.model_copy(update={"remappings": {**n.remappings, **remap}})
                            for n in base_cell.nodes
                        ],
                    }
                )
                sim = NodeSpec(
                    name="simulator",
                    executable="pcrc-sim",
                    case_study=False,
                    parameters={
                        "cell": "anbot",
                        "scenario": "exp2",
                        "seed": 0,
                        "rate": 1.0,
                        "min_subscribers": 0,
                        "start_paused": True,
                        "start_delay": 0.5,
                        "exit_when_done": True,
                        "use_sim_time": False,
                    },
                    remappings=remap,
                )
                sups.append(Supervisor(cell, path.parent, logs / ns.strip("/"), compose=compose))
                feeders.append(
                    Supervisor(
                        cell.model_copy(update={"nodes": []}),
                        path.parent,
                        logs / ns.strip("/"),
                        extra=[("simulator", node_command(cell, sim, path.parent))],
                    )
                )

                def on_clock(m: Any, ns: str = ns) -> None:
                    clock[ns] = max(clock[ns], stamp_to_ns(m.clock))

                def on_cv(m: Any, ns: str = ns) -> None:
                    if clock[ns]:
                        late[ns].append((clock[ns] - stamp_to_ns(m.header.stamp)) / 1e6)

                node.create_subscription(
                    ClockMsg,
                    f"{ns}/clock",
                    on_clock,
                    QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE),
                )
                node.create_subscription(
                    JointState,
                    f"{ns}/{topic('pcrc/control_value').name}",
                    on_cv,
                    qos_profile(topic("pcrc/control_value").qos),
                )
            readiness = ChainReadiness(node, namespaces, 1)
            t0 = time.monotonic()
            # the simulators start with the cells, paused: each builds its scenario (seconds of
            # CPU under load) while the chains match, repeats its waiting /clock, and plays when
            # its ~/start service is called
            for s in sups:
                s.start()
            for f in feeders:
                f.start()

            def waiting() -> bool:
                return all(clock[ns] for ns in namespaces)

            ready = spin_until(
                ex, lambda: waiting() and readiness.ready(), ready_timeout or 30.0 + 15.0 * k
            )
            ready_s = time.monotonic() - t0
            pending = readiness.pending() + [
                f"{ns}: simulator not up" for ns in namespaces if not clock[ns]
            ]
            readiness.destroy()  # 5 nodes a cell report each second: not ours to decode now
            if ready and play:
                ready = _start_simulators(node, ex, namespaces)
                if not ready:
                    pending = ["a simulator did not answer its ~/start call"]
            if ready and play:
                # wait for the first control value of every cell, then measure a window
                spin_until(ex, lambda: all(late[ns] for ns in namespaces), 30.0)
            if ready:
                for ns in namespaces:
                    late[ns].clear()
                before, t_cpu = _cpu_seconds(), time.monotonic()
                own, load_start = time.process_time(), os.getloadavg()[0]
                spin_until(ex, lambda: False, window)
                after = _cpu_seconds()
                load = (load_start, os.getloadavg()[0])
                wall = time.monotonic() - t_cpu
                measuring_pct = 100.0 * (time.process_time() - own) / wall
                for key, (label, secs) in after.items():
                    if key in before:
                        by_label[label] = by_label.get(label, 0.0) + secs - before[key][1]
                cpu_pct = 100.0 * sum(by_label.values()) / wall
                by_label = {k: 100.0 * v / wall for k, v in by_label.items()}
        finally:
            # Our participant leaves first, while its peers are alive, then the processes
            # stop: destroying a node after its executor shut down and its peers vanished
            # blocked in Publisher.destroy for minutes. The teardown has a deadline either way.
            teardown_s = close_context(ctx, [node], ex, TEARDOWN_S)
            for f in feeders:
                f.stop()
            for s in sups:
                s.stop()
    return {
        "ready": ready,
        "ready_s": ready_s,
        "late_ms": late,
        "pending": pending,
        "teardown_s": teardown_s,
        "processes": len(sups[0].procs) + 1 if sups else 0,
        "cpu_pct": cpu_pct,
        "cpu_by_kind": by_label,
        "measuring_cpu_pct": measuring_pct,
        "load": load,
    }


def idle_row(k: int, command: str, compose: bool, window: float = 10.0) -> Row:
    """CPU of ``k`` C4 cells that are up and matched but get no data: their simulators stay
    paused, repeating the waiting ``/clock`` (timers, ``/clock`` and diagnostics alone)."""
    mode = "composed" if compose else "process per node"
    res = cells_at(k, window, compose=compose, play=False)
    return Row(
        name=f"cells {k} x C4 idle ({mode})",
        values={"cpu_pct_one_core": res["cpu_pct"]}
        | {f"{n}_pct": v for n, v in sorted(res["cpu_by_kind"].items())},
        unit="% of one core",
        goal="report",
        met=None,
        command=command,
        note=f"{k} cells matched ({'yes' if res['ready'] else 'NO'}), simulators paused (each"
        f" repeats its waiting /clock at 25 Hz), {window:g} s window; load average"
        f" {res['load'][0]:.1f} at its start, {res['load'][1]:.1f} at its end",
    )


def _start_simulators(node: Any, ex: Any, namespaces: list[str], timeout: float = 30.0) -> bool:
    """Call every paused simulator's ``~/start``, one after the other (cells are not in step);
    True once each answered."""
    from std_srvs.srv import Trigger

    clients = [node.create_client(Trigger, f"{ns}/simulator/start") for ns in namespaces]
    try:
        if not spin_until(ex, lambda: all(c.service_is_ready() for c in clients), timeout):
            return False
        for c in clients:
            future = c.call_async(Trigger.Request())
            if not spin_until(ex, future.done, timeout):
                return False
        return True
    finally:
        for c in clients:
            node.destroy_client(c)


def _cpu_seconds() -> dict[tuple[int, float], tuple[str, float]]:
    """CPU seconds (user + system) of every process under this one, keyed by (pid, start),
    with what the process is (its pcrc executable)."""
    import psutil

    out: dict[tuple[int, float], tuple[str, float]] = {}
    for p in psutil.Process().children(recursive=True):
        try:
            t = p.cpu_times()
            cmd = p.cmdline()
            out[(p.pid, p.create_time())] = (_kind(cmd), t.user + t.system)
        except psutil.Error:
            continue
    return out


def _kind(cmd: list[str]) -> str:
    for c in cmd:
        base = c.rsplit("/", 1)[-1]
        if base.startswith("pcrc-"):
            return base
    return "other"


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks.scale --cells 8 [--compose] [--idle]``: only the cell rows, for
    the counts given (full-size window), printed as a Markdown table; ``--idle``: what the
    cells spend with their simulators paused instead."""
    import argparse
    import shlex
    import sys

    from benchmarks.table import Table

    ap = argparse.ArgumentParser(prog="python -m benchmarks.scale", description=main.__doc__)
    ap.add_argument("--cells", type=int, nargs="+", required=True, help="cell counts to run")
    ap.add_argument("--compose", action="store_true", help="composed cells (default: per node)")
    ap.add_argument(
        "--idle", action="store_true", help="simulators paused: the cells' CPU without data"
    )
    args = ap.parse_args(argv)
    command = "python -m benchmarks.scale " + shlex.join(sys.argv[1:] if argv is None else argv)
    table = Table(command=command)
    if args.idle:
        table.add([idle_row(k, command, args.compose) for k in args.cells])
    else:
        table.add(cells(Level.FULL, command, compose=args.compose, counts=tuple(args.cells)))
    print(table.markdown())
    for r in table.rows:
        print(f"{r.name}: {r.note}")
    print(f"load average at the end: {os.getloadavg()}")
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()

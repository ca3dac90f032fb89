"""End-to-end latency: an observation (``pcrc/signals``) to the authority message reflecting it,
through the real tracker, aggregator and arbiter processes.

The probe (driver + listener) runs in this process, or in a child process (``python -m
benchmarks.e2e probe``) when it must sit in another network namespace. Samples are stamped on
the tick grid ahead of the clock, so each one completes its tick at once (the tracker's
watermark): the figure has no tick wait in it, it is the chain's own latency.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from benchmarks.dds import Procs, context, holds, logs_dir, ros_env, spin_until
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["node_commands", "probe", "run"]

NAME = "e2e"
GOAL_P99_MS = 10.0
_STEP = 100_000_000


def _case() -> str:
    from pcrc_nodes.launch.cell import ROOT

    return str(ROOT / "config" / "anbot_role_change.yaml")


def node_commands(prefix: Sequence[str] = ()) -> list[tuple[str, list[str]]]:
    """The three model nodes of the C4 cell (no namespace, wall clock, no switch)."""
    from pcrc_nodes.launch.cell import find_executable

    def exe(name: str) -> str:
        return find_executable(name) or name

    # the probe's stamps run ahead of the wall clock (0.1 s a sample, sent back to back)
    common = [
        "-p",
        f"case_study:={_case()}",
        "-p",
        "use_sim_time:=false",
        "-p",
        "future_tolerance:=60.0",
    ]
    return [
        (
            "tracker_a",
            [
                *prefix,
                exe("pcrc-tracker"),
                "--ros-args",
                "-r",
                "__node:=tracker_a",
                *common,
                "-p",
                "component:=a",
            ],
        ),
        (
            "aggregator",
            [*prefix, exe("pcrc-aggregator"), "--ros-args", "-r", "__node:=aggregator", *common],
        ),
        (
            "arbiter",
            [
                *prefix,
                exe("pcrc-arbiter"),
                "--ros-args",
                "-r",
                "__node:=arbiter",
                *common,
                "-p",
                "require_switch:=false",
            ],
        ),
    ]


def probe(n: int, ready_timeout: float = 60.0) -> dict[str, Any]:
    """Drive ``n`` observations one at a time; latencies (ms) to control value and authority."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_msgs_py.values import NamedValues, stamp_to_ns, to_named_values
    from pcrc_nodes.launch.ready import ChainReadiness

    domain = int(os.environ["ROS_DOMAIN_ID"])
    with context(domain) as ctx:
        ex = SingleThreadedExecutor(context=ctx)
        node = Node("bench_e2e_probe", context=ctx)
        ex.add_node(node)
        pub = node.create_publisher(
            JointState, topic("pcrc/signals").name, qos_profile(topic("pcrc/signals").qos)
        )
        auth: dict[int, int] = {}
        cv: dict[int, int] = {}

        def on_auth(m: Any) -> None:
            auth.setdefault(stamp_to_ns(m.header.stamp), time.perf_counter_ns())

        def on_cv(m: Any) -> None:
            cv.setdefault(stamp_to_ns(m.header.stamp), time.perf_counter_ns())

        node.create_subscription(
            DiagnosticArray,
            topic("pcrc/authority").name,
            on_auth,
            qos_profile(topic("pcrc/authority").qos),
        )
        node.create_subscription(
            JointState,
            topic("pcrc/control_value").name,
            on_cv,
            qos_profile(topic("pcrc/control_value").qos),
        )
        readiness = ChainReadiness(node, "", 1)
        t_ready = time.monotonic()
        ok = spin_until(
            ex,
            lambda: (
                readiness.ready()
                and pub.get_subscription_count() > 0
                and node.count_publishers(topic("pcrc/authority").name) > 0
            ),
            ready_timeout,
        )
        ready_s = time.monotonic() - t_ready
        lat_auth: list[float] = []
        lat_cv: list[float] = []
        lost = 0
        sends: dict[int, int] = {}
        if ok:
            base = (time.time_ns() // _STEP + 5) * _STEP
            warm = 20
            for k in range(warm + n):
                stamp = base + k * _STEP
                msg = to_named_values(
                    NamedValues(stamp, ("path_error", "bm", "bb"), (0.01, 1.0, 1.0))
                )
                t0 = time.perf_counter_ns()
                pub.publish(msg)
                got = spin_until(ex, holds(auth, stamp), 2.0)
                if k < warm:
                    continue
                sends[stamp] = t0
                if not got:
                    lost += 1
                    continue
                lat_auth.append((auth[stamp] - t0) / 1e6)
            # control values are best effort and may be handled after the authority message
            spin_until(ex, lambda: all(s in cv for s in sends), 1.0)
            lat_cv = [(cv[s] - t0) / 1e6 for s, t0 in sends.items() if s in cv]
        ex.shutdown()
        node.destroy_node()
    return {"ready": ok, "ready_s": ready_s, "auth_ms": lat_auth, "cv_ms": lat_cv, "lost": lost}


def measure(n: int, logs: Path, transports: str | None = None) -> dict[str, Any]:
    """Start the nodes on this host (own domain, localhost discovery), probe, stop them."""
    extra = {"FASTDDS_BUILTIN_TRANSPORTS": transports} if transports else {}
    with ros_env(**extra), Procs(logs) as procs:
        for name, cmd in node_commands():
            procs.start(name, cmd)
        out = probe(n)
        out["dead"] = procs.dead()
    return out


def run(level: Level, command: str) -> list[Row]:
    """E2E on one host, cross-process (default transports: shared memory on one host)."""
    n = pick(level, 20, 150, 400)
    logs = logs_dir("pcrc-bench-e2e-")
    res = measure(n, logs)
    return [e2e_row("e2e signals->authority (1 host)", res, n, command, "separate processes")]


def e2e_row(name: str, res: dict[str, Any], n: int, command: str, how: str) -> Row:
    a50, a99 = percentiles(res["auth_ms"])
    c50, c99 = percentiles(res["cv_ms"])
    return Row(
        name=name,
        values={
            "p50_ms": a50,
            "p99_ms": a99,
            "control_value_p50_ms": c50,
            "control_value_p99_ms": c99,
            "tick_wait_ms": 0.0,
            "lost": float(res["lost"]),
            "n": float(len(res["auth_ms"])),
        },
        unit="ms",
        goal=f"p99 < {GOAL_P99_MS} ms beyond the tick wait",
        met=bool(res["ready"]) and a99 < GOAL_P99_MS and len(res["auth_ms"]) >= 0.9 * n,
        command=command,
        note=f"{how}: probe publish -> authority received (tracker, aggregator, arbiter"
        f" processes); ready {'yes' if res['ready'] else 'NO'} after {res['ready_s']:.1f} s;"
        f" dead: {res.get('dead') or 'none'}",
    )


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m benchmarks.e2e probe --n N --out FILE``: the probe alone (used inside a
    network namespace by the two-host benchmark)."""
    ap = argparse.ArgumentParser(prog="python -m benchmarks.e2e")
    ap.add_argument("what", choices=["probe"])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--ready-timeout", type=float, default=60.0)
    a = ap.parse_args(argv)
    res = probe(a.n, a.ready_timeout)
    a.out.write_text(json.dumps(res), encoding="utf-8")
    return 0 if res["ready"] else 1


if __name__ == "__main__":
    sys.exit(main())

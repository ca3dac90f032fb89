"""Two hosts: the probe (the simulator's side) in one network namespace, the model nodes in
another, joined by a veth pair the benchmark makes and removes. Both sides use UDPv4 only
(shared memory would bypass the link), and the one-host figure is measured the same way.

The addresses are a /30 of a private range on the veth pair only; the pair joins the two
namespaces this benchmark created and nothing else, so no packet leaves them.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from contextlib import suppress
from pathlib import Path
from typing import Any

from benchmarks.dds import Procs, claim_domain, logs_dir
from benchmarks.e2e import e2e_row, measure, node_commands
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["run"]

NAME = "netns"
_ADDR_A, _ADDR_B = "10.213.7.1", "10.213.7.2"


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20, check=False)


def _setup(a: str, b: str, va: str, vb: str) -> str | None:
    """Make the namespaces and the link; an error message if not permitted."""
    steps = [
        ("netns", "add", a),
        ("netns", "add", b),
        ("link", "add", va, "type", "veth", "peer", "name", vb),
        ("link", "set", va, "netns", a),
        ("link", "set", vb, "netns", b),
        ("-n", a, "addr", "add", f"{_ADDR_A}/30", "dev", va),
        ("-n", b, "addr", "add", f"{_ADDR_B}/30", "dev", vb),
        ("-n", a, "link", "set", "lo", "up"),
        ("-n", b, "link", "set", "lo", "up"),
        ("-n", a, "link", "set", va, "up", "multicast", "on"),
        ("-n", b, "link", "set", vb, "up", "multicast", "on"),
        ("-n", a, "route", "add", "224.0.0.0/4", "dev", va),
        ("-n", b, "route", "add", "224.0.0.0/4", "dev", vb),
    ]
    for s in steps:
        r = _ip(*s)
        if r.returncode != 0:
            return f"`ip {' '.join(s)}` failed: {r.stderr.strip()}"
    if shutil.which("ping") is None:
        return None  # the probe's discovery is the link test then
    ping = subprocess.run(
        ["ip", "netns", "exec", a, "ping", "-c", "1", "-W", "2", _ADDR_B],
        capture_output=True,
        text=True,
        timeout=10,
        check=False,
    )
    if ping.returncode != 0:
        return f"no link between the namespaces: {ping.stdout.strip()} {ping.stderr.strip()}"
    return None


def _teardown(a: str, b: str) -> None:
    for ns in (a, b):
        _ip("netns", "del", ns)  # removes the veth end inside it, and so the pair


def run(level: Level, command: str) -> list[Row]:
    """Added latency of two hosts (namespaces over veth, UDPv4) over one host (UDPv4)."""
    rounds = pick(level, 1, 1, 2)  # alternate one host / two hosts so noise hits both
    n = pick(level, 20, 120, 150)
    logs = logs_dir("pcrc-bench-netns-")
    tag = f"{os.getpid() % 100000}"
    a, b = f"pcrcA{tag}", f"pcrcB{tag}"
    va, vb = f"pva{tag}", f"pvb{tag}"
    one: dict[str, Any] = {}
    two: dict[str, Any] | None = None
    err: str | None
    try:
        err = _setup(a, b, va, vb)
        for r in range(rounds):
            _pool(one, measure(n, logs / f"one{r}", transports="UDPv4"))
            if err is None:
                two = _pool(two or {}, _two_hosts(a, b, n, logs / f"two{r}"))
    finally:
        _teardown(a, b)
    n *= rounds
    left = _ip("netns", "list").stdout
    cleaned = a not in left and b not in left
    rows = [e2e_row("e2e 1 host, UDPv4 only", one, n, command, "separate processes, one host")]
    if two is None:
        rows.append(
            Row(
                name="e2e 2 hosts (netns + veth)",
                values={"skipped": 1.0},
                unit="ms",
                goal="report added latency",
                met=None,
                command=command,
                note=f"skipped: {err}",
            )
        )
        return rows
    r2 = e2e_row(
        "e2e 2 hosts (netns + veth)", two, n, command, "probe in netns A, nodes in netns B"
    )
    o50, o99 = percentiles(one["auth_ms"])
    t50, t99 = percentiles(two["auth_ms"])
    r2.values |= {"added_p50_ms": t50 - o50, "added_p99_ms": t99 - o99}
    r2.goal = "report added latency (p99 still < 10 ms)"
    r2.note += f"; namespaces cleaned up: {'yes' if cleaned else 'NO'}"
    rows.append(r2)
    return rows


def _pool(into: dict[str, Any], res: dict[str, Any]) -> dict[str, Any]:
    """Merge one round's probe result into the pooled one."""
    if not into:
        into.update(res)
        return into
    into["ready"] = bool(into["ready"]) and bool(res["ready"])
    into["ready_s"] = max(float(into["ready_s"]), float(res["ready_s"]))
    for k in ("auth_ms", "cv_ms"):
        into[k] = list(into[k]) + list(res[k])
    into["lost"] = int(into["lost"]) + int(res["lost"])
    into["dead"] = list(into.get("dead") or []) + list(res.get("dead") or [])
    return into


def _two_hosts(a: str, b: str, n: int, logs: Path) -> dict[str, Any]:
    out = logs / "probe.json"
    logs.mkdir(parents=True, exist_ok=True)
    with claim_domain() as domain:
        base = dict(os.environ)
        for k in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS"):
            base.pop(k, None)
        common = {
            "ROS_DOMAIN_ID": str(domain),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
            "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",
        }
        env_a = base | common | {"ROS_STATIC_PEERS": _ADDR_B}
        env_b = base | common | {"ROS_STATIC_PEERS": _ADDR_A}
        with Procs(logs) as procs:
            for name, cmd in node_commands(("ip", "netns", "exec", b)):
                procs.start(name, cmd, env_b)
            probe_cmd = ["ip", "netns", "exec", a, sys.executable, "-m", "benchmarks.e2e"]
            probe_cmd += ["probe", "--n", str(n), "--out", str(out), "--ready-timeout", "60"]
            procs.start("probe", probe_cmd, env_a | {"PYTHONPATH": _root()})
            _, p = procs.procs[-1]
            with suppress(subprocess.TimeoutExpired):
                p.wait(timeout=300)
            dead = [d for d in procs.dead() if d != "probe"]
    if not out.exists():
        log = (logs / "probe.log").read_text(encoding="utf-8", errors="replace")[-500:]
        return {
            "ready": False,
            "ready_s": 0.0,
            "auth_ms": [],
            "cv_ms": [],
            "lost": n,
            "dead": [log],
        }
    res: dict[str, Any] = json.loads(out.read_text(encoding="utf-8"))
    res["dead"] = dead
    return res


def _root() -> str:
    return str(Path(__file__).resolve().parents[1])

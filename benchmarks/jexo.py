"""The Jexo exoskeleton cell (extension): from a grip reaction's onset in the data to the mux's
output changing, live (the shipped cell ``jexo_assist``, all ten nodes as processes: simulator,
grip publisher, orientation, reaction, two trackers, aggregator, arbiter, assist rules, mux; a
seeded ``mixed`` session at real rate, started once every writer has matched its readers).

For every handover the rules publish (reasons A2 / A3 on ``pcrc/authority``), this process
records when it received the F_H sample stamped at the detected event's onset (the earlier of
the grip and F_H onsets, from ``grip/reaction``) and the first all-zero message (the mux's
stop) on ``jexo/guidance`` after the F_H sample of the handover tick. *onset -> mux* is the
difference: it holds the detector's wait for the data (the decision comes 0.5 s after the grip
onset by design) plus the pipeline; *tick -> mux* is the pipeline alone (rules, authority
transit, mux, stop transit). Both are wall time on this machine, measured within one run.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any, NamedTuple

from benchmarks.dds import context, ros_env, spin_until
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["run"]

NAME = "jexo"
GOAL_ONSET_P99_S = 1.0  # the detector decides 0.5 s after the grip onset; F_H may lead by 0.35
GOAL_TICK_P99_MS = 50.0
_S = 1e-9


class _Truth(NamedTuple):
    t: float
    kind: Any


def _session(
    ctx: Any, domain: int, duration: float, seed: int
) -> tuple[list[float], list[float], list[Any], list[Any]]:
    import os

    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from pcrc_msgs_py.authority import from_diagnostic_array
    from pcrc_msgs_py.contract import QosKind, qos_profile, topic
    from pcrc_msgs_py.grip import reaction_from_msg
    from pcrc_msgs_py.values import stamp_to_ns
    from pcrc_nodes.bags.jexo import start_when_matched
    from pcrc_nodes.launch.cell import load_cell
    from pcrc_nodes.launch.supervisor import Supervisor

    cell, path = load_cell("jexo_assist")
    sim = {"scenario": "mixed", "seed": seed, "duration": duration, "rate": 1.0}
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, **sim, "start_paused": True}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes, "namespace": ""})
    node = Node("bench_jexo", context=ctx)  # its subscriptions count as readers below
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    wrench_rx: dict[int, float] = {}  # stamp -> wall arrival
    out_rx: list[tuple[float, bool]] = []  # (wall arrival, is a stop)
    auth: list[Any] = []
    react: list[Any] = []

    def on_wrench(m: WrenchStamped) -> None:
        wrench_rx[stamp_to_ns(m.header.stamp)] = time.monotonic()

    def on_out(m: Float64MultiArray) -> None:
        out_rx.append((time.monotonic(), all(x == 0.0 for x in m.data)))

    node.create_subscription(
        WrenchStamped, "handlebar/wrench", on_wrench, qos_profile(topic("handlebar/wrench").qos)
    )
    node.create_subscription(
        Float64MultiArray, "jexo/guidance", on_out, qos_profile(QosKind.SENSOR)
    )
    node.create_subscription(
        DiagnosticArray, "pcrc/authority", auth.append, qos_profile(topic("pcrc/authority").qos)
    )
    node.create_subscription(
        JointState, "grip/reaction", react.append, qos_profile(topic("grip/reaction").qos)
    )
    truth: list[Any] = []
    node.create_subscription(
        JointState, "jexo/sim/injected", truth.append, qos_profile(topic("jexo/sim/injected").qos)
    )
    env = dict(os.environ) | {"ROS_DOMAIN_ID": str(domain)}
    n_steps = round(duration / 0.01)
    with tempfile.TemporaryDirectory() as tmp:
        sup = Supervisor(cell, path.parent, Path(tmp), env=env)
        sup.start()
        try:
            listening = {"handlebar/wrench", "pcrc/authority", "grip/reaction", "jexo/sim/injected"}
            start_when_matched(sup, Path(tmp), listening)
            spin_until(ex, lambda: len(wrench_rx) >= n_steps, duration * 2 + 60.0)
        finally:
            sup.stop()
            ex.shutdown()
            node.destroy_node()
    events = [reaction_from_msg(r) for r in react]
    stamps = sorted(wrench_rx)
    onset_lat: list[float] = []
    tick_lat: list[float] = []
    for a in (from_diagnostic_array(x) for x in auth):
        if not a.reason.startswith(("A2", "A3")) or a.stamp_ns not in wrench_rx:
            continue
        tick_wall = wrench_rx[a.stamp_ns]
        stop = next((w for w, z in out_rx if z and w >= tick_wall), None)
        before = [e for e in events if e.stamp_ns <= a.stamp_ns]
        if stop is None or not before:
            continue
        e = before[-1]
        t_on = e.stamp_ns + (min(0.0, e.lead_s) * 1e9 if e.lead_s is not None else 0.0)
        s_on = next((s for s in stamps if s >= t_on), None)
        if s_on is None:
            continue
        onset_lat.append(stop - wrench_rx[s_on])
        tick_lat.append((stop - tick_wall) * 1e3)
    return onset_lat, tick_lat, events, [reaction_from_msg(r) for r in truth]


def _live_scores(events: list[Any], injected: list[Any]) -> dict[str, float]:
    """Precision and recall per kind of the live detections against the injected events (the
    simulator's ``jexo/sim/injected``: disturbances are injected only while it actuates)."""
    from pcrc_nodes.core.jexo.events import EventKind

    truth = [_Truth(r.stamp_ns * _S, EventKind(r.kind)) for r in injected]
    det = [(e.stamp_ns * _S + min(0.0, e.lead_s or 0.0), e.kind) for e in events]
    used = [False] * len(det)
    correct = {k.value: 0 for k in EventKind}
    n_true = {k.value: 0 for k in EventKind}
    for te in truth:
        n_true[te.kind.value] += 1
        best, best_d = -1, float("inf")
        for j, (t, _) in enumerate(det):
            d = t - te.t
            if not used[j] and -0.3 <= d <= 0.8 and abs(d) < best_d:
                best, best_d = j, abs(d)
        if best >= 0:
            used[best] = True
            correct[te.kind.value] += int(det[best][1] == te.kind.value)
    out: dict[str, float] = {}
    for k, short in ((EventKind.UNEXPECTED.value, "u"), (EventKind.HUMAN.value, "h")):
        n_as = sum(1 for _, kind in det if kind == k)
        out[f"n_{short}"] = float(n_true[k])
        if n_as:  # a ratio only where it is defined (the table holds finite values)
            out[f"precision_{short}"] = correct[k] / n_as
        if n_true[k]:
            out[f"recall_{short}"] = correct[k] / n_true[k]
    return out


def run(level: Level, command: str) -> list[Row]:
    """One live session; rows for onset -> mux and tick -> mux."""
    duration = pick(level, 20.0, 40.0, 450.0)
    # the smoke session's 20 s of seed 31 hold one disturbance and one path change, and only
    # one handover was timed (n 1): one missed detection under load left none (p50 nan).
    # Seed 7's 20 s hold two path changes (both timed, n 2, in a quiet run); the quick and
    # full runs keep seed 31.
    seed = pick(level, 7, 31, 31)
    with ros_env() as domain, context(domain) as ctx:
        onset, tick, events, injected = _session(ctx, domain, duration, seed=seed)
    scores = _live_scores(events, injected)
    o50, o99 = percentiles(onset)
    t50, t99 = percentiles(tick)
    return [
        Row(
            name="jexo: reaction onset in the data -> mux output stop",
            values={"p50_s": o50, "p99_s": o99, "n": float(len(onset))},
            unit="s",
            goal=f"p99 < {GOAL_ONSET_P99_S:.1f} s",
            met=bool(onset) and o99 < GOAL_ONSET_P99_S,
            command=command,
            note=f"live cell jexo_assist, mixed seed {seed}, {duration:.0f} s at real rate; includes"
            " the detector's 0.5 s decision wait",
        ),
        Row(
            name="jexo: handover tick -> mux output stop",
            values={"p50_ms": t50, "p99_ms": t99, "n": float(len(tick))},
            unit="ms",
            goal=f"p99 < {GOAL_TICK_P99_MS:.0f} ms",
            met=bool(tick) and t99 < GOAL_TICK_P99_MS,
            command=command,
            note="rules -> pcrc/authority -> pcrc-mux -> its stop, received here",
        ),
        Row(
            name="jexo: live detection precision / recall per kind",
            values=scores,
            unit="ratio, events",
            goal="report (20+ events per kind at the full level)",
            met=None,
            command=command,
            note="grip/reaction of the live cell against the injected events of the same seeded"
            " session (matched within -0.3..+0.8 s); u = unexpected, h = human-started",
        ),
    ]

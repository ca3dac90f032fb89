"""Per-hop latency of the tracker, aggregator and arbiter nodes against a bare rclpy hop.

Everything runs in this one process, one executor: a driver publishes a JointState, the node
under test (the real node class) handles it and publishes its output. A node's hop is the
time from the driver's ``publish`` to the node's own ``publish`` call (one DDS transit plus
decode, model and encode); the bare hop is the time from ``publish`` to a plain subscriber's
callback on the same message type and QoS (one DDS transit). Messages go one at a time
(ping-pong), so no queueing inflates either figure. Rounds of bare and node hops alternate so
machine noise hits both alike.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from benchmarks.dds import context, grown, ros_env, spin_until
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["run"]

NAME = "hops"
GOAL_RATIO = 1.5
_NS = 1_000_000_000


class _Timed:
    """A publisher stand-in that notes when the node publishes, then publishes."""

    def __init__(self, pub: Any, box: list[int]) -> None:
        self.pub = pub
        self.box = box

    def publish(self, msg: Any) -> None:
        self.box.append(time.perf_counter_ns())
        self.pub.publish(msg)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.pub, name)


def _case() -> str:
    from pcrc_nodes.launch.cell import ROOT

    return str(ROOT / "config" / "anbot_role_change.yaml")


def run(level: Level, command: str) -> list[Row]:
    """Measure bare, tracker, aggregator and arbiter hops (in-process)."""
    n = pick(level, 30, 150, 450)  # stamps advance 0.1 s a sample: stay within future_tolerance
    rounds = 3
    with ros_env() as domain, context(domain) as ctx:
        return _run(ctx, n, rounds, command)


def _run(ctx: Any, n: int, rounds: int, command: str) -> list[Row]:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.logging import LoggingSeverity
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState

    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_msgs_py.values import NamedValues, to_named_values
    from pcrc_nodes.nodes.aggregator_node import AggregatorNode
    from pcrc_nodes.nodes.arbiter_node import ArbiterNode
    from pcrc_nodes.nodes.tracker_node import TrackerNode

    ex = SingleThreadedExecutor(context=ctx)
    drv = Node("bench_driver", context=ctx)
    ex.add_node(drv)
    q = qos_profile(topic("pcrc/signals").qos)
    pubs = {
        t: drv.create_publisher(JointState, topic(t).name, qos_profile(topic(t).qos))
        for t in ("pcrc/signals", "pcrc/performance", "pcrc/confidence")
    }
    bare_pub = drv.create_publisher(JointState, "bench/bare", q)
    bare_box: list[int] = []
    drv.create_subscription(
        JointState, "bench/bare", lambda _m: bare_box.append(time.perf_counter_ns()), q
    )
    step = 100_000_000  # t_step 0.1 s of the C4 case study
    case = _case()
    clock_ns = time.time_ns

    def payload(kind: str, stamp: int) -> Any:
        if kind == "pcrc/signals":
            nv = NamedValues(stamp, ("path_error", "bm", "bb"), (0.01, 1.0, 1.0))
        elif kind == "pcrc/performance":
            nv = NamedValues(stamp, ("a",), (0.9,), (0.0,), (1.0,))
        else:
            nv = NamedValues(stamp, ("C", "phi.a"), (0.9, 0.9))
        return to_named_values(nv)

    def pingpong(pub: Any, make: Callable[[int], Any], box: list[int], count: int) -> list[float]:
        out: list[float] = []
        for k in range(count):
            msg = make(k)
            before = len(box)
            t0 = time.perf_counter_ns()
            pub.publish(msg)
            if spin_until(ex, grown(box, before), 2.0):
                out.append((box[before] - t0) / 1e6)
        return out

    def wait_matched(pub: Any) -> None:
        spin_until(ex, lambda: pub.get_subscription_count() > 0, 10.0)
        spin_until(ex, lambda: False, 0.3)  # let discovery settle (bounded)

    wait_matched(bare_pub)
    bare: list[float] = []
    hops: dict[str, list[float]] = {"tracker": [], "aggregator": [], "arbiter": []}
    arbiter_auth: list[float] = []

    def make_node(which: str) -> tuple[Any, list[int], list[int] | None]:
        box: list[int] = []
        extra: list[int] | None = None
        params = [
            Parameter("case_study", value=case),
            Parameter("use_sim_time", value=False),
            Parameter("future_tolerance", value=60.0),  # the stamps run ahead of the clock
        ]
        if which == "tracker":
            node: Any = TrackerNode(
                context=ctx,
                parameter_overrides=[*params, Parameter("component", value="a")],
            )
            node.pub = _Timed(node.pub, box)
        elif which == "aggregator":
            node = AggregatorNode(context=ctx, parameter_overrides=params)
            node.pub = _Timed(node.pub, box)
        else:
            node = ArbiterNode(
                context=ctx,
                parameter_overrides=[*params, Parameter("require_switch", value=False)],
            )
            node.pub_cv = _Timed(node.pub_cv, box)
            extra = []
            node.pub_auth = _Timed(node.pub_auth, extra)
        node.get_logger().set_level(LoggingSeverity.WARN)  # no role-change chatter
        ex.add_node(node)
        return node, box, extra

    kinds = {
        "tracker": "pcrc/signals",
        "aggregator": "pcrc/performance",
        "arbiter": "pcrc/confidence",
    }
    callbacks = {
        "tracker": "_on_signals",
        "aggregator": "_on_performance",
        "arbiter": "_on_confidence",
    }
    beside: dict[str, list[float]] = {w: [] for w in kinds}
    work: dict[str, list[float]] = {w: [] for w in kinds}
    per_round = max(1, n // rounds)
    for _ in range(rounds):
        bare += pingpong(bare_pub, lambda k: payload("pcrc/signals", k), bare_box, per_round)
        for which, kind in kinds.items():
            node, box, extra = make_node(which)
            wait_matched(pubs[kind])
            # every node is new, so stamps start near the wall clock each round (within the
            # nodes' future_tolerance of 60 s for the whole round)
            base = (clock_ns() // step + 5) * step
            if which == "arbiter" and extra is not None:
                t_before = len(extra)
                sends: list[int] = []

                def make(
                    k: int, base: int = base, kind: str = kind, sends: list[int] = sends
                ) -> Any:
                    sends.append(time.perf_counter_ns())
                    return payload(kind, base + k * step)

                hops[which] += pingpong(pubs[kind], make, box, per_round)
                auth = extra[t_before:]
                # authority follows control value in the same callback (start-up one dropped)
                arbiter_auth += [
                    (a - s) / 1e6 for a, s in zip(auth[-len(sends) :], sends, strict=False)
                ]
            else:

                def shifted(k: int, base: int = base, kind: str = kind) -> Any:
                    return payload(kind, base + k * step)

                hops[which] += pingpong(pubs[kind], shifted, box, per_round)
            # the bare hop again with this node idle in the executor: what the Python executor
            # spends per wake on one more node's entities, whatever the node does
            beside[which] += pingpong(
                bare_pub, lambda k: payload("pcrc/signals", k), bare_box, per_round
            )
            # the node's own work per message: its subscription callback called directly
            # (decode, core, encode and publish), no DDS transit, no executor
            callback = getattr(node, callbacks[which])
            later = base + (per_round + 10) * step
            for k in range(per_round):
                msg = payload(kind, later + k * step)
                t0 = time.perf_counter_ns()
                callback(msg)
                work[which].append((time.perf_counter_ns() - t0) / 1e3)
            ex.remove_node(node)
            node.destroy_node()
        bare += pingpong(bare_pub, lambda k: payload("pcrc/signals", k), bare_box, per_round)
    ex.shutdown()
    drv.destroy_node()

    b50, b99 = percentiles(bare)
    rows = [
        Row(
            name="hop bare rclpy (JointState)",
            values={"p50_ms": b50, "p99_ms": b99, "n": float(len(bare))},
            unit="ms",
            goal="baseline",
            met=None,
            command=command,
            note="in-process, one executor: publish -> subscriber callback",
        )
    ]
    for which, lat in hops.items():
        p50, p99 = percentiles(lat)
        ratio = p50 / b50
        vals = {
            "p50_ms": p50,
            "p99_ms": p99,
            "ratio_p50": ratio,
            "ratio_p99": p99 / b99,
            "added_p50_ms": p50 - b50,
            "n": float(len(lat)),
        }
        s50, _ = percentiles(beside[which])
        w50, w99 = percentiles(work[which])
        vals |= {
            "bare_beside_node_p50_ms": s50,
            "ratio_p50_beside": p50 / s50,
            "callback_p50_us": w50,
            "callback_p99_us": w99,
        }
        note = f"in-process, one executor: driver publish -> {which} publish"
        if which == "arbiter":
            a50, a99 = percentiles(arbiter_auth)
            vals |= {"authority_p50_ms": a50, "authority_p99_ms": a99}
            note += " (control_value; authority_* = to the authority publish)"
        note += (
            "; bare_beside_node = the bare hop with this node idle in the executor,"
            " callback_* = the node's callback alone (decode, core, encode, publish)"
        )
        rows.append(
            Row(
                name=f"hop {which}",
                values=vals,
                unit="ms / x bare",
                goal=f"ratio_p50 <= {GOAL_RATIO}",
                met=ratio <= GOAL_RATIO and len(lat) >= 0.9 * n,
                command=command,
                note=note,
            )
        )
    return rows

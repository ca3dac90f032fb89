"""Per-hop latency of the tracker, aggregator and arbiter nodes against a bare rclpy hop.

Everything runs in this one process, in the executor the node processes spin in
(``make_executor``: the events executor unless ``PCRC_EXECUTOR`` says otherwise): a driver
publishes a JointState, the node under test (the real node class) handles it and publishes its
output. A node's hop is the time from the driver's ``publish`` to the node's own ``publish``
call (one DDS transit, the executor's dispatch, then decode, model and encode). The bare hop is
what the smallest relay does: its own rclpy node subscribed with the node's input QoS to the
same message (same sizes), whose callback publishes the message it received with the node's
output QoS; it is timed to that ``publish`` call the same way (the relay takes the message as
rclpy's typed subscription delivers it, a deserialized JointState; the pcrc nodes take their
JointState inputs raw and decode the CDR bytes themselves, see ``pcrc_msgs_py/cdr/joint_state.py``,
so that saving is theirs). The second baseline is the true floor of a Python node: a raw-bytes
relay, subscribed raw, publishing the bytes it received (no decode, no encode). Each node and its
two relays are in the executor beside the driver and measured in turn, one message each (bare,
raw, node, bare, raw, node, ...): messages go one at a time (ping-pong), so no queueing inflates
any figure, and the machine's drift and noise hit all alike.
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
#: a hop against the raw-bytes relay (issue 23's goal)
GOAL_RAW_RATIO = 1.2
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


def _raw(node: Any, key: str) -> bool:
    """Whether ``node`` subscribes contract topic ``key`` raw (serialized bytes)."""
    name = node.resolve_topic_name(key)
    return any(s.raw for s in node.subscriptions if s.topic_name == name)


def _case() -> str:
    from pcrc_nodes.launch.cell import ROOT

    return str(ROOT / "config" / "anbot_role_change.yaml")


def run(level: Level, command: str) -> list[Row]:
    """Measure bare, tracker, aggregator and arbiter hops (in-process)."""
    n = pick(level, 30, 150, 450)  # stamps advance 0.1 s a sample: stay within future_tolerance
    rounds = pick(level, 3, 3, 6)  # bare and node rounds alternate: noise hits both alike
    with ros_env() as domain, context(domain) as ctx:
        return _run(ctx, n, rounds, command)


def _run(ctx: Any, n: int, rounds: int, command: str) -> list[Row]:
    from rclpy.logging import LoggingSeverity
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState

    from pcrc_msgs_py.cdr.joint_state import encode_named_values
    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_msgs_py.values import NamedValues, to_named_values
    from pcrc_nodes.nodes.aggregator_node import AggregatorNode
    from pcrc_nodes.nodes.arbiter_node import ArbiterNode
    from pcrc_nodes.nodes.common import make_executor
    from pcrc_nodes.nodes.tracker_node import TrackerNode

    # the executor the node processes and containers spin in (events unless PCRC_EXECUTOR)
    ex = make_executor(ctx)
    drv = Node("bench_driver", context=ctx)
    ex.add_node(drv)
    kinds = {
        "tracker": ("pcrc/signals", "pcrc/performance"),
        "aggregator": ("pcrc/performance", "pcrc/confidence"),
        "arbiter": ("pcrc/confidence", "pcrc/control_value"),
    }
    pubs = {
        k: drv.create_publisher(JointState, topic(k).name, qos_profile(topic(k).qos))
        for k, _ in kinds.values()
    }
    # the bare hop's input, per hop: the same message type and QoS as the node's input
    bare_pubs = {
        which: drv.create_publisher(JointState, f"bench/bare_{which}/in", qos_profile(topic(k).qos))
        for which, (k, _) in kinds.items()
    }
    raw_pubs = {
        which: drv.create_publisher(JointState, f"bench/raw_{which}/in", qos_profile(topic(k).qos))
        for which, (k, _) in kinds.items()
    }
    step = 100_000_000  # t_step 0.1 s of the C4 case study
    case = _case()
    clock_ns = time.time_ns

    def values(kind: str, stamp: int) -> NamedValues:
        if kind == "pcrc/signals":
            nv = NamedValues(stamp, ("path_error", "bm", "bb"), (0.01, 1.0, 1.0))
        elif kind == "pcrc/performance":
            nv = NamedValues(stamp, ("a",), (0.9,), (0.0,), (1.0,))
        else:
            nv = NamedValues(stamp, ("C", "phi.a"), (0.9, 0.9))
        return nv

    def payload(kind: str, stamp: int) -> Any:
        return to_named_values(values(kind, stamp))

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

    def ping_one(pub: Any, msg: Any, box: list[int]) -> list[float]:
        return pingpong(pub, lambda _k: msg, box, 1)

    def wait_matched(pub: Any) -> None:
        spin_until(ex, lambda: pub.get_subscription_count() > 0, 10.0)
        spin_until(ex, lambda: False, 0.3)  # let discovery settle (bounded)

    def make_relay(which: str, raw: bool = False) -> tuple[Any, list[int]]:
        """The bare rclpy hop a relay node does: its own node, one subscription, one publisher
        (the node's input and output QoS); the callback notes the time and publishes the
        message it received, where a pcrc node decodes, computes and encodes. ``raw``: the
        subscription is raw and the callback publishes the bytes it received."""
        kind_in, kind_out = kinds[which]
        name = "raw" if raw else "bare"
        relay = Node(f"bench_{name}_{which}", context=ctx)
        box: list[int] = []
        out = relay.create_publisher(
            JointState, f"bench/{name}_{which}/out", qos_profile(topic(kind_out).qos)
        )

        def relay_cb(msg: Any) -> None:
            box.append(time.perf_counter_ns())
            out.publish(msg)

        relay.create_subscription(
            JointState,
            f"bench/{name}_{which}/in",
            relay_cb,
            qos_profile(topic(kind_in).qos),
            raw=raw,
        )
        ex.add_node(relay)
        return relay, box

    def drop(node: Any) -> None:
        # timers stopped and the node's queued events run while it still exists: the events
        # executor can dispatch a timer event queued before remove_node (the arbiter's 50 Hz
        # watchdog then published on a destroyed publisher: InvalidHandle, once in 13 runs today)
        for t in node.timers:
            t.cancel()
        ex.remove_node(node)
        spin_until(ex, lambda: False, 0.05)
        node.destroy_node()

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

    callbacks = {
        "tracker": "_on_signals",
        "aggregator": "_on_performance",
        "arbiter": "_on_confidence",
    }
    bare: dict[str, list[float]] = {w: [] for w in kinds}
    floor: dict[str, list[float]] = {w: [] for w in kinds}
    hops: dict[str, list[float]] = {w: [] for w in kinds}
    arbiter_auth: list[float] = []
    work: dict[str, list[float]] = {w: [] for w in kinds}
    per_round = max(1, n // rounds)
    for _ in range(rounds):
        for which, (kind, _out) in kinds.items():
            # the node and its bare relay side by side in the executor, measured message by
            # message in turn: bare, node, bare, node ... so drift and the machine's noise (a
            # DDS thread moved to the other core, a frequency change) hit both alike
            relay, relay_box = make_relay(which)
            raw_relay, raw_box = make_relay(which, raw=True)
            node, box, extra = make_node(which)
            wait_matched(bare_pubs[which])
            wait_matched(raw_pubs[which])
            wait_matched(pubs[kind])
            # every node is new, so stamps start near the wall clock each round (within the
            # nodes' future_tolerance of 60 s for the whole round)
            base = (clock_ns() // step + 5) * step
            bare_pub, node_pub = bare_pubs[which], pubs[kind]
            auth_before = len(extra) if extra is not None else 0
            sends: list[int] = []
            for k in range(per_round):
                bare[which] += ping_one(bare_pub, payload(kind, clock_ns()), relay_box)
                floor[which] += ping_one(raw_pubs[which], payload(kind, clock_ns()), raw_box)
                msg = payload(kind, base + k * step)
                sends.append(time.perf_counter_ns())
                hops[which] += ping_one(node_pub, msg, box)
            if extra is not None:
                # authority follows control value in the same callback (start-up one dropped)
                auth = extra[auth_before:]
                arbiter_auth += [
                    (a - t) / 1e6 for a, t in zip(auth[-len(sends) :], sends, strict=False)
                ]
            drop(relay)
            drop(raw_relay)
            # the node's own work per message: its subscription callback called directly
            # (decode, core, encode and publish), no DDS transit, no executor, given what its
            # subscription delivers (the serialized message on a raw subscription)
            callback = getattr(node, callbacks[which])
            raw = _raw(node, kind)
            later = base + (per_round + 10) * step
            for k in range(per_round):
                nv = values(kind, later + k * step)
                # the bytes a publisher puts on the wire (pinned by tests/msgs)
                wire = encode_named_values(nv) if raw else to_named_values(nv)
                t0 = time.perf_counter_ns()
                callback(wire)
                work[which].append((time.perf_counter_ns() - t0) / 1e3)
            drop(node)
    drop(drv)
    ex.shutdown()

    every_bare = [x for lat in bare.values() for x in lat]
    b50, b99 = percentiles(every_bare)
    rows = [
        Row(
            name="hop bare rclpy relay (JointState)",
            values={"p50_ms": b50, "p99_ms": b99, "n": float(len(every_bare))},
            unit="ms",
            goal="baseline",
            met=None,
            command=command,
            note=(
                f"in-process, {type(ex).__name__}: driver publish -> a bare relay node's"
                " publish of the message it received (each hop's input and output QoS)"
            ),
        )
    ]
    every_raw = [x for lat in floor.values() for x in lat]
    r50, r99 = percentiles(every_raw)
    rows.append(
        Row(
            name="hop raw-bytes relay (JointState)",
            values={"p50_ms": r50, "p99_ms": r99, "n": float(len(every_raw))},
            unit="ms",
            goal="baseline",
            met=None,
            command=command,
            note=(
                f"in-process, {type(ex).__name__}: driver publish -> a relay node's publish of"
                " the serialized bytes its raw subscription received: the floor of a Python node"
            ),
        )
    )
    for which, lat in hops.items():
        p50, p99 = percentiles(lat)
        m50, m99 = percentiles(bare[which])
        ratio = p50 / m50
        f50, f99 = percentiles(floor[which])
        raw_ratio = p50 / f50
        vals = {
            "p50_ms": p50,
            "p99_ms": p99,
            "bare_p50_ms": m50,
            "bare_p99_ms": m99,
            "ratio_p50": ratio,
            "ratio_p99": p99 / m99,
            "added_p50_ms": p50 - m50,
            "raw_p50_ms": f50,
            "raw_p99_ms": f99,
            "ratio_raw_p50": raw_ratio,
            "ratio_raw_p99": p99 / f99,
            "n": float(len(lat)),
        }
        w50, w99 = percentiles(work[which])
        vals |= {
            "callback_p50_us": w50,
            "callback_p99_us": w99,
        }
        note = f"in-process, one executor: driver publish -> {which} publish"
        if which == "arbiter":
            a50, a99 = percentiles(arbiter_auth)
            vals |= {"authority_p50_ms": a50, "authority_p99_ms": a99}
            note += " (control_value; authority_* = to the authority publish)"
        note += (
            "; bare_* = the bare relay of this hop's input (same type, QoS, sizes), in the"
            " executor beside the node and measured in turn with it, message by message;"
            " raw_* = the raw-bytes relay of this hop's input, measured in the same turns;"
            " callback_* = the node's callback alone (decode, core, encode, publish), given"
            " what its subscription takes (the serialized message: JointState inputs are"
            " subscribed raw and decoded from CDR)"
        )
        rows.append(
            Row(
                name=f"hop {which}",
                values=vals,
                unit="ms / x bare",
                goal=f"ratio_p50 <= {GOAL_RATIO}, ratio_raw_p50 <= {GOAL_RAW_RATIO}",
                met=ratio <= GOAL_RATIO and raw_ratio <= GOAL_RAW_RATIO and len(lat) >= 0.9 * n,
                command=command,
                note=note,
            )
        )
    return rows

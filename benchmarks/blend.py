"""Blend mode's hop against switch mode's, in the same run: the real ``MuxNode`` twice in one
process and executor (one in ``mode`` switch, one in ``mode`` blend at alpha 0.5), each fed by
this process as the arbiter (authority and robot share, 10 Hz) and the command sources.

*Switch hop*: the operator's publish -> the switch mux's publish of the forwarded command.
*Blend hop*: the planner's command is published and seen arrive (the blend core holds it,
unused), then the operator's publish -> the blend mux's publish of the blended command: one
command's transit plus the blend, as switch mode's is one transit plus the forward. Rounds
alternate; every wait is bounded.
"""

from __future__ import annotations

import time
from typing import Any

from benchmarks.dds import context, grown, ros_env, spin_until
from benchmarks.mux import SOURCE, Arbiter
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["run"]

NAME = "blend"
GOAL_RATIO = 1.1


def run(level: Level, command: str) -> list[Row]:
    """Both hops in one claimed domain."""
    n = pick(level, 60, 300, 1500)
    with ros_env() as domain, context(domain) as ctx:
        sw, bl = _hops(ctx, n)
    s50, s99 = percentiles(sw)
    b50, b99 = percentiles(bl)
    return [
        Row(
            name="hop mux blend vs switch (Float64MultiArray)",
            values={
                "switch_p50_ms": s50,
                "switch_p99_ms": s99,
                "blend_p50_ms": b50,
                "blend_p99_ms": b99,
                "ratio_p50": b50 / s50,
                "ratio_p99": b99 / s99,
                "n": float(min(len(sw), len(bl))),
            },
            unit="ms / x switch",
            goal=f"ratio_p50 <= {GOAL_RATIO}",
            met=b50 / s50 <= GOAL_RATIO and min(len(sw), len(bl)) >= 0.9 * n,
            command=command,
            note="in-process, one executor, same run: operator publish -> mux publish; blend at"
            " alpha 0.5 with the planner's command already held",
        )
    ]


class _Share:
    """Robot-share messages beside the authority (same seq and epoch as ``arb``'s)."""

    def __init__(self, node: Any, arb: Arbiter) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        from pcrc_msgs_py.contract import qos_profile, topic

        t = topic("pcrc/robot_share")
        self.pub = node.create_publisher(DiagnosticArray, t.name, qos_profile(t.qos))
        self.arb = arb

    def publish(self, alpha: float) -> None:
        from pcrc_msgs_py.share import ShareMsg, share_to_diagnostic_array

        a = self.arb
        a.publish()
        m = ShareMsg(time.time_ns(), a.seq, SOURCE, alpha, 1.0, a.who, a.epoch)
        self.pub.publish(share_to_diagnostic_array(m))


def _mux(ctx: Any, mode: str, prefix: str) -> Any:
    from rclpy.logging import LoggingSeverity
    from rclpy.parameter import Parameter

    from pcrc_nodes.nodes.mux_node import MuxNode

    params = {
        "msg_type": "float64_multi_array",
        "sources": ["operator", "planner"],
        "source_topics": [f"{prefix}/operator", f"{prefix}/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": f"{prefix}/out",
        "authority_source": SOURCE,
        "authority_timeout": 60.0,  # the verdicts stay fresh: no heartbeat during the hops
        "switch_hold": 0.0,
        "stop_size": 6,
        "use_sim_time": False,
        "mode": mode,
    }
    mux = MuxNode(
        context=ctx,
        parameter_overrides=[Parameter(k, value=v) for k, v in params.items()],
        namespace=f"/{prefix}_ns",
    )
    mux.get_logger().set_level(LoggingSeverity.WARN)
    return mux


def _hops(ctx: Any, n: int) -> tuple[list[float], list[float]]:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray

    from pcrc_msgs_py.contract import QosKind, qos_profile

    ex = SingleThreadedExecutor(context=ctx)
    drv = Node("bench_blend_hop", context=ctx)
    ex.add_node(drv)
    q = qos_profile(QosKind.SENSOR)
    muxes, boxes, pubs, shares = {}, {}, {}, {}
    for mode in ("switch", "blend"):
        # each mux in its own namespace: its pcrc/authority and pcrc/robot_share too
        ns_drv = Node(f"bench_blend_{mode}_arbiter", context=ctx, namespace=f"/{mode}_ns")
        ex.add_node(ns_drv)
        arb = Arbiter(ns_drv)
        arb.who = "HUMAN"
        shares[mode] = _Share(ns_drv, arb)
        pubs[mode] = {
            src: drv.create_publisher(Float64MultiArray, f"/{mode}_ns/{mode}/{src}", q)
            for src in ("operator", "planner")
        }
        mux = _mux(ctx, mode, mode)
        box: list[int] = []
        real = mux.pub

        class Timed:
            def __init__(self, real: Any, box: list[int]) -> None:
                self.real, self.box = real, box

            def publish(self, msg: Any) -> None:
                if msg.data[0] != 0.0:  # a forwarded or blended command, not a stop
                    self.box.append(time.perf_counter_ns())
                self.real.publish(msg)

        mux.pub = Timed(real, box)
        muxes[mode], boxes[mode] = mux, box
        ex.add_node(mux)
    try:

        def matched() -> bool:
            subs = [p.get_subscription_count() for m in pubs.values() for p in m.values()]
            subs.append(shares["blend"].pub.get_subscription_count())  # switch: no share
            return all(c > 0 for c in subs)

        if not spin_until(ex, matched, 10.0):
            raise RuntimeError("blend stage: publishers not matched within 10 s")
        shares["switch"].publish(0.0)
        shares["blend"].publish(0.5)

        def ready() -> bool:
            now = _steady()
            shared = muxes["blend"].shared
            return muxes["switch"].mux.valid_authority(now) is not None and (
                shared is not None and shared.alpha(now) == 0.5
            )

        if not spin_until(ex, ready, 5.0):
            raise RuntimeError("blend stage: the muxes never accepted authority and share")
        deadline = time.monotonic() + 60.0 + n * 0.02
        blend_core = muxes["blend"].shared.blend

        def hop(mode: str, k: int) -> float | None:
            box = boxes[mode]
            if mode == "blend":
                pubs[mode]["planner"].publish(Float64MultiArray(data=[2.0, float(k), 0, 0, 0, 0]))
                if not spin_until(ex, lambda: blend_core.has_new(1), 2.0):
                    return None
            before = len(box)
            msg = Float64MultiArray(data=[1.0, float(k), 0.0, 0.0, 0.0, 0.0])
            t0 = time.perf_counter_ns()
            pubs[mode]["operator"].publish(msg)
            if spin_until(ex, grown(box, before), 2.0):
                return (box[before] - t0) / 1e6
            return None

        res: dict[str, list[float]] = {"switch": [], "blend": []}
        for k in range(n):
            if time.monotonic() > deadline:
                break
            for mode in ("switch", "blend") if k % 2 == 0 else ("blend", "switch"):
                v = hop(mode, k)
                if v is not None:
                    res[mode].append(v)
    finally:
        for mux in muxes.values():
            ex.remove_node(mux)
            mux.destroy_node()
        ex.shutdown()
        drv.destroy_node()
    return res["switch"], res["blend"]


def _steady() -> int:
    from pcrc_nodes.nodes.common import steady_ns

    return steady_ns()

"""The command mux: authority change -> first forwarded command of the new source (live, the
``pcrc-mux`` process), and the mux's hop cost against a bare rclpy hop (in-process, same run).

*Switch latency.* This process plays the arbiter (authority messages with sequence and epoch,
10 Hz and at once on a change) and both command sources (``Float64MultiArray`` at 125 Hz); the
mux is its own process with ``switch_hold`` 0, so the figure is the mux's own reaction: the
authority's transit, the wait for the new source's next command (up to one command period)
and that command's two transits. With a hold, add ``switch_hold`` to it by design.

*Hop cost.* Driver publish -> the real ``MuxNode``'s publish of the forwarded command, against
publish -> a plain subscriber callback on the same type and QoS; ping-pong, rounds alternated.
Every stage has a deadline; nothing waits unbounded.
"""

from __future__ import annotations

import random
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.dds import Procs, context, grown, ros_env, spin_until
from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["Arbiter", "run"]

NAME = "mux"
RATE_HZ = 125.0
PERIOD_MS = 1000.0 / RATE_HZ
GOAL_SWITCH_P99_MS = PERIOD_MS + 5.0
GOAL_RATIO = 1.5
SOURCE = "/bench/arbiter"
_MS = 1_000_000
OPERATOR, PLANNER = 1.0, 2.0  # data[0] of each source's commands; a stop is all zeros


def run(level: Level, command: str) -> list[Row]:
    """Both stages in one claimed domain."""
    changes = pick(level, 6, 40, 200)
    hops = pick(level, 60, 300, 1500)
    with ros_env() as domain, context(domain) as ctx:
        switch, to_stop = _switch_latency(ctx, changes)
        ratio = _hop_cost(ctx, hops)
    s50, s99 = percentiles(switch)
    t50, t99 = percentiles(to_stop)
    b50, b99, m50, m99 = ratio
    return [
        Row(
            name="mux authority change -> first command of the new source",
            values={
                "p50_ms": s50,
                "p99_ms": s99,
                "stop_p50_ms": t50,
                "stop_p99_ms": t99,
                "n": float(len(switch)),
            },
            unit="ms",
            goal=f"p99 < {GOAL_SWITCH_P99_MS:.0f} ms (one 125 Hz period + 5 ms)",
            met=s99 < GOAL_SWITCH_P99_MS and len(switch) >= 0.9 * changes,
            command=command,
            note="live: pcrc-mux process, switch_hold 0, both sources at 125 Hz; stop_* ="
            " authority publish -> the switch's stop (authority transit + mux + stop transit)",
        ),
        Row(
            name="hop mux (Float64MultiArray)",
            values={
                "bare_p50_ms": b50,
                "bare_p99_ms": b99,
                "p50_ms": m50,
                "p99_ms": m99,
                "ratio_p50": m50 / b50,
                "ratio_p99": m99 / b99,
            },
            unit="ms / x bare",
            goal=f"ratio_p50 <= {GOAL_RATIO}",
            met=m50 / b50 <= GOAL_RATIO,
            command=command,
            note="in-process, one executor: source publish -> mux publish vs a bare hop",
        ),
    ]


class Arbiter:
    """Authority messages as the arbiter sends them: a sequence per epoch, 10 Hz + on change."""

    def __init__(self, node: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        from pcrc_msgs_py.contract import qos_profile, topic

        self.pub = node.create_publisher(
            DiagnosticArray, topic("pcrc/authority").name, qos_profile(topic("pcrc/authority").qos)
        )
        self.epoch = time.time_ns()
        self.seq = 0
        self.who = "ROBOT"
        self.sent_ns = 0

    def publish(self, who: str | None = None) -> int:
        from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array

        self.who = who or self.who
        self.seq += 1
        msg = to_diagnostic_array(
            AuthorityMsg(
                time.time_ns(), self.seq, SOURCE, self.who, 0.0, self.who, "bench", self.epoch
            )
        )
        self.sent_ns = time.perf_counter_ns()
        self.pub.publish(msg)
        return self.sent_ns

    def heartbeat(self) -> None:
        if time.perf_counter_ns() - self.sent_ns > 100 * _MS:
            self.publish()


def _mux_cmd(switch_hold: float, authority_timeout: float) -> list[str]:
    from pcrc_nodes.launch.cell import find_executable

    return [
        find_executable("pcrc-mux") or "pcrc-mux",
        "--ros-args",
        "-p", "msg_type:=float64_multi_array",
        "-p", "sources:=[operator,planner]",
        "-p", "source_topics:=[cmd/operator,cmd/planner]",
        "-p", "source_roles:=[HUMAN,ROBOT]",
        "-p", f"authority_source:={SOURCE}",
        "-p", f"switch_hold:={switch_hold}",
        "-p", f"authority_timeout:={authority_timeout}",
        "-p", "stop_size:=3",
        "-p", "use_sim_time:=false",
    ]  # fmt: skip


def _switch_latency(ctx: Any, changes: int) -> tuple[list[float], list[float]]:
    """Per change: authority publish -> first new-source command, and -> the switch's stop."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray

    from pcrc_nodes.nodes.mux_node import OUTPUT_QOS

    ex = SingleThreadedExecutor(context=ctx)
    node = Node("bench_mux_driver", context=ctx)
    ex.add_node(node)
    arb = Arbiter(node)
    pubs = {
        src: node.create_publisher(Float64MultiArray, f"cmd/{name}", OUTPUT_QOS)
        for src, name in ((OPERATOR, "operator"), (PLANNER, "planner"))
    }
    count = [0]

    def send() -> None:
        count[0] += 1
        for src, pub in pubs.items():
            pub.publish(Float64MultiArray(data=[src, float(count[0]), 0.0]))

    out: list[tuple[int, float]] = []

    def on_out(m: Float64MultiArray) -> None:
        out.append((time.perf_counter_ns(), m.data[0]))

    node.create_subscription(Float64MultiArray, "cmd_out", on_out, OUTPUT_QOS)
    node.create_timer(1.0 / RATE_HZ, send)
    rng = random.Random(10)
    lat: list[float] = []
    to_stop: list[float] = []
    with tempfile.TemporaryDirectory(prefix="pcrc_bench_mux_") as tmp, Procs(Path(tmp)) as procs:
        procs.start("mux", _mux_cmd(0.0, 0.5))
        # stage deadline 30 s: the mux matched all three of our publishers and forwards
        ok = spin_until(
            ex,
            lambda: (
                all(p.get_subscription_count() > 0 for p in pubs.values())
                and arb.pub.get_subscription_count() > 0
                and bool(out)
            ),
            30.0,
        )
        if not ok:
            raise RuntimeError(f"pcrc-mux not matched within 30 s (dead: {procs.dead()})")
        arb.publish("ROBOT")
        spin_until(ex, lambda: any(s == PLANNER for _, s in out[-3:]), 5.0)
        who = "ROBOT"
        deadline = time.monotonic() + 10.0 + changes * 1.0  # the stage's deadline
        while len(lat) < changes and time.monotonic() < deadline:
            # wait a random phase against the command timer, keeping the authority alive
            pause = time.perf_counter_ns() + 150 * _MS + rng.randrange(0, round(PERIOD_MS * _MS))
            while time.perf_counter_ns() < pause:
                arb.heartbeat()
                ex.spin_once(timeout_sec=0.001)
            who = "HUMAN" if who == "ROBOT" else "ROBOT"
            want = OPERATOR if who == "HUMAN" else PLANNER
            n0 = len(out)
            t0 = arb.publish(who)

            def first(n0: int = n0, want: float = want) -> bool:
                arb.heartbeat()
                return any(s == want for _, s in out[n0:])

            if spin_until(ex, first, 1.0):
                t1 = next(t for t, s in out[n0:] if s == want)
                lat.append((t1 - t0) / 1e6)
                stop = next((t for t, s in out[n0:] if s == 0.0 and t <= t1), None)
                if stop is not None:
                    to_stop.append((stop - t0) / 1e6)
        procs.stop()
    ex.shutdown()
    node.destroy_node()
    return lat, to_stop


def _hop_cost(ctx: Any, n: int) -> tuple[float, float, float, float]:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.logging import LoggingSeverity
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from std_msgs.msg import Float64MultiArray

    from pcrc_msgs_py.contract import QosKind, qos_profile
    from pcrc_nodes.nodes.mux_node import MuxNode

    ex = SingleThreadedExecutor(context=ctx)
    drv = Node("bench_mux_hop", context=ctx)
    ex.add_node(drv)
    arb = Arbiter(drv)
    q = qos_profile(QosKind.SENSOR)  # what the mux subscribes with
    src = drv.create_publisher(Float64MultiArray, "hop/operator", q)
    bare_pub = drv.create_publisher(Float64MultiArray, "hop/bare", q)
    bare_box: list[int] = []
    drv.create_subscription(
        Float64MultiArray, "hop/bare", lambda _m: bare_box.append(time.perf_counter_ns()), q
    )
    params = {
        "msg_type": "float64_multi_array",
        "sources": ["operator", "planner"],
        "source_topics": ["hop/operator", "hop/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": "hop/out",
        "authority_source": SOURCE,
        "authority_timeout": 60.0,
        "switch_hold": 0.0,
        "stop_size": 6,
        "use_sim_time": False,
    }
    mux = MuxNode(
        context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )
    mux.get_logger().set_level(LoggingSeverity.WARN)
    mux_box: list[int] = []
    real = mux.pub

    class Timed:
        def publish(self, msg: Any) -> None:
            if msg.data[0] != 0.0:  # the forwarded command, not a stop
                mux_box.append(time.perf_counter_ns())
            real.publish(msg)

    mux.pub = Timed()  # type: ignore[assignment]  # times what the mux forwards, then publishes it
    ex.add_node(mux)
    try:
        if not spin_until(
            ex,
            lambda: (
                src.get_subscription_count() > 0
                and bare_pub.get_subscription_count() > 0
                and arb.pub.get_subscription_count() > 0
            ),
            10.0,
        ):
            raise RuntimeError("hop stage: publishers not matched within 10 s")
        arb.publish("HUMAN")
        if not spin_until(ex, lambda: mux.mux.valid_authority(_steady()) is not None, 5.0):
            raise RuntimeError("hop stage: the mux never accepted the authority")

        stage_deadline = time.monotonic() + 60.0 + n * 0.01  # the stage's deadline

        def pingpong(pub: Any, box: list[int], count: int) -> list[float]:
            res: list[float] = []
            for k in range(count):
                if time.monotonic() > stage_deadline:
                    break
                msg = Float64MultiArray(data=[OPERATOR, float(k), 0.0, 0.0, 0.0, 0.0])
                before = len(box)
                t0 = time.perf_counter_ns()
                pub.publish(msg)
                if spin_until(ex, grown(box, before), 2.0):
                    res.append((box[before] - t0) / 1e6)
            return res

        bare: list[float] = []
        hop: list[float] = []
        rounds = 3
        for _ in range(rounds):
            bare += pingpong(bare_pub, bare_box, n // rounds)
            hop += pingpong(src, mux_box, n // rounds)
        bare += pingpong(bare_pub, bare_box, n // rounds)
    finally:
        ex.remove_node(mux)
        mux.destroy_node()
        ex.shutdown()
        drv.destroy_node()
    b50, b99 = percentiles(bare)
    m50, m99 = percentiles(hop)
    return b50, b99, m50, m99


def _steady() -> int:
    from pcrc_nodes.nodes.common import steady_ns

    return steady_ns()

"""A flood on a command source must not stretch the mux's stop bound (issue 22, item 2): a real
``pcrc-mux`` process, the operator's topic flooded by another process as fast as it can publish
(bounded in count and time), the arbiter's HUMAN at 10 Hz and then silent. The first stop (its
stamp, the mux's clock when it built it) lies within authority_timeout + one output period +
20 ms of the last authority message's send time. Before the fix it came 541-565 ms after it."""

from __future__ import annotations

import itertools
import sys
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.contract import QosKind, qos_profile, topic
from pcrc_msgs_py.values import stamp_to_ns
from pcrc_nodes.nodes.common import steady_ns
from tests.helpers.dds import claim_domain, subprocess_env
from tests.helpers.processes import child

# solo: `make test` runs this file alone, not beside other live tests:
# it floods the node at a set rate and bounds its latency
pytestmark = pytest.mark.solo

MS = 1_000_000
S = 1_000_000_000
TIMEOUT_MS, PERIOD_MS, MARGIN_MS = 500, 8, 20

#: the flooding process: TwistStamped on the operator's topic as fast as one Python publisher
#: goes, for at most ``seconds`` and ``count`` messages, once a subscriber has matched
FLOOD = r"""
import sys, time, rclpy
from rclpy.node import Node
from geometry_msgs.msg import TwistStamped
from pcrc_msgs_py.contract import QosKind, qos_profile
rclpy.init()
n = Node("flood")
pub = n.create_publisher(TwistStamped, sys.argv[1], qos_profile(QosKind.SENSOR))
end = time.monotonic() + 15
while pub.get_subscription_count() < 1 and time.monotonic() < end:
    time.sleep(0.01)
m = TwistStamped()
m.twist.linear.x = 1.0
print("flood start", flush=True)
t0, k, dur, cap = time.monotonic(), 0, float(sys.argv[2]), int(sys.argv[3])
while k < cap and time.monotonic() - t0 < dur:
    pub.publish(m)
    k += 1
print(f"flood sent {k} in {time.monotonic() - t0:.2f} s", flush=True)
n.destroy_node()
rclpy.try_shutdown()
"""


def _params(path: Path) -> Path:
    prm = {
        "msg_type": "twist_stamped",
        "sources": ["operator", "planner"],
        "source_topics": ["cmd/operator", "cmd/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": "cmd_out",
        "output_rate": 1000.0 / PERIOD_MS,
        "authority_source": "arbiter",
        "authority_timeout": TIMEOUT_MS / 1000,
        "switch_hold": 0.0,
    }
    path.write_text(yaml.safe_dump({"command_mux": {"ros__parameters": prm}}), encoding="utf-8")
    return path


def measure_first_stop(tmp_path: Path, flood_s: float = 4.0, flood_max: int = 200_000) -> dict:
    """Run the scenario once; the first stop's latency after the last authority (ms), the
    largest gap between stops after it (ms), and what was forwarded."""
    with claim_domain() as domain:
        env = subprocess_env(domain)
        mux_argv = [sys.executable, "-m", "pcrc_nodes.nodes.mux_node", "--ros-args"]
        mux_argv += ["--params-file", str(_params(tmp_path / "mux.yaml"))]
        flood_argv = [sys.executable, "-c", FLOOD, "cmd/operator", str(flood_s), str(flood_max)]
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain)
        out: list[tuple[int, bool]] = []  # (the stamp, system ns; is a stop)
        try:
            with child(mux_argv, env) as mux:
                node = Node("cell_side", context=ctx)
                ex = SingleThreadedExecutor(context=ctx)
                ex.add_node(node)
                qos = qos_profile(topic("pcrc/authority").qos)
                auth = node.create_publisher(DiagnosticArray, topic("pcrc/authority").name, qos)

                def on_out(m: TwistStamped) -> None:
                    out.append((stamp_to_ns(m.header.stamp), m.twist.linear.x == 0.0))

                # best effort: the test's own reading of the forwarded flood must not load the
                # mux with acknowledgements; each stop carries its own stamp, so a late read of
                # it does not move the measurement
                node.create_subscription(
                    TwistStamped, "cmd_out", on_out, qos_profile(QosKind.SENSOR)
                )

                def spin_until(done: object, seconds: float) -> bool:
                    end = steady_ns() + round(seconds * S)
                    while steady_ns() < end:
                        if done():  # type: ignore[operator]
                            return True
                        ex.spin_once(timeout_sec=0.005)
                    return bool(done())  # type: ignore[operator]

                ready = spin_until(lambda: len(out) >= 5 and auth.get_subscription_count(), 30.0)
                assert ready, f"the mux never published its stops: {mux.err[-2000:]}"
                epoch, seq, last_sent = time.time_ns() - 60 * S, 0, 0
                with child(flood_argv, env) as flood:
                    assert flood.wait_for_line("flood start", 20.0, stream="stdout"), flood.err
                    t_end = steady_ns() + round(min(1.5, flood_s / 2) * S)
                    next_auth = steady_ns()
                    while steady_ns() < t_end:  # HUMAN at 10 Hz while the flood runs
                        if steady_ns() >= next_auth:
                            seq += 1
                            last_sent = time.time_ns()
                            m = AuthorityMsg(
                                last_sent, seq, "/arbiter", "HUMAN", 50.0, "HUMAN", "model", epoch
                            )
                            auth.publish(to_diagnostic_array(m))
                            next_auth += 100 * MS
                        ex.spin_once(timeout_sec=0.002)
                    # the arbiter falls silent; the flood goes on
                    bound = last_sent + (TIMEOUT_MS + 200) * MS
                    spin_until(lambda: any(s and t > bound for t, s in out), 5.0)
                    flood.wait(timeout=30.0)
                assert mux.proc.poll() is None, mux.err[-2000:]
                ex.shutdown(timeout_sec=1.0)
                node.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
    forwarded = [t for t, s in out if not s]
    stops = sorted(t for t, s in out if s and t > last_sent)
    first = stops[0] if stops else None
    gaps = [b - a for a, b in itertools.pairwise(stops) if a < last_sent + 1500 * MS]
    return {
        "first_stop_ms": None if first is None else (first - last_sent) / MS,
        "max_gap_ms": max(gaps, default=0) / MS,
        "forwarded": len(forwarded),
        "flood": flood.out.strip(),
    }


@pytest.mark.dds
@pytest.mark.slow
def test_a_flood_on_a_source_does_not_stretch_the_stop_bound(tmp_path: Path) -> None:
    """The first stop after the arbiter falls silent, under a flood on the operator's topic,
    lies within authority_timeout + one output period + 20 ms of the last authority message."""
    r = measure_first_stop(tmp_path)
    print(f"flood: {r}")
    assert r["forwarded"] > 0, "the operator was never forwarded: no flood reached the mux"
    assert r["first_stop_ms"] is not None
    assert r["first_stop_ms"] <= TIMEOUT_MS + PERIOD_MS + MARGIN_MS, r

"""A paused mux (SIGSTOP for 2 s, then SIGCONT) while HUMAN authority and operator commands
flow (issue 22, item 8): after it resumes, nothing older than the command timeout is forwarded,
nothing sent earlier in the pause, and with a switch hold nothing sent during the pause at all
(each forwarded command's stamp is its send time).

Without a hold the last commands of the pause may go out. The mux judges a command by its
arrival, and a paused process has no arrivals: at SIGCONT the middleware's receive threads
and the executor that handles the queued authority message resume together. A command the
middleware takes in after that message regained the authority arrived after it, and it is
fresh by the mux's rule. Seen once in six runs beside another solo test: 5 commands sent
8-36 ms before the resume went out (the command timeout is 100 ms). Alone the receive threads
always came first and none did. The bound the mux keeps is the command timeout: this test
allows no more than that."""

from __future__ import annotations

import os
import signal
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
from pcrc_msgs_py.values import ns_to_stamp, stamp_to_ns
from tests.helpers.dds import claim_domain, subprocess_env
from tests.helpers.processes import child

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the mux's stop after a pause on the wall clock
pytestmark = pytest.mark.solo

MS = 1_000_000
#: the mux's default command_timeout: a command older than this is never forwarded
COMMAND_TIMEOUT_NS = 100 * MS


def _spin(ex: SingleThreadedExecutor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.005)


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize("hold", [0.2, 0.0])
def test_a_paused_mux_forwards_nothing_sent_during_the_pause(tmp_path: Path, hold: float) -> None:
    """SIGSTOP of pcrc-mux for 2 s: after SIGCONT, none of the operator commands sent during
    the pause reaches cmd_out; fresh ones are forwarded again."""
    prm = {
        "msg_type": "twist_stamped",
        "sources": ["operator", "planner"],
        "source_topics": ["cmd/operator", "cmd/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": "cmd_out",
        "authority_source": "arbiter",
        "switch_hold": hold,
    }
    params = tmp_path / "mux.yaml"
    params.write_text(yaml.safe_dump({"command_mux": {"ros__parameters": prm}}), encoding="utf-8")
    argv = [sys.executable, "-m", "pcrc_nodes.nodes.mux_node", "--ros-args"]
    out: list[tuple[int, int, float]] = []  # (received, system ns; stamp = sent; linear.x)
    with claim_domain() as dom:
        env = subprocess_env(dom)
        ctx = Context()
        rclpy.init(context=ctx, domain_id=dom)
        try:
            with child([*argv, "--params-file", str(params)], env) as mux:
                n = Node("probe", context=ctx)
                ex = SingleThreadedExecutor(context=ctx)
                ex.add_node(n)
                t = topic("pcrc/authority")
                auth = n.create_publisher(DiagnosticArray, t.name, qos_profile(t.qos))
                op = n.create_publisher(TwistStamped, "cmd/operator", qos_profile(QosKind.SENSOR))

                def on_out(m: TwistStamped) -> None:
                    out.append((time.time_ns(), stamp_to_ns(m.header.stamp), m.twist.linear.x))

                n.create_subscription(TwistStamped, "cmd_out", on_out, qos_profile(QosKind.SENSOR))
                epoch, seq = time.time_ns() - 10**9, [0]

                def say() -> None:
                    seq[0] += 1
                    m = AuthorityMsg(
                        time.time_ns(), seq[0], "/arbiter", "HUMAN", 50.0, "HUMAN", "model", epoch
                    )
                    auth.publish(to_diagnostic_array(m))

                def command() -> None:
                    m = TwistStamped()
                    m.header.stamp = ns_to_stamp(time.time_ns())
                    m.twist.linear.x = 1.0
                    op.publish(m)

                n.create_timer(0.1, say)
                n.create_timer(0.008, command)
                forwarded = lambda: sum(1 for _, _, x in out if x == 1.0)  # noqa: E731
                end = time.monotonic() + 30
                while time.monotonic() < end and forwarded() < 20:
                    ex.spin_once(timeout_sec=0.005)
                assert forwarded() >= 20, mux.err[-2000:]
                os.kill(mux.proc.pid, signal.SIGSTOP)
                _spin(ex, 2.0)
                os.kill(mux.proc.pid, signal.SIGCONT)
                t_cont = time.time_ns()
                _spin(ex, 1.5)
                assert mux.proc.poll() is None, mux.err[-2000:]
                ex.shutdown(timeout_sec=1.0)
                n.destroy_node()
        finally:
            rclpy.try_shutdown(context=ctx)
    after = [(rx, sent) for rx, sent, x in out if x == 1.0 and rx > t_cont]
    paused = [(rx - sent) / MS for rx, sent in after if sent < t_cont]  # ms from send to here
    print(
        f"hold {hold}: {len(after)} forwarded after resume, {len(paused)} sent during the pause"
        f" (ms from send to receipt here: {[round(a, 1) for a in paused]})"
    )
    # within the command timeout of its send, so nothing sent earlier in the pause either
    assert all(age <= COMMAND_TIMEOUT_NS / MS for age in paused), paused
    if hold > 0:  # the hold after the regained authority holds back all of them
        assert paused == []
    assert len(after) >= 5  # fresh commands go out again

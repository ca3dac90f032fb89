"""Forged authority against a real ``pcrc-mux`` process over Fast DDS (issue 22, item 1): the
genuine arbiter says ROBOT at 10 Hz, both command sources publish at 125 Hz, and a rogue
participant publishes HUMAN under the arbiter's name with a plausible newer epoch, once and as
a 20 Hz stream. The keyless mux forwards no operator command (before the fix: 36 on one forgery,
332-340 on the stream), and its /diagnostics report the conflict."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.contract import QosKind, qos_profile, topic
from pcrc_nodes.nodes.common import steady_ns
from pcrc_nodes.nodes.mux_node import OUTPUT_QOS
from tests.helpers.dds import claim_domain, subprocess_env
from tests.helpers.processes import child

# solo: `make test` runs this file alone, not beside other live tests:
# it sends forged and genuine messages at set rates for set times
pytestmark = pytest.mark.solo

MS = 1_000_000
S = 1_000_000_000
OPERATOR, PLANNER = 1.0, 2.0  # data[0] of each source's commands; a stop is all zeros
ARBITER = "/arbiter"  # the name the mux expects (authority_source 'arbiter', root namespace)


def mux_params(path: Path, **extra: object) -> Path:
    """A parameter file for the mux under test."""
    prm = {
        "msg_type": "float64_multi_array",
        "sources": ["operator", "planner"],
        "source_topics": ["cmd/operator", "cmd/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": "cmd_out",
        "output_rate": 125.0,
        "authority_source": "arbiter",
        "authority_timeout": 0.5,
        "switch_hold": 0.2,
        "stop_size": 3,
        **extra,
    }
    path.write_text(yaml.safe_dump({"command_mux": {"ros__parameters": prm}}), encoding="utf-8")
    return path


@dataclass
class Rig:
    """The test's side of the cell: the genuine arbiter, a rogue, both sources, the output."""

    node: Node
    ex: SingleThreadedExecutor
    epoch: int = field(default_factory=lambda: time.time_ns() - 60 * S)
    seq: int = 0
    out: list[tuple[int, float]] = field(default_factory=list)  # (arrival, data[0])
    conflict_reports: int = 0
    mux_reports: int = 0  # every command_mux status heard on /diagnostics
    genuine_on: bool = True
    forged: int = 0
    env: dict[str, str] = field(default_factory=dict)  # the domain's, for child processes

    def __post_init__(self) -> None:
        n = self.node
        qos = qos_profile(topic("pcrc/authority").qos)
        self.auth = n.create_publisher(DiagnosticArray, topic("pcrc/authority").name, qos)
        self.op = n.create_publisher(Float64MultiArray, "cmd/operator", qos_profile(QosKind.SENSOR))
        self.pl = n.create_publisher(Float64MultiArray, "cmd/planner", qos_profile(QosKind.SENSOR))
        n.create_subscription(Float64MultiArray, "cmd_out", self._on_out, OUTPUT_QOS)
        n.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 50)
        n.create_timer(0.1, self._genuine)
        n.create_timer(0.008, self._commands)

    def _on_out(self, m: Float64MultiArray) -> None:
        self.out.append((steady_ns(), float(m.data[0])))

    def _on_diag(self, arr: DiagnosticArray) -> None:
        for st in arr.status:
            if st.name.endswith("command_mux"):
                self.mux_reports += 1
                kv = {v.key: v.value for v in st.values}
                self.conflict_reports += "conflict" in kv.get("reason", "")

    def _genuine(self) -> None:
        if not self.genuine_on:
            return
        self.seq += 1
        m = AuthorityMsg(
            time.time_ns(), self.seq, ARBITER, "ROBOT", -50.0, "ROBOT", "model: low", self.epoch
        )
        self.auth.publish(to_diagnostic_array(m))

    def _commands(self) -> None:
        self.op.publish(Float64MultiArray(data=[OPERATOR, 0.0, 0.0]))
        self.pl.publish(Float64MultiArray(data=[PLANNER, 0.0, 0.0]))

    def spin_for(self, seconds: float) -> None:
        end = steady_ns() + round(seconds * S)
        while steady_ns() < end:
            self.ex.spin_once(timeout_sec=0.005)

    def spin_until(self, done: object, seconds: float) -> bool:
        end = steady_ns() + round(seconds * S)
        while steady_ns() < end:
            if done():  # type: ignore[operator]
                return True
            self.ex.spin_once(timeout_sec=0.01)
        return bool(done())  # type: ignore[operator]

    def operator_between(self, t0: int, t1: int) -> int:
        return sum(1 for t, v in self.out if t0 <= t < t1 and v == OPERATOR)

    def planner_between(self, t0: int, t1: int) -> int:
        return sum(1 for t, v in self.out if t0 <= t < t1 and v == PLANNER)


@contextmanager
def live_mux(tmp_path: Path, **extra: object) -> Iterator[tuple[Rig, Node, SingleThreadedExecutor]]:
    """A pcrc-mux process, the test's rig in one participant and a rogue in another, on a
    domain of their own; yields once the mux forwards the planner (explicit readiness)."""
    with claim_domain() as domain:
        env = subprocess_env(domain)
        params = mux_params(tmp_path / "mux.yaml", **extra)
        argv = [
            sys.executable,
            "-m",
            "pcrc_nodes.nodes.mux_node",
            "--ros-args",
            "--params-file",
            str(params),
        ]
        ctxs = [Context(), Context()]
        for c in ctxs:
            rclpy.init(context=c, domain_id=domain)
        try:
            with child(argv, env) as proc:
                node = Node("cell_side", context=ctxs[0])
                ex = SingleThreadedExecutor(context=ctxs[0])
                ex.add_node(node)
                rig = Rig(node, ex, env=env)
                rogue = Node("rogue", context=ctxs[1])
                rex = SingleThreadedExecutor(context=ctxs[1])
                rex.add_node(rogue)
                ready = rig.spin_until(lambda: rig.planner_between(0, 2**63) >= 5, 30.0)
                assert ready, f"the mux never forwarded the planner: {proc.err[-2000:]}"
                # its /diagnostics reach the rig (a report heard), so a conflict report
                # published the moment a forgery lands cannot go out before they match
                heard = rig.spin_until(lambda: rig.mux_reports >= 1, 30.0)
                assert heard, f"the mux's /diagnostics never reached the rig: {proc.err[-2000:]}"
                try:
                    yield rig, rogue, rex
                finally:
                    assert proc.proc.poll() is None, proc.err[-2000:]  # never crashed
                    for ex_, n in ((rex, rogue), (ex, node)):
                        ex_.shutdown(timeout_sec=1.0)
                        n.destroy_node()
        finally:
            for c in ctxs:
                rclpy.try_shutdown(context=c)


def _forged(seq: int) -> DiagnosticArray:
    """HUMAN under the arbiter's name with a plausible newer epoch (now, the system clock)."""
    m = AuthorityMsg(
        time.time_ns(), seq, ARBITER, "HUMAN", 80.0, "HUMAN", "model: high", time.time_ns()
    )
    return to_diagnostic_array(m)


def _rogue_publisher(rogue: Node, rex: SingleThreadedExecutor, rig: Rig) -> object:
    qos = qos_profile(topic("pcrc/authority").qos)
    pub = rogue.create_publisher(DiagnosticArray, topic("pcrc/authority").name, qos)
    ok = rig.spin_until(
        lambda: (rex.spin_once(timeout_sec=0.0), pub.get_subscription_count() >= 1)[1], 10.0
    )
    assert ok, "the rogue's publisher never matched the mux"
    return pub


@pytest.mark.dds
def test_one_forged_human_forwards_no_operator_command(tmp_path: Path) -> None:
    """One forgery: no operator command on cmd_out in the 1.5 s after it; the mux reports a
    conflict, and the planner comes back once the conflict has passed clean."""
    with live_mux(tmp_path) as (rig, rogue, rex):
        pub = _rogue_publisher(rogue, rex, rig)
        t0 = steady_ns()
        pub.publish(_forged(1))  # type: ignore[attr-defined]
        rig.spin_for(1.5)
        forwarded = rig.operator_between(t0, steady_ns())
        back = rig.spin_until(lambda: rig.planner_between(t0 + 1500 * MS, 2**63) >= 5, 5.0)
    print(f"one forgery: {forwarded} operator commands forwarded in 1.5 s")
    assert forwarded == 0
    assert rig.conflict_reports >= 1
    assert back, "the genuine ROBOT stream was never followed again"


@pytest.mark.dds
def test_a_forged_stream_forwards_no_operator_command(tmp_path: Path) -> None:
    """A forged HUMAN stream at 20 Hz for 3 s: no operator command on cmd_out throughout."""
    with live_mux(tmp_path) as (rig, rogue, rex):
        pub = _rogue_publisher(rogue, rex, rig)
        t0 = steady_ns()
        seq = 0
        while steady_ns() - t0 < 3 * S:
            seq += 1
            pub.publish(_forged(seq))  # type: ignore[attr-defined]
            rig.spin_for(0.05)
        rig.spin_for(0.3)
        forwarded = rig.operator_between(t0, steady_ns())
    print(f"forged stream: {seq} forgeries, {forwarded} operator commands forwarded")
    assert forwarded == 0
    assert rig.conflict_reports >= 1


def _arbiter(env: dict[str, str]) -> list[str]:
    """A real pcrc-arbiter process named ``arbiter`` (C4; no confidence: ROBOT at 10 Hz)."""
    from pcrc_nodes.launch.cell import ROOT

    c4 = str(ROOT / "config" / "anbot_role_change.yaml")
    return [sys.executable, "-m", "pcrc_nodes.nodes.arbiter_node", "--ros-args",
            "-r", "__node:=arbiter", "-p", f"case_study:={c4}"]  # fmt: skip


@pytest.mark.dds
@pytest.mark.slow
def test_two_arbiters_under_one_name_stop_the_mux(tmp_path: Path) -> None:
    """Two real arbiter processes under one name (what two ``pcrc up`` of one cell in one
    domain give): while both run the mux forwards nothing (conflict), following neither; once
    the second is stopped the first is followed again and the planner forwarded."""
    with live_mux(tmp_path) as (rig, _rogue, _rex):
        env = rig.env
        rig.genuine_on = False  # the rig's stand-in falls silent; real arbiters take over
        with child(_arbiter(env), env) as first:
            assert rig.spin_until(
                lambda: (
                    rig.conflict_reports == 0
                    and bool(rig.planner_between(steady_ns() - 300 * MS, 2**63) > 10)
                ),
                20.0,
            ), first.err[-2000:]
            with child(_arbiter(env), env) as second:
                # wait for the second one's participant to publish: the mux's report says so
                assert rig.spin_until(lambda: rig.conflict_reports > 0, 20.0), second.err[-2000:]
                t0 = steady_ns()
                rig.spin_for(2.0)
                both = rig.planner_between(t0, steady_ns()) + rig.operator_between(t0, 2**63)
            t1 = steady_ns()
            back = rig.spin_until(lambda: rig.planner_between(t1, 2**63) >= 5, 10.0)
    print(f"two arbiters: {both} commands forwarded in 2 s while both ran")
    assert both == 0
    assert back, "the remaining arbiter was never followed again"

"""The mux in a live C4 cell (real processes): it forwards only the authorised source, and a
SIGKILL of the arbiter gives a stop on its output within the authority timeout plus one output
period; nothing is forwarded again until the restarted arbiter's new epoch has arrived."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityConsumer
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_nodes.launch.cell import NodeSpec
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.common import arrival_ns, steady_ns, with_info
from pcrc_nodes.nodes.mux_node import OUTPUT_QOS
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector
from tests.safety.test_restart import TIMEOUT_NS, Feed, _cell

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the mux's stop after a kill on the wall clock
pytestmark = pytest.mark.solo

MS = 1_000_000
PERIOD_NS = 8 * MS  # 125 Hz output and commands
OPERATOR, PLANNER = 1.0, 2.0  # data[0] of each source's commands; a stop is all zeros
#: the measuring process's own slack: its spin and the stop's delivery (test_restart's precedent)
SLACK_NS = 50 * MS

MUX = NodeSpec(
    name="mux",
    executable="pcrc-mux",
    case_study=False,
    parameters={
        "msg_type": "float64_multi_array",
        "sources": ["operator", "planner"],
        "source_topics": ["cmd/operator", "cmd/planner"],
        "source_roles": ["HUMAN", "ROBOT"],
        "output_topic": "cmd_out",
        "output_rate": 125.0,
        "authority_source": "arbiter",
        "authority_timeout": TIMEOUT_NS / 1e9,
        "switch_hold": 0.2,
        "stop_size": 3,
    },
)


@dataclass
class Commands:
    """Both sources at 125 Hz from the test process; the mux output with its arrival."""

    out: list[tuple[int, float, float]] = field(default_factory=list)  # (rx, source, counter)
    sent: int = 0
    epochs: list[tuple[int, str]] = field(default_factory=list)  # the mux's report: (rx, epoch)
    reports: list[tuple[int, dict[str, str]]] = field(default_factory=list)  # (rx, its values)

    def on_out(self, m: Float64MultiArray, info: Mapping[str, Any] | None = None) -> None:
        """The mux's output, stamped with the middleware's receive time (a stall of this
        process's spin does not make a command look later than it came)."""
        self.out.append((arrival_ns(info, steady_ns()), m.data[0], m.data[1]))

    def on_diagnostics(self, arr: DiagnosticArray, name: str) -> None:
        for st in arr.status:
            if st.name == name:
                kv = {v.key: v.value for v in st.values}
                self.epochs.append((steady_ns(), kv.get("authority_epoch", "")))
                self.reports.append((steady_ns(), kv))

    def stops_between(self, t0: int, t1: int) -> list[int]:
        return [t for t, src, _ in self.out if t0 <= t < t1 and src == 0.0]

    def forwarded_between(self, t0: int, t1: int) -> list[tuple[int, float]]:
        return [(t, src) for t, src, _ in self.out if t0 <= t < t1 and src != 0.0]


@dataclass
class MuxCell:
    """The live C4 cell with the mux, the test's feed and sources, as the tests use them."""

    sup: Supervisor
    feed: Feed
    cmds: Commands
    consumer: AuthorityConsumer
    col: Any
    names: set[str]
    codes: dict[str, int | None] = field(default_factory=dict)  # exit codes, after the stop

    def up(self, logs: Path) -> None:
        """Start the cell; return once the chain is matched, every node is in the graph, the
        mux hears the planner topic and has published (explicit readiness, bounded)."""
        ns = self.sup.cell.namespace
        ready = ChainReadiness(self.col.node, ns, 1)
        node = self.col.node
        self.sup.start()
        assert self.feed.spin_until(
            lambda: (
                ready.ready()
                and self.names <= set(node.get_node_names())
                and node.count_subscribers(f"{ns}/cmd/planner") > 0
                and bool(self.cmds.out)
            ),
            60.0,
            self.sup,
        ), f"cell not up; logs {logs}"


@contextmanager
def mux_cell(tmp_path: Path) -> Iterator[MuxCell]:
    """The C4 cell's tracker, aggregator and arbiter plus pcrc-mux as processes (restart
    policy from the cell file), both sources at 125 Hz from this process, the mux's output and
    its /diagnostics recorded; stopped on exit."""
    cell, path = _cell(switch=False)
    cell = cell.model_copy(update={"nodes": [*cell.nodes, MUX]})
    ns = cell.namespace
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=TIMEOUT_NS)
            feed = Feed(col, ns, False, consumer)
            cmds = Commands()
            node = col.node
            pubs = {
                src: node.create_publisher(Float64MultiArray, f"{ns}/cmd/{name}", OUTPUT_QOS)
                for src, name in ((OPERATOR, "operator"), (PLANNER, "planner"))
            }

            def send() -> None:
                cmds.sent += 1
                for src, pub in pubs.items():
                    pub.publish(Float64MultiArray(data=[src, float(cmds.sent), 0.0]))

            node.create_timer(PERIOD_NS / 1e9, send)
            node.create_subscription(
                Float64MultiArray, f"{ns}/cmd_out", with_info(cmds.on_out), OUTPUT_QOS
            )
            node.create_subscription(
                DiagnosticArray,
                "/diagnostics",
                lambda a: cmds.on_diagnostics(a, f"{ns}/mux"),
                qos_profile(QosKind.STREAM),
            )
            mc = MuxCell(sup, feed, cmds, consumer, col, {n.name for n in cell.nodes})
            try:
                yield mc
            finally:
                mc.codes = sup.stop()


@pytest.mark.dds
@pytest.mark.slow
def test_killed_arbiter_stops_the_mux_until_a_new_epoch(tmp_path: Path) -> None:
    """C4 cell + pcrc-mux: operator forwarded under HUMAN, never the planner; SIGKILL of the
    arbiter: a stop within 0.5 s + one period of the last authority message, stops only, until
    the restarted arbiter (new epoch, ROBOT) is heard; then the planner after switch_hold."""
    with mux_cell(tmp_path) as mc:
        sup, feed, cmds, consumer = mc.sup, mc.feed, mc.cmds, mc.consumer
        mc.up(tmp_path / "logs")
        assert feed.until_human(30.0, sup), feed.auth[-3:]
        t_human = steady_ns()
        assert feed.spin_until(
            lambda: bool(cmds.forwarded_between(t_human, steady_ns())), 5.0, sup
        ), cmds.out[-5:]
        feed.spin_until(lambda: False, 1.0, sup)
        old_pid, old_epoch = sup.pid("arbiter"), consumer.last.epoch  # type: ignore[union-attr]
        # after the hold, under HUMAN: the operator only, never the planner
        steady = cmds.forwarded_between(t_human + 300 * MS, steady_ns())
        assert steady and {src for _, src in steady} == {OPERATOR}, steady[-5:]

        feed.signals_paused = True  # as in test_restart: no fresh data until heard
        t_kill = steady_ns()
        os.kill(old_pid, signal.SIGKILL)
        # the mux's own report of the restarted arbiter's epoch (published at the switch)
        new = lambda: [t for t, e in cmds.epochs if e and int(e) > old_epoch]  # noqa: E731
        assert feed.spin_until(lambda: bool(new()), 30.0, sup), sup.events
        t_new = new()[0]
        feed.spin_until(lambda: False, 1.0, sup)
        feed.signals_paused = False
        t_end = steady_ns()
    codes = mc.codes
    last_auth = max(t for t, m in feed.auth if m.epoch == old_epoch)
    assert last_auth <= t_kill + 20 * MS  # messages in flight at the kill
    stops = cmds.stops_between(last_auth + TIMEOUT_NS, t_new)
    assert stops, "no stop after the authority lapsed"
    first_stop = stops[0]
    lapse = first_stop - last_auth
    assert lapse <= TIMEOUT_NS + PERIOD_NS + SLACK_NS, f"{lapse / MS:.1f} ms"
    # between the lapse and the new epoch: stops only, at the output rate
    assert not cmds.forwarded_between(first_stop, t_new)
    assert len(stops) >= 0.5 * (t_new - first_stop) / PERIOD_NS
    # nothing forwarded until the mux accepted the new epoch; then the planner (the restarted
    # arbiter starts with ROBOT) after the hold
    resumed = cmds.forwarded_between(first_stop, t_end)
    assert resumed, "nothing forwarded after the restart"
    assert resumed[0][0] >= t_new and resumed[0][1] == PLANNER
    print(
        f"mux: last authority {(last_auth - t_kill) / MS:+.0f} ms from the kill; first stop"
        f" {lapse / MS:.1f} ms after it (timeout {TIMEOUT_NS / MS:.0f} ms + period"
        f" {PERIOD_NS / MS:.0f} ms); {len(stops)} stops until the new epoch"
        f" ({(t_new - t_kill) / MS:.0f} ms after the kill); planner forwarded"
        f" {(resumed[0][0] - t_new) / MS:.0f} ms after the new epoch (switch_hold 200 ms);"
        f" exit codes {codes}"
    )


@pytest.mark.dds
@pytest.mark.slow
def test_killed_mux_restarts_with_stops_and_holds_before_forwarding(tmp_path: Path) -> None:
    """SIGKILL of the mux itself while it forwards the operator under HUMAN: its output falls
    silent (the robot's own command timeout must then stop it, as the closed-loop guide says);
    the supervisor restarts it; the restarted mux stops for switch_hold before it forwards the
    operator again, never the planner. The hold is read from the restarted mux's own count of
    the stops it published before its first forward (its /diagnostics): this test's subscription
    may match the new publisher only after some of them (seen: the first stop it heard came
    27 us before the first forward), so their arrival cannot date the mux's first stop."""
    with mux_cell(tmp_path) as mc:
        sup, feed, cmds = mc.sup, mc.feed, mc.cmds
        mc.up(tmp_path / "logs")
        assert feed.until_human(30.0, sup), feed.auth[-3:]
        t_human = steady_ns()
        assert feed.spin_until(
            lambda: bool(cmds.forwarded_between(t_human + 300 * MS, steady_ns())), 5.0, sup
        ), cmds.out[-5:]
        old_pid = sup.pid("mux")
        t_kill = steady_ns()
        os.kill(old_pid, signal.SIGKILL)
        # the restarted mux (a new process) publishing again, and forwarding again
        assert feed.spin_until(
            lambda: (
                sup.pid("mux") != old_pid and bool(cmds.out) and cmds.out[-1][0] > t_kill + 50 * MS
            ),
            30.0,
            sup,
        ), sup.events
        t_back = next(t for t, _, _ in cmds.out if t > t_kill + 20 * MS)
        assert feed.spin_until(
            lambda: bool(cmds.forwarded_between(t_back, steady_ns())), 10.0, sup
        ), cmds.out[-5:]
        t_fwd = cmds.forwarded_between(t_back, steady_ns())[0][0]

        def counted() -> list[dict[str, str]]:  # the restarted mux's reports since it forwards
            return [
                kv for rx, kv in cmds.reports if rx > t_fwd and int(kv["forwarded.operator"]) > 0
            ]

        assert feed.spin_until(lambda: bool(counted()), 5.0, sup), cmds.reports[-2:]
        feed.spin_until(lambda: False, 0.5, sup)
        events = list(sup.events)
    codes = mc.codes
    before = [t for t, _, _ in cmds.out if t_kill + 20 * MS < t < t_back]
    assert before == []  # silent while dead (in flight at the kill: within 20 ms)
    assert any("mux" in e and "restart 1/" in e for e in events), events
    after = [(t, src) for t, src, _ in cmds.out if t >= t_back]
    forwarded = [(t, src) for t, src in after if src != 0.0]
    assert {src for _, src in forwarded} == {OPERATOR}, forwarded[:5]  # never the planner
    # its first report after it forwards: every stop it published before (one per 8 ms tick
    # while it may not forward, from its start), at least switch_hold's worth less one tick
    first = counted()[0]
    stops = int(first["stops"])
    assert stops >= round((200 * MS - 10 * MS) / PERIOD_NS), first
    heard = forwarded[0][0] - after[0][0]
    print(
        f"killed mux: silent {(t_back - t_kill) / MS:.0f} ms (restart and start-up); the"
        f" restarted mux published {stops} stops ({stops * PERIOD_NS / MS:.0f} ms at 125 Hz,"
        f" switch_hold 200 ms) before it forwarded the operator; this test heard its first"
        f" output {heard / MS:.0f} ms before that forward; exit codes {codes}"
    )

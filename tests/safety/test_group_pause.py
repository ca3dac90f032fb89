"""A composed group frozen (SIGSTOP) in a live C4 cell (real processes): the shipped grouping
keeps the arbiter alone, so while the group that feeds it (tracker and aggregator in one
process) is stopped, the arbiter, starved of confidence, gives the robot control within its
confidence budget of the last confidence sample; the supervisor neither restarts nor reports
the frozen group (it did not exit); after SIGCONT the cell keeps the robot in control, latched,
until the operator acknowledges (``~/rearm``), although fresh data flows again. The budget
itself is pinned tick by tick on the core (tests/core/safety); this is the live smoke test of
the composed path."""

from __future__ import annotations

import os
import re
import signal
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import AuthorityConsumer
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.common import arrival_ns, steady_ns, with_info
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector
from tests.safety.test_restart import MS, TIMEOUT_NS, Feed, _cell

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the watchdog's lapse on the wall clock
pytestmark = pytest.mark.solo

#: the arbiter's confidence budget (its default, 0.5 s on the steady clock)
BUDGET_NS = 500 * MS
#: the arbiter's deadline timer and this process's receipt: one 10 Hz tick and delivery
SLACK_NS = 100 * MS + 50 * MS


@pytest.mark.dds
@pytest.mark.slow
def test_a_frozen_group_starves_the_arbiter_to_robot_and_latches(tmp_path: Path) -> None:
    """SIGSTOP of the tracker+aggregator group: ROBOT within the confidence budget (+ a tick)
    of the last confidence sample; no restart while frozen; after SIGCONT still ROBOT (latched)
    until rearmed, then HUMAN again; nothing was restarted."""
    cell, path = _cell(switch=False)
    assert cell.compose is not False, "the shipped C4 cell is composed"
    ns = cell.namespace
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        group = next(p for p in sup.procs if "aggregator" in p.nodes)
        assert "arbiter" not in group.nodes and len(group.nodes) >= 2, group.nodes
        with collector(env) as col:
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=TIMEOUT_NS)
            feed = Feed(col, ns, False, consumer)
            conf: list[int] = []  # arrival of each confidence sample
            stamps: list[int] = []  # and its stamp (ns)

            def on_conf(m: Any, info: Mapping[str, Any] | None = None) -> None:
                conf.append(arrival_ns(info, steady_ns()))
                stamps.append(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)

            col.node.create_subscription(
                JointState,
                f"{ns}/pcrc/confidence",
                with_info(on_conf),
                qos_profile(topic("pcrc/confidence").qos),
            )
            ready = ChainReadiness(col.node, ns, 1)
            sup.start()
            try:
                names = {n.name for n in cell.nodes}
                assert feed.spin_until(
                    lambda: ready.ready() and names <= set(col.node.get_node_names()), 60.0, sup
                ), f"cell not up; logs {tmp_path / 'logs'}"
                assert feed.until_human(30.0, sup), feed.auth[-3:]
                assert feed.spin_until(lambda: False, 0.5, sup) is False
                assert not consumer.robot_in_control(steady_ns())
                pid, arbiter_pid = sup.pid("aggregator"), sup.pid("arbiter")

                t_stop = steady_ns()
                os.kill(pid, signal.SIGSTOP)
                try:
                    robot = lambda: [  # noqa: E731
                        t for t, m in feed.auth if t > t_stop and m.authority == "ROBOT"
                    ]
                    assert feed.spin_until(lambda: bool(robot()), 5.0, sup), feed.auth[-3:]
                    feed.spin_until(lambda: False, 1.5, sup)  # frozen a while longer
                    frozen_events = list(sup.events)
                finally:
                    os.kill(pid, signal.SIGCONT)
                t_cont = steady_ns()
                last_conf = max(t for t in conf if t <= t_stop + 20 * MS)
                last_stamp = stamps[conf.index(last_conf)]
                first_robot = robot()[0]
                robot_msg = next(m for t, m in feed.auth if t == first_robot)
                stalled = feed.stalled(last_conf, first_robot)
                # fresh data flows again: the arbiter stays latched, the robot in control
                # (a backlog queued while frozen can arrive in one burst: watch 1.5 s at least)
                feed.spin_until(
                    lambda: (
                        len([t for t in conf if t > t_cont]) >= 10
                        and steady_ns() > t_cont + 1_500 * MS
                        and any(t > t_cont + 1_000 * MS for t, _ in feed.auth)
                    ),
                    10.0,
                    sup,
                )
                resumed = [t for t in conf if t > t_cont]
                after = [m for t, m in feed.auth if t > t_cont + 300 * MS]
                acks = feed.acks
                assert feed.until_human(30.0, sup), feed.auth[-3:]
                rearmed = feed.acks - acks
                same = (sup.pid("aggregator"), sup.pid("arbiter")) == (pid, arbiter_pid)
            finally:
                codes = sup.stop()
    lapse = first_robot - last_conf
    assert frozen_events == [], frozen_events  # a frozen process is not a dead one
    assert same and sup.events == [], sup.events  # nothing was restarted
    # on failure, the stamps of the last sample this process saw and of the ROBOT decision (the
    # last sample the arbiter accepted), and the arbiter's log: with each restriction it logs
    # how long ago it took each stale input, so a lapse with that figure near the budget means
    # the arbiter took its last sample late, and one far past it that its watchdog ran late
    arbiter_log = (tmp_path / "logs" / "arbiter.log").read_text(errors="replace")
    assert lapse <= BUDGET_NS + SLACK_NS or stalled, (
        f"ROBOT {lapse / MS:.0f} ms after the last confidence sample (stamp"
        f" {last_stamp / 1e9:.3f} s); the ROBOT decision's stamp {robot_msg.stamp_ns / 1e9:.3f}"
        f" s ({robot_msg.reason!r}); arbiter log:\n{arbiter_log[-1500:]}"
    )
    assert re.search(r"stale confidence: last taken [\d.]+ s ago \(budget 0\.500 s\)", arbiter_log)
    assert len(resumed) >= 10, "the group did not resume publishing after SIGCONT"
    assert after and all(m.authority == "ROBOT" for m in after), after[-3:]
    assert any("latched" in m.reason for m in after), after[-1]
    assert rearmed >= 1, "HUMAN again without the operator's acknowledgement"
    print(
        f"frozen group: ROBOT {lapse / MS:.0f} ms after the last confidence sample (budget"
        f" {BUDGET_NS / MS:.0f} ms); {len(after)} authority messages after SIGCONT, all ROBOT"
        f" ({after[-1].reason!r}); HUMAN after {rearmed} rearm(s); exit codes {codes}"
    )

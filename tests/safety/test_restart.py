"""Crash and restart: `pcrc up`'s Supervisor restarts a SIGKILLed arbiter (policy from the cell
file); the new arbiter comes up with the robot in control; the suite resumes within a measured
time; and while the arbiter is dead an `AuthorityConsumer` falls back to robot-in-control by
its own timeout, within a measured bound."""

from __future__ import annotations

import os
import signal
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState, Joy
from std_srvs.srv import Trigger

from pcrc_msgs_py.authority import (
    AuthorityConsumer,
    AuthorityMsg,
    from_diagnostic_array,
    to_diagnostic_array,
)
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.drivers import joy_msg, switch_buttons
from pcrc_msgs_py.values import NamedValues, ns_to_stamp, to_named_values
from pcrc_nodes.launch.cell import Cell, NodeSpec, load_cell
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.common import arrival_ns, steady_ns, with_info
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import Collector, collector

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the restart's lapse on the wall clock
pytestmark = pytest.mark.solo

MS = 1_000_000
NS = 1_000_000_000
TIMEOUT_NS = 500 * MS  # AuthorityConsumer's default


def _msg(seq: int, stamp: int, authority: str, epoch: int) -> DiagnosticArray:
    return to_diagnostic_array(
        AuthorityMsg(stamp, seq, "/anbot/arbiter", authority, 1.0, authority, "model", epoch)
    )


def test_consumer_follows_a_restarted_arbiter_and_refuses_older_epochs() -> None:
    """A restarted arbiter (newer epoch) starts its sequence and stamps again and is followed;
    a message of an older epoch is rejected; within one epoch the old checks hold; a
    contradiction holds the robot in control for one timeout."""
    c = AuthorityConsumer(source="/anbot/arbiter")
    assert c.offer(_msg(500, 60 * NS, "HUMAN", epoch=1), 0) is not None
    assert c.offer(_msg(1, 0, "ROBOT", epoch=1), 1) is None  # same epoch: out of order
    assert c.offer(_msg(1, 0, "ROBOT", epoch=2), 2) is not None  # restarted: followed
    assert c.robot_in_control(3)
    assert c.offer(_msg(501, 61 * NS, "HUMAN", epoch=1), 4) is None  # the dead one's, late
    assert c.offer(_msg(2, 62 * NS, "HUMAN", epoch=2), 5) is not None
    # an older epoch still talking after the newer one was followed is a second publisher
    # under the arbiter's name (issue 14): robot in control until that is a timeout old
    assert c.robot_in_control(6) and c.state(6) == "conflict"
    assert c.offer(_msg(3, 63 * NS, "HUMAN", epoch=2), TIMEOUT_NS + 5) is not None
    assert not c.robot_in_control(TIMEOUT_NS + 6)
    assert c.rejected == {"out_of_order": 1, "old_epoch": 1}


@dataclass
class Feed:
    """The test's stand-in for the cell's drivers: /clock and pcrc/signals at 10 Hz (sim time
    = wall pace), and the enabling switch when the cell has one; authority messages recorded
    with their steady-clock arrival and offered to an AuthorityConsumer."""

    col: Collector
    ns: str
    switch: bool
    consumer: AuthorityConsumer
    auth: list[tuple[int, AuthorityMsg]] = field(default_factory=list)
    position: int = 0  # the switch: 0 released, 1 middle
    signals_paused: bool = False  # /clock (and the switch) go on, pcrc/signals stop
    acks: int = 0
    sim_ns: int = 100 * NS
    #: (steady time, ns) of every spin-loop gap over 100 ms: this process did not run
    gaps: list[tuple[int, int]] = field(default_factory=list)
    _next: int = 0
    _last_step: int = 0

    def __post_init__(self) -> None:
        node = self.col.node
        self.clock = node.create_publisher(
            ClockMsg, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        self.signals = node.create_publisher(
            JointState, f"{self.ns}/pcrc/signals", qos_profile(topic("pcrc/signals").qos)
        )
        self.joy = node.create_publisher(
            Joy, f"{self.ns}/switches", qos_profile(topic("switches").qos)
        )
        self.rearm = node.create_client(Trigger, f"{self.ns}/arbiter/rearm")
        node.create_subscription(
            DiagnosticArray,
            f"{self.ns}/pcrc/authority",
            with_info(self._on_auth),
            qos_profile(topic("pcrc/authority").qos),
        )

    def _on_auth(self, arr: DiagnosticArray, info: Mapping[str, Any] | None = None) -> None:
        # stamped with the middleware's receive time: a stall of this process's spin does not
        # make a message look later than it came
        now = arrival_ns(info, steady_ns())
        self.auth.append((now, from_diagnostic_array(arr)))
        self.consumer.offer(arr, now)

    def stalled(self, t0: int, t1: int) -> int:
        """The longest spin-loop gap (ns) overlapping ``[t0, t1]``: 0 if none over 100 ms."""
        return max((g for t, g in self.gaps if t >= t0 and t - g <= t1), default=0)

    def step(self) -> None:
        """Publish the next 10 Hz sample when due (call from the spin loop)."""
        now = steady_ns()
        if self._last_step and now - self._last_step > 100 * MS:
            self.gaps.append((now, now - self._last_step))
        self._last_step = now
        if now < self._next:
            return
        self._next = max(self._next + 100 * MS, now - 100 * MS)
        self.sim_ns += 100 * MS
        self.clock.publish(ClockMsg(clock=ns_to_stamp(self.sim_ns)))
        names: tuple[str, ...] = ("path_error",)
        values: tuple[float, ...] = (0.0,)
        if self.switch:
            self.joy.publish(joy_msg(self.sim_ns, switch_buttons([self.position, 1])))
        else:
            names, values = (*names, "bm", "bb"), (*values, 1.0, 1.0)
        if self.signals_paused:
            return
        self.signals.publish(to_named_values(NamedValues(self.sim_ns, names, values)))

    def until_human(self, timeout: float, sup: Supervisor) -> bool:
        """Feed until the consumer obeys HUMAN; if the arbiter latched (a stale input on a
        loaded machine), the operator acknowledges as the cell requires: release-and-press of
        the switch, or the ``~/rearm`` service. Counts acknowledgements in ``acks``."""
        deadline = steady_ns() + round(timeout * NS)
        while steady_ns() < deadline:
            if self.spin_until(lambda: not self.consumer.robot_in_control(steady_ns()), 2.0, sup):
                return True
            if self.auth and "latched" in self.auth[-1][1].reason:
                self.acks += 1
                if self.switch:
                    self.position = 0
                    self.spin_until(lambda: False, 0.4, sup)
                    self.position = 1
                else:
                    fut = self.rearm.call_async(Trigger.Request())
                    self.col.spin_until(fut.done, 5.0)
        return False

    def spin_until(self, done: object, timeout: float, sup: Supervisor | None = None) -> bool:
        """Feed and spin until ``done()`` (bounded); polls ``sup`` (restarts) if given."""

        def check() -> bool:
            self.step()
            if sup is not None:
                sup.poll()
            return bool(done())  # type: ignore[operator]

        return self.col.spin_until(check, timeout)


def _cell(switch: bool) -> tuple[Cell, Path]:
    """The shipped C4 cell (its restart policy and parameters) with the perception nodes
    replaced by the test's signal stream."""
    cell, path = load_cell("anbot_role_change")
    assert cell.restart.policy == "on-failure" and cell.restart.max_restarts >= 1
    keep = {"tracker_a", "aggregator", "arbiter"} | ({"switches"} if switch else set())
    nodes = [n for n in cell.nodes if n.name in keep]
    # While the test holds its signals back (kill -> restarted arbiter heard), the tracker must
    # not complete the last fresh ticks by its clock fallback (after tick_delay): those would
    # hand the new arbiter fresh confidence before the test hears its start-up message.
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, "tick_delay": 10.0}})
        if n.name == "tracker_a"
        else n
        for n in nodes
    ]
    if not switch:
        nodes = [
            n.model_copy(update={"parameters": {**n.parameters, "require_switch": False}})
            if n.name == "arbiter"
            else n
            for n in nodes
        ]
    assert all(isinstance(n, NodeSpec) for n in nodes)
    return cell.model_copy(update={"nodes": nodes}), path


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize("switch", [False, True], ids=["no_switch", "enabling_switch"])
def test_killed_arbiter_is_restarted_robot_first_and_the_suite_resumes(
    tmp_path: Path, switch: bool
) -> None:
    """SIGKILL the arbiter of a running cell: the consumer is safe within its timeout while it
    is dead; the Supervisor restarts it; its first message is ROBOT (start-up); authority
    returns to HUMAN after fresh data (and, with a switch, a release-and-press), and the
    consumer follows the restarted arbiter."""
    cell, path = _cell(switch)
    ns = cell.namespace
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=TIMEOUT_NS)
            feed = Feed(col, ns, switch, consumer)
            ready = ChainReadiness(col.node, ns, 1)
            sup.start()
            try:
                names = {n.name for n in cell.nodes}
                assert feed.spin_until(
                    lambda: ready.ready() and names <= set(col.node.get_node_names()),
                    60.0,
                    sup,
                ), f"cell not up; logs {tmp_path / 'logs'}"
                feed.spin_until(lambda: False, 0.5, sup)  # switch released for a while
                feed.position = 1
                assert feed.until_human(30.0, sup), feed.auth[-3:]
                feed.spin_until(lambda: False, 1.0, sup)
                assert feed.until_human(10.0, sup), feed.auth[-3:]
                acks_at_start = feed.acks
                old_pid, old_epoch = sup.pid("arbiter"), consumer.last.epoch  # type: ignore[union-attr]
                last_rx = feed.auth[-1][0]

                # (d) killed, not (yet) restarted: the consumer's own timeout makes it safe
                # no fresh data until the restarted arbiter has been heard: otherwise it can
                # reach HUMAN before discovery matches us, and the latched topic then only
                # shows its latest message
                feed.signals_paused = True
                t_kill = steady_ns()
                os.kill(old_pid, signal.SIGKILL)
                assert feed.spin_until(lambda: consumer.robot_in_control(steady_ns()), 3.0)
                # The consumer's verdict is a function of time over the messages it accepted
                # live: any control cycle asking at its timeout after the last accepted message
                # (messages in flight at the kill arrive after last_rx) gets the robot. Asked
                # of the consumer at that instant, not read off when this test's spin saw it
                # (a 0.7 s stall of this process late in a clean-clone run failed that).
                t_safe = steady_ns()
                last_accepted = consumer._last_rx_ns or last_rx
                assert consumer.robot_in_control(last_accepted + TIMEOUT_NS + MS)

                # (a) the Supervisor restarts it by the cell's policy
                assert feed.spin_until(lambda: bool(sup.poll()) or sup.events, 5.0)
                t_restart = steady_ns()
                assert any("arbiter" in e and "restart 1/" in e for e in sup.events), sup.events
                assert sup.pid("arbiter") != old_pid

                # (b) the restarted arbiter comes up with the robot in control
                feed.position = 0  # the operator lets go (a switch cell needs a release)
                new = lambda: [m for _, m in feed.auth if m.epoch > old_epoch]  # noqa: E731
                assert feed.spin_until(lambda: bool(new()), 20.0, sup), sup.events
                t_first = steady_ns()
                first = new()[0]
                feed.signals_paused = False
                # seq 1 is the start-up message; by the time discovery matches, the latched
                # (transient-local) sample may be a later watchdog repeat, still ROBOT
                assert first.authority == "ROBOT", first
                assert first.reason.startswith(("start-up", "waiting for fresh")), first

                # (c) the suite resumes: HUMAN after fresh data (and a release-and-press)
                feed.spin_until(lambda: False, 0.3, sup)
                feed.position = 1
                assert feed.until_human(30.0, sup), feed.auth[-3:]
                t_human = steady_ns()
                resumed = next(m for m in new() if m.authority == "HUMAN")
                assert all(m.authority == "ROBOT" for m in new() if m.seq < resumed.seq)
                assert consumer.last is not None and consumer.last.epoch > old_epoch
            finally:
                codes = sup.stop()
    print(
        f"{'switch' if switch else 'no switch'}: consumer safe {(t_safe - t_kill) / MS:.0f} ms"
        f" after the kill ({(t_safe - last_rx) / MS:.0f} ms after the last message, timeout"
        f" {TIMEOUT_NS / MS:.0f}); restarted arbiter's first message {(t_first - t_restart) / MS:.0f}"
        f" ms after the respawn; HUMAN again {(t_human - t_kill) / MS:.0f} ms after the kill"
        f" ({(t_human - t_restart) / MS:.0f} ms after the respawn); operator"
        f" acknowledgements needed: {acks_at_start} at start, {feed.acks - acks_at_start} after"
        f" the restart; exit codes {codes}"
    )
    assert consumer.rejected.get("out_of_order", 0) == 0

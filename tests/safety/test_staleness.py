"""Stale inputs drive the arbiter to robot-in-control in bounded time (its own steady-clock
watchdog), and control does not come back by itself."""

from __future__ import annotations

import statistics
import time
from collections.abc import Iterator

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState, Joy

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.drivers import joy_msg, switch_buttons
from pcrc_msgs_py.values import NamedValues, to_named_values
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.nodes.arbiter_node import ArbiterNode
from tests.nodes.graph import isolated_env

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the stale bound on the wall clock
pytestmark = [pytest.mark.dds, pytest.mark.solo]

C4 = str(ROOT / "config" / "anbot_role_change.yaml")
BUDGET = 0.5  # s, the arbiter's default confidence budget (5 missed 10 Hz ticks)
TICK = 0.1
#: s without the test's spin loop running that voids a trial (a stalled process or machine;
#: the loop itself runs every 5 ms)
STALL_S = 0.25
#: valid trials per executor: the bound is pinned tick by tick on the core with a fake clock
#: (tests/core/chain/test_arbiter.py); live, a few trials show the timer in each executor
#: trips at the budget (10 trials took 19 s per executor, 4 take 8 s)
TRIALS = 4


class Rig:
    """An arbiter and a test node (confidence + switch publisher, authority listener)."""

    def __init__(self, ctx: Context, require_switch: bool, executor: str = "single") -> None:
        self.arbiter = ArbiterNode(
            context=ctx,
            parameter_overrides=[
                Parameter("case_study", value=C4),
                Parameter("require_switch", value=require_switch),
            ],
        )
        self.node = Node("rig", context=ctx)
        self.conf = self.node.create_publisher(
            JointState, "pcrc/confidence", qos_profile(topic("pcrc/confidence").qos)
        )
        self.sw = self.node.create_publisher(Joy, "switches", qos_profile(topic("switches").qos))
        self.auth: list[tuple[float, str, str]] = []
        self.node.create_subscription(
            DiagnosticArray,
            "pcrc/authority",
            lambda m: self.auth.append(
                (
                    time.monotonic(),
                    from_diagnostic_array(m).authority,
                    from_diagnostic_array(m).reason,
                )
            ),
            qos_profile(topic("pcrc/authority").qos),
        )
        # the events executor is what node processes spin in (make_executor); its timers run
        # from a C++ timers thread, so the watchdog's re-armed one-shot timer is tested there too
        self.ex = (
            EventsExecutor(context=ctx)
            if executor == "events"
            else SingleThreadedExecutor(context=ctx)
        )
        self.ex.add_node(self.arbiter)
        self.ex.add_node(self.node)
        self.stamp = 10**9
        self.last_conf = 0.0
        self.max_gap = 0.0  # the longest the last spin_for went without running
        # the watchdog's calls into the core, counted: it wakes at deadlines, not on a period
        self.watchdog_calls = 0
        core_watchdog = self.arbiter.core.watchdog

        def counted(now_ns: int) -> object:
            self.watchdog_calls += 1
            return core_watchdog(now_ns)

        self.arbiter.core.watchdog = counted  # type: ignore[method-assign]

    def spin_for(self, seconds: float, *, feed: bool = False, switch: int | None = None) -> None:
        """Spin, publishing confidence 1.0 at 10 Hz (and a switch state at 20 Hz) if asked."""
        end = time.monotonic() + seconds
        next_conf = next_sw = last = time.monotonic()
        self.max_gap = 0.0
        while time.monotonic() < end:
            now = time.monotonic()
            # the longest this loop went without running: a stalled process (or machine) makes
            # a trial that measures nothing of the arbiter
            self.max_gap = max(self.max_gap, now - last)
            last = now
            if feed and now >= next_conf:
                self.stamp += 100_000_000
                self.conf.publish(to_named_values(NamedValues(self.stamp, ("C",), (1.0,))))
                self.last_conf = time.monotonic()
                next_conf += TICK
            if switch is not None and now >= next_sw:
                self.sw.publish(joy_msg(self.stamp, switch_buttons([switch, 1])))
                next_sw += 0.05
            self.ex.spin_once(timeout_sec=0.005)

    def authority(self) -> str:
        return self.auth[-1][1] if self.auth else "none"

    def close(self) -> None:
        self.ex.shutdown()
        self.arbiter.destroy_node()
        self.node.destroy_node()


@pytest.fixture
def ctx() -> Iterator[Context]:
    env = isolated_env()
    c = Context()
    rclpy.init(context=c, domain_id=int(env["ROS_DOMAIN_ID"]))
    yield c
    rclpy.try_shutdown(context=c)


@pytest.mark.parametrize("executor", ["events", "single"])
def test_fail_safe_start_then_stale_bound_over_trials(ctx: Context, executor: str) -> None:
    """Robot at start; HUMAN once data flows; after the input goes silent, ROBOT within the
    budget plus one tick, in every one of TRIALS trials; control returns only after rearm."""
    rig = Rig(ctx, require_switch=False, executor=executor)
    try:
        rig.spin_for(0.3)
        assert rig.authority() == "ROBOT", "the arbiter starts with the robot in control"
        latencies = []
        woke: list[int] = []
        stalls = 0
        trial = 0
        while len(latencies) < TRIALS:
            if trial:
                rig.arbiter.gate.rearm()  # the operator's acknowledgement (~/rearm)
            trial += 1
            rig.spin_for(0.6, feed=True)
            assert rig.authority() == "HUMAN", f"trial {trial}: {rig.auth[-1]}"
            calls = rig.watchdog_calls
            rig.spin_for(BUDGET + 3 * TICK)
            gap = rig.max_gap
            t_silent = rig.last_conf  # the last valid confidence sample
            robot = next((t for t, a, _ in rig.auth if t > t_silent and a == "ROBOT"), None)
            rig.spin_for(0.5, feed=True)  # fresh data alone does not give control back
            assert rig.authority() == "ROBOT"
            if gap > STALL_S:  # this process did not run for a while: the trial is void
                stalls += 1
                assert stalls <= 3, f"the test process stalled in {stalls} trials"
                continue
            assert robot is not None, f"trial {trial}: no ROBOT in the silent 0.8 s ({gap=:.3f} s)"
            # silent 0.8 s: the deadline, then a re-publish every 0.12 s (never a wake-up loop
            # on a deadline already judged; a 50 Hz poll would have made 40 calls)
            woke.append(rig.watchdog_calls - calls)
            latencies.append(robot - t_silent)
        print(
            f"stale -> ROBOT after the last confidence sample: max {max(latencies) * 1000:.0f} ms, "
            f"median {statistics.median(latencies) * 1000:.0f} ms (budget {BUDGET * 1000:.0f} ms,"
            f" {executor} executor; watchdog calls per silent 0.8 s {min(woke)}-{max(woke)};"
            f" {stalls} trial(s) void: the process stalled)"
        )
        assert max(woke) <= 12, f"watchdog calls per silent 0.8 s: {woke}"
        assert max(latencies) <= BUDGET + TICK
        assert min(latencies) >= BUDGET - TICK  # not before the budget: no spurious trips
    finally:
        rig.close()


def test_switch_release_and_panic_restrict_at_once_and_rearm_needs_release(ctx: Context) -> None:
    """Middle enables; panic gives ROBOT at once; squeezed -> middle stays ROBOT; release then
    middle gives HUMAN again."""
    rig = Rig(ctx, require_switch=True)
    try:
        rig.spin_for(0.4, feed=True, switch=1)
        assert rig.authority() == "ROBOT", "held through start-up is not a release-and-press"
        rig.spin_for(0.3, feed=True, switch=0)
        rig.spin_for(0.5, feed=True, switch=1)
        assert rig.authority() == "HUMAN"
        t_panic = time.monotonic()
        rig.spin_for(0.3, feed=True, switch=2)
        first = next(t for t, a, _ in rig.auth if t > t_panic and a == "ROBOT")
        assert first - t_panic < TICK
        rig.spin_for(0.5, feed=True, switch=1)
        assert rig.authority() == "ROBOT"
        rig.spin_for(0.3, feed=True, switch=0)
        rig.spin_for(0.5, feed=True, switch=1)
        assert rig.authority() == "HUMAN"
    finally:
        rig.close()

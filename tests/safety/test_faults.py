"""Fault-injected replays: 5 % drops, 1 % duplicates, 1 % reordered messages, ±20 ms jitter on
arrival and 200 ms outages leave the role changes of the shipped bags within one tick of the
clean replay, with no extra transition (in process for every variant, live over DDS for exp2);
a paused or backward-jumping ``/clock`` never grants the human authority."""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import QosKind, qos_profile, topic
from pcrc_msgs_py.values import NamedValues, from_named_values, ns_to_stamp, to_named_values
from pcrc_nodes.bags.expect import check, expectations, load_expectations
from pcrc_nodes.bags.faults import fault_contents, write_faulted_bag
from pcrc_nodes.bags.live import SCENARIO_CELLS
from pcrc_nodes.bags.reader import BagContents, read_bag
from pcrc_nodes.bags.replay import replay
from pcrc_nodes.bags.scenarios import BAGS, case_for
from pcrc_nodes.core.model.control import Authority, ControlState
from pcrc_nodes.core.model.pipeline import TickResult
from pcrc_nodes.core.safety.gate import AuthorityGate
from pcrc_nodes.core.sim.faults import FaultSpec, accept_increasing, inject, outages
from pcrc_nodes.launch.cell import ROOT, load_cell
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.aggregator_node import AggregatorNode
from pcrc_nodes.nodes.arbiter_node import ArbiterNode
from pcrc_nodes.nodes.tracker_node import TrackerNode
from pcrc_nodes.tools.bag_play import BagPlayer
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector

# solo: `make test` runs this file alone, not beside other live tests:
# its faulted replay and bounds run at real rate on the wall clock
pytestmark = pytest.mark.solo

MS = 1_000_000
NS = 1_000_000_000
TICK = 0.1

#: the issue's fault profile: one 200 ms outage in every 10 s
PROFILE = FaultSpec(
    drop=0.05,
    duplicate=0.01,
    reorder=0.01,
    jitter_ns=20 * MS,
    burst_ns=200 * MS,
    burst_every_ns=10 * NS,
)
ALONE = {
    "drop": FaultSpec(drop=0.05),
    "duplicate": FaultSpec(duplicate=0.01),
    "reorder": FaultSpec(reorder=0.01),
    "jitter": FaultSpec(jitter_ns=20 * MS),
    "outage_lost": FaultSpec(burst_ns=200 * MS, burst_every_ns=10 * NS),
    "outage_held": FaultSpec(burst_ns=200 * MS, burst_every_ns=10 * NS, burst_delivers=True),
}
#: C4 bags (role-change experiments) and C1 bags (collaborative blasting)
BAG_KEYS = ["anbot_exp1", "anbot_exp2", "anbot_normal", "anbot_singularity"]
#: streams a C4 replay does not use (they feed only C1's signals): left out to save time
_C1_ONLY = ("joint_states", "handlebar/wrench")


# ---------------------------------------------------------------- the pure fault model


def test_same_seed_same_faults_other_seed_other_faults() -> None:
    """A plan is a pure function of the seed."""
    t = list(range(0, 10 * NS, 20 * MS))
    a, _ = inject(t, PROFILE, [7, 1], outages(PROFILE, 0, 10 * NS, 7))
    b, _ = inject(t, PROFILE, [7, 1], outages(PROFILE, 0, 10 * NS, 7))
    c, _ = inject(t, PROFILE, [8, 1], outages(PROFILE, 0, 10 * NS, 8))
    assert a == b
    assert a != c


def test_rates_match_the_profile() -> None:
    """Over 50 000 messages drops, duplicates and reorders land near their probabilities."""
    n = 50_000
    t = [i * 20 * MS for i in range(n)]
    _, s = inject(t, FaultSpec(drop=0.05, duplicate=0.01, reorder=0.01), 3)
    assert s.dropped / n == pytest.approx(0.05, abs=0.005)
    assert s.duplicated / n == pytest.approx(0.01 * 0.95, abs=0.002)
    assert s.reordered / n == pytest.approx(0.01 * 0.95, abs=0.002)
    assert s.delivered == n - s.dropped + s.duplicated


def test_outages_lose_or_hold_everything_inside() -> None:
    """Nothing arrives inside an outage; a reliable link delivers it at the outage's end."""
    t = list(range(0, 30 * NS, 10 * MS))
    spec = FaultSpec(burst_ns=200 * MS, burst_every_ns=10 * NS)
    win = outages(spec, 0, 30 * NS, 1)
    assert len(win) == 3
    assert all(e - b == 200 * MS for b, e in win)
    lost, s = inject(t, spec, 1, win)
    assert s.outage_lost == 60
    assert not any(b <= d.arrival_ns < e for d in lost for b, e in win)
    held = FaultSpec(burst_ns=200 * MS, burst_every_ns=10 * NS, burst_delivers=True)
    got, s = inject(t, held, 1, win)
    assert s.outage_delayed == 60
    assert [d.sample for d in got] == list(range(len(t)))  # late but in order, nothing lost


def test_jitter_moves_arrivals_only_within_bounds() -> None:
    """Arrivals move by at most ±20 ms and every message still arrives once."""
    t = list(range(0, 5 * NS, 20 * MS))
    got, _ = inject(t, FaultSpec(jitter_ns=20 * MS), 5)
    assert sorted(d.sample for d in got) == list(range(len(t)))
    assert max(abs(d.arrival_ns - t[d.sample]) for d in got) <= 20 * MS


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.integers(0, 10**10), min_size=0, max_size=200),
    st.floats(0, 0.5),
    st.floats(0, 0.5),
    st.floats(0, 0.5),
    st.integers(0, 50 * MS),
    st.integers(0, 2**32 - 1),
)
def test_receiver_keeps_an_increasing_subsequence(
    stamps: list[int], drop: float, dup: float, reorder: float, jitter: int, seed: int
) -> None:
    """Whatever the faults, what a node keeps is strictly increasing in stamp, each sample at
    most once, and every delivery is either kept or counted as rejected."""
    stamps = sorted(set(stamps))
    spec = FaultSpec(drop=drop, duplicate=dup, reorder=reorder, jitter_ns=jitter)
    got, s = inject(stamps, spec, seed)
    kept, rejected = accept_increasing(got, stamps)
    assert all(stamps[a] < stamps[b] for a, b in itertools.pairwise(kept))
    assert len(kept) + rejected == len(got) == s.delivered
    if spec.clean:
        assert kept == list(range(len(stamps)))


def test_bad_specs_are_refused() -> None:
    """Probabilities outside [0, 1) and outages longer than their period are errors."""
    with pytest.raises(ValueError, match="drop"):
        FaultSpec(drop=1.0)
    with pytest.raises(ValueError, match="burst_every_ns"):
        FaultSpec(burst_ns=300 * MS, burst_every_ns=200 * MS)


# ---------------------------------------------------------------- in-process replays


@pytest.fixture(scope="module")
def bags() -> dict[str, BagContents]:
    """The shipped bags, read once (C4 ones without the C1-only streams)."""
    out = {}
    for key in BAG_KEYS:
        b = read_bag(BAGS / key)
        if SCENARIO_CELLS[key][0] == "anbot_role_change":
            for s in _C1_ONLY:
                b.driver.pop(s, None)
        out[key] = b
    return out


def _shift_ticks(results: list[TickResult], expected: dict[str, Any]) -> float:
    got = expectations(results)["role_changes"]
    return max(
        (abs(g["t"] - e["t"]) / TICK for g, e in zip(got, expected["role_changes"], strict=True)),
        default=0.0,
    )


VARIANTS = [(k, "profile", s) for k in BAG_KEYS for s in (0, 1, 2)]
VARIANTS += [("anbot_exp2", name, 0) for name in ALONE]
VARIANTS += [("anbot_singularity", name, 0) for name in ("jitter", "outage_lost")]


@pytest.mark.parametrize(("key", "variant", "seed"), VARIANTS)
def test_faulted_in_process_replay_keeps_the_role_changes(
    bags: dict[str, BagContents], key: str, variant: str, seed: int
) -> None:
    """Role changes within one tick of the expectations, none extra, initial authority kept."""
    spec = PROFILE if variant == "profile" else ALONE[variant]
    expected = load_expectations(BAGS / f"{key}.expect.yaml")
    faulted = fault_contents(bags[key], spec, seed)
    results = replay(faulted.contents, case_for(key))
    problems = check(results, expected, slack_ticks=1)
    assert problems == [], f"{key} {spec.describe()} seed {seed}: {problems}"
    tot = faulted.total
    print(
        f"{key} {variant} seed {seed}: {len(expected['role_changes'])} role changes, largest"
        f" shift {_shift_ticks(results, expected):.0f} ticks; sent {tot.sent}, dropped"
        f" {tot.dropped}, outage {tot.outage_lost}+{tot.outage_delayed}, dup {tot.duplicated},"
        f" reordered {tot.reordered}; rejected as repeated/backward {sum(faulted.rejected.values())}"
    )
    if variant != "profile" and spec.drop == 0 and not spec.burst_ns:
        assert sum(faulted.rejected.values()) > 0  # the faults really reached the receiver


# ---------------------------------------------------------------- the gate in real time


def test_profile_at_real_time_trips_the_gate_only_past_its_budget() -> None:
    """At 1x speed (arrival = steady time), ten 2-minute runs of the profile: the gate drops to
    ROBOT exactly when an arrival gap exceeds the 0.5 s confidence budget (never earlier, so
    the faults cause no spurious trip), and the worst gaps are measured (confidence at 10 Hz
    against 0.5 s, switches at 20 Hz against 0.25 s)."""
    dur = 130 * NS
    budget = {"confidence": 500 * MS, "switch": 250 * MS}
    streams = {
        "confidence": list(range(10 * NS, dur, 100 * MS)),
        "switch": list(range(10 * NS, dur, 50 * MS)),
    }
    worst = dict.fromkeys(streams, 0)
    over = dict.fromkeys(streams, 0)
    over_margin = episodes = 0
    for seed in range(10):
        win = outages(PROFILE, 10 * NS, dur, seed)
        arrivals: dict[str, list[int]] = {}
        for name, t in streams.items():
            got, _ = inject(t, PROFILE, [seed, len(name)], win)
            kept, _ = accept_increasing(got, t)
            first: dict[int, int] = {}
            for d in got:
                first.setdefault(d.sample, d.arrival_ns)
            arr = sorted(first[i] for i in kept)
            arrivals[name] = arr
            gaps = np.diff(arr)
            worst[name] = max(worst[name], int(gaps.max()))
            over[name] += int((gaps > budget[name]).sum())
            if name == "confidence":
                over_margin += int((gaps > budget[name] + 20 * MS).sum())
        gate = AuthorityGate({"confidence": budget["confidence"]}, require_switch=False)
        events, k, was = arrivals["confidence"], 0, Authority.HUMAN
        for now in range(10 * NS, events[-1] + 1, 20 * MS):  # the arbiter's 20 ms watchdog
            while k < len(events) and events[k] <= now:
                gate.arrived("confidence", events[k])
                k += 1
            gate.latched = False  # count each over-budget gap once (rearmed at once)
            got_auth = gate.decide(Authority.HUMAN, now).authority
            if k and got_auth is Authority.ROBOT and was is Authority.HUMAN:
                episodes += 1
            was = got_auth
    print(
        f"profile at 1x, 10 x 120 s: worst arrival gap confidence {worst['confidence'] / MS:.0f}"
        f" ms ({over['confidence']} gaps over the 500 ms budget, {episodes} gate trips),"
        f" switches {worst['switch'] / MS:.0f} ms ({over['switch']} gaps over 250 ms)"
    )
    assert over_margin <= episodes <= over["confidence"]


# ---------------------------------------------------------------- live over DDS


@pytest.mark.dds
@pytest.mark.slow
def test_faulted_bag_live_over_dds_keeps_the_role_changes(tmp_path: Path) -> None:
    """A fault-injected copy of exp2 played into the live C4 cell (real processes): role
    changes within one tick of the expectations, none extra; the blasting node counted the
    repeated and backward poses it rejected."""
    key = "anbot_exp2"
    expected = load_expectations(BAGS / f"{key}.expect.yaml")
    cell, path = load_cell(SCENARIO_CELLS[key][0])
    ns = cell.namespace
    played = [f"{ns}/nozzle/pose", f"{ns}/switches"]
    stats = write_faulted_bag(BAGS / key, tmp_path / "faulted", PROFILE, 0, played)
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            cv = col.listen(
                JointState,
                f"{ns}/pcrc/control_value",
                qos_profile(topic("pcrc/control_value").qos),
            )
            diags = col.listen(DiagnosticArray, "/diagnostics", qos_profile(QosKind.STREAM))
            ready = ChainReadiness(col.node, ns, 1)
            sup.start()
            try:
                assert col.spin_until(
                    lambda: (
                        ready.ready()
                        and {n.name for n in cell.nodes} <= set(col.node.get_node_names())
                    ),
                    60.0,
                )
                player = BagPlayer(
                    tmp_path / "faulted",
                    rate=3.0,
                    clock_hz=100.0,
                    context=col.context,
                    topics=played,
                ).start()
                last = round(expected["t_last"] * NS)

                def done() -> bool:
                    sup.poll()
                    return bool(cv) and from_named_values(cv[-1]).stamp_ns >= last

                ok = col.spin_until(done, 120.0)
                player.stop()
                n_diag = len(diags)
                col.spin_until(lambda: len(diags) > n_diag + 6, 3.0)  # a last round of counters
                assert ok, f"{len(cv)} ticks; logs {tmp_path / 'logs'}"
            finally:
                sup.stop()
    states = []
    for m in cv:
        nv = from_named_values(m)
        d = nv.as_dict()
        t = nv.stamp_ns / NS
        fields_ = ("C", "C_bar", "C_dot_bar", "C_ddot_bar", "omega1", "omega2", "omega3", "Omega")
        states.append(TickResult(t, {}, ControlState(t, *(d[f] for f in fields_))))
    problems = check(states, expected, slack_ticks=1)
    rejected = _counter(diags, f"{ns}/blasting", "rejected.pose.stamp_not_increasing")
    pose = stats[f"{ns}/nozzle/pose"]
    print(
        f"live faulted exp2: {len(states)} ticks, role changes"
        f" {[(c['t'], c['to']) for c in expectations(states)['role_changes']]};"
        f" poses sent {pose.sent}, dropped {pose.dropped}, outage {pose.outage_lost}, dup"
        f" {pose.duplicated}, reordered {pose.reordered}; blasting node rejected {rejected}"
    )
    assert problems == []
    assert len(states) >= expected["ticks"] - 10
    assert rejected > 0


def _counter(diags: list[DiagnosticArray], node: str, key: str) -> int:
    best = 0
    for arr in diags:
        for st_ in arr.status:
            if st_.name == node:
                for kv in st_.values:
                    if kv.key == key:
                        best = max(best, int(kv.value))
    return best


# ---------------------------------------------------------------- clock faults


@dataclass
class ClockRig:
    """tracker(a) + aggregator + arbiter (no switch) on sim time, fed by a test node that owns
    ``/clock`` and ``pcrc/signals``; authority messages are recorded with their arrival."""

    ctx: Context
    nodes: list[Node] = field(default_factory=list)
    auth: list[tuple[float, str, str]] = field(default_factory=list)

    def __post_init__(self) -> None:
        c4 = str(ROOT / "config" / "anbot_role_change.yaml")
        sim = Parameter("use_sim_time", value=True)
        self.tracker = TrackerNode(
            context=self.ctx,
            parameter_overrides=[
                Parameter("case_study", value=c4),
                Parameter("component", value="a"),
                sim,
            ],
        )
        self.arbiter = ArbiterNode(
            context=self.ctx,
            parameter_overrides=[
                Parameter("case_study", value=c4),
                Parameter("require_switch", value=False),
                sim,
            ],
        )
        agg = AggregatorNode(
            context=self.ctx, parameter_overrides=[Parameter("case_study", value=c4), sim]
        )
        self.feed = Node("clock_fault_feed", context=self.ctx)
        self.clock = self.feed.create_publisher(
            ClockMsg, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        self.signals = self.feed.create_publisher(
            JointState, "pcrc/signals", qos_profile(topic("pcrc/signals").qos)
        )
        self.feed.create_subscription(
            DiagnosticArray,
            "pcrc/authority",
            self._on_auth,
            qos_profile(topic("pcrc/authority").qos),
        )
        self.nodes = [self.tracker, agg, self.arbiter, self.feed]
        self.ex = SingleThreadedExecutor(context=self.ctx)
        for n in self.nodes:
            self.ex.add_node(n)

    def _on_auth(self, msg: DiagnosticArray) -> None:
        m = from_diagnostic_array(msg)
        self.auth.append((time.monotonic(), m.authority, m.reason))

    def drive(
        self,
        seconds: float,
        clock: Callable[[int], int | None],
        data: Callable[[int], tuple[int, float] | None],
        until: Callable[[], bool] | None = None,
    ) -> bool:
        """Every 0.1 s (wall) step k: publish ``clock(k)`` and a signal sample
        ``data(k) = (stamp, path_error)`` (None: nothing); True once ``until()`` holds."""
        end = time.monotonic() + seconds
        nxt, k = time.monotonic(), 0
        while time.monotonic() < end:
            if until is not None and until():
                return True
            if time.monotonic() >= nxt:
                c = clock(k)
                if c is not None:
                    self.clock.publish(ClockMsg(clock=ns_to_stamp(c)))
                d = data(k)
                if d is not None:
                    stamp, err = d
                    nv = NamedValues(stamp, ("path_error", "bm", "bb"), (err, 1.0, 1.0))
                    self.signals.publish(to_named_values(nv))
                k += 1
                nxt += TICK
            self.ex.spin_once(timeout_sec=0.01)
        return until() if until is not None else True

    def authority(self) -> str:
        return self.auth[-1][1] if self.auth else "none"

    def close(self) -> None:
        self.ex.shutdown()
        for n in self.nodes:
            n.destroy_node()


@pytest.fixture
def clock_rig() -> Iterator[ClockRig]:
    with claim_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain)
        rig = ClockRig(ctx)
        try:
            yield rig
        finally:
            rig.close()
            rclpy.try_shutdown(context=ctx)


@pytest.mark.dds
def test_clock_pause_and_jump_back_never_grant_human(clock_rig: ClockRig) -> None:
    """/clock paused (with and without data) and jumping back 30 s (with the old data played
    again, as a looping bag does) never give the human authority; the graph is alive
    throughout (a rearm gives it back, and bad data takes it away by the model)."""
    rig = clock_rig
    t0 = 100 * NS
    step = 100 * MS
    sim = {"t": t0}

    def advancing(k: int) -> int:
        sim["t"] += step
        return sim["t"]

    def fresh(err: float) -> Callable[[int], tuple[int, float]]:
        return lambda k: (sim["t"], err)

    human = lambda: rig.authority() == "HUMAN"  # noqa: E731
    robot = lambda: rig.authority() == "ROBOT"  # noqa: E731
    assert rig.drive(8.0, advancing, fresh(0.0), until=human), rig.auth[-3:]

    def no_human_during(seconds: float, clock: Callable[[int], int | None], data: Any) -> None:
        n = len(rig.auth)
        rig.drive(seconds, clock, data)
        assert all(a == "ROBOT" for _, a, _ in rig.auth[n:]), rig.auth[n:]

    # 1. paused: /clock frozen, no data (a paused player): ROBOT by the steady-clock watchdog
    frozen = sim["t"]
    assert rig.drive(3.0, lambda k: frozen, lambda k: None, until=robot)
    no_human_during(0.8, lambda k: frozen, lambda k: None)
    # 2. still frozen, but data flows with advancing stamps: latched, no HUMAN
    stamps = {"s": frozen}

    def ahead(k: int) -> tuple[int, float]:
        stamps["s"] += step
        return stamps["s"], 0.0

    no_human_during(1.5, lambda k: frozen, ahead)
    # 3. the clock runs again with fresh good data: still latched until the operator rearms
    sim["t"] = stamps["s"]
    no_human_during(1.5, advancing, fresh(0.0))
    rig.arbiter.gate.rearm()
    assert rig.drive(5.0, advancing, fresh(0.0), until=human), rig.auth[-3:]
    # 4. the operator strays: the model gives the robot control
    assert rig.drive(10.0, advancing, fresh(0.2), until=robot), rig.auth[-3:]
    # 5. /clock jumps back 30 s and the old good data is played again: rejected, no HUMAN
    sim["t"] -= 30 * NS
    rejected_before = sum(rig.tracker.health.rejected.values())
    no_human_during(2.0, advancing, fresh(0.0))
    rejected = sum(rig.tracker.health.rejected.values()) - rejected_before
    assert rejected >= 10, dict(rig.tracker.health.rejected)
    reasons = {r for _, a, r in rig.auth[-5:]}
    print(f"after the jump back: {rejected} signal samples rejected; reasons {sorted(reasons)}")

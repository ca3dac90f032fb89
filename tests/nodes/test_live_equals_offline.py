"""Live over DDS equals offline: the same samples through real node processes and through
`pcrc evaluate` give the same control value and authority at every tick."""

from __future__ import annotations

import math
import os
import random
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import from_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult, summarise
from pcrc_nodes.core.stream.evaluate import evaluate_samples, read_signals_csv
from pcrc_nodes.launch.cell import ROOT, NodeSpec, load_cell, node_command
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector, isolated_env

pytestmark = [pytest.mark.dds, pytest.mark.slow]

OFFSET = 10.0  # the player's time_offset (s)


def _c4_csv(path: Path) -> None:
    rnd = random.Random(4)
    lines = ["t,path_error,bm,bb"]
    for k in range(50 * 20):
        t = k * 0.02
        e = 0.01 + (0.09 if 5.0 < t < 10.0 else 0.0) + 0.004 * math.sin(2 * t) + rnd.gauss(0, 0.002)
        bb = 0 if 14.0 < t < 15.0 else 1
        lines.append(f"{t:.2f},{abs(e):.5f},1,{bb}")
    path.write_text("\n".join(lines) + "\n")


def _c2_csv(path: Path) -> None:
    rnd = random.Random(2)
    lines = ["t,velocity,acceleration,handle_force,distance_left,distance_right,impact"]
    for k in range(50 * 16):
        t = k * 0.02
        v = 1.0 + (1.3 if 4.0 < t < 7.0 else 0.0) + rnd.gauss(0, 0.05)
        a = rnd.gauss(0, 0.5) + (3.5 if 4.0 < t < 4.6 else 0.0)
        f = 8.0 + rnd.gauss(0, 1.0)
        dl = 0.6 - (0.5 if 9.0 < t < 11.0 else 0.0)
        imp = 1 if 13.0 < t < 13.1 else 0
        lines.append(f"{t:.2f},{v:.4f},{a:.4f},{f:.3f},{dl:.3f},0.700,{imp}")
    path.write_text("\n".join(lines) + "\n")


def _player(csv: Path, components: int, clock: str = "/clock") -> NodeSpec:
    return NodeSpec(
        remappings={"/clock": clock},
        name="player",
        executable="pcrc-signal-player",
        parameters={
            "csv": str(csv),
            "rate": 2.0,
            "time_offset": OFFSET,
            "tail": 1.0,
            "min_subscribers": components,
            "start_delay": 0.5,
        },
    )


def _cell(tmp: Path, case_study: str, namespace: str = "/live", clock: str = "/clock") -> Path:
    """A cell of trackers, aggregator and arbiter; ``clock`` remaps /clock (a cell of its own
    sim time beside another one)."""
    case = load_case_study(ROOT / case_study)
    # This test is about the model path being the same live and offline, so the two fallbacks
    # that trade equality for bounded time are set wide here: a tracker's clock fallback
    # (tick_delay: compute a tick with what it holds, or pass it over) and the arbiter's
    # steady-clock watchdog (confidence_budget: robot in control). Under a loaded machine a
    # process stalled for a second otherwise fired them (seen at load 12-16: ticks passed
    # over, Omega 100 at t = 10.1; authority messages by "stale" instead of "model"). Both
    # fallbacks have their own tests (tests/core/chain, tests/safety).
    nodes = [
        {
            "name": f"tracker_{c}",
            "executable": "pcrc-tracker",
            "parameters": {"component": c, "tick_delay": 10.0},
        }
        for c in case.components
    ]
    nodes += [
        {"name": "aggregator", "executable": "pcrc-aggregator"},
        {
            "name": "arbiter",
            "executable": "pcrc-arbiter",
            "parameters": {"require_switch": False, "confidence_budget": 5.0},
        },
    ]
    for n in nodes:
        n["remappings"] = {"/clock": clock}
    cell = {
        "cell": "live_test",
        "restart": {"policy": "never"},
        "namespace": namespace,
        "case_study": str(ROOT / case_study),
        "nodes": nodes,
    }
    path = tmp / f"cell{namespace.replace('/', '_')}.yaml"
    path.write_text(yaml.safe_dump(cell))
    return path


# C4 with the default (events) executor, one process per node, is /cell_a of the side-by-side
# graph below (the same cell, samples and player), checked there with the same assertions.
@pytest.mark.parametrize(
    ("case_study", "make_csv", "executor", "compose"),
    [
        ("config/smart_hoist.yaml", _c2_csv, "events", False),
        ("config/anbot_role_change.yaml", _c4_csv, "single", False),
        ("config/smart_hoist.yaml", _c2_csv, "events", True),
    ],
    ids=["C2", "C4-single-threaded-executor", "C2-composed"],
)
def test_live_graph_reproduces_offline_decisions(
    tmp_path: Path, case_study: str, make_csv, executor: str, compose: bool
) -> None:
    """Every tick's Omega and authority from the live processes equals pcrc evaluate's, with
    the default (events) executor and the Python fallback (PCRC_EXECUTOR=single), and with
    the nodes composed (every tracker and the aggregator in one process, the arbiter alone)."""
    csv = tmp_path / "signals.csv"
    make_csv(csv)
    case = load_case_study(ROOT / case_study)
    offline = evaluate_samples(case, read_signals_csv(csv, Pipeline(case).signals))
    assert {r.authority.value for r in offline} == {"HUMAN", "ROBOT"}, "input must exercise both"

    cell, path = load_cell(str(_cell(tmp_path, case_study)))
    env = {**isolated_env(), "PCRC_EXECUTOR": executor}
    player = ("player", node_command(cell, _player(csv, len(case.components)), path.parent))
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env, compose=compose)
    if compose:  # the trackers and the aggregator share a process
        assert [p.nodes for p in sup.procs] == [
            (*(f"tracker_{c}" for c in case.components), "aggregator"),
            ("arbiter",),
        ]
    feed = Supervisor(
        cell.model_copy(update={"nodes": []}),
        path.parent,
        tmp_path / "logs",
        extra=[player],
        env=env,
    )
    with collector(env) as col:
        col.node.get_logger()  # the collector joins before the graph starts
        cv = col.listen(
            JointState, "/live/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
        )
        auth = col.listen(
            DiagnosticArray, "/live/pcrc/authority", qos_profile(topic("pcrc/authority").qos)
        )
        ready = ChainReadiness(col.node, "/live", len(case.components))
        sup.start()
        try:
            assert col.spin_until(ready.ready, 30.0), ready.pending()
            feed.start()
            last_ns = round((offline[-1].t + OFFSET) * 1e9)

            def finished() -> bool:
                sup.poll()
                feed.poll()
                return bool(cv) and from_named_values(cv[-1]).stamp_ns >= last_ns

            assert col.spin_until(finished, timeout=90.0), (
                f"live graph produced {len(cv)} of {len(offline)} ticks; logs in {tmp_path / 'logs'}"
            )
        finally:
            feed.stop()
            sup.stop()

    _assert_live_equals_offline(offline, cv, auth)


def _assert_live_equals_offline(
    offline: list[TickResult], cv: list[JointState], auth: list[DiagnosticArray]
) -> None:
    """Every offline tick's Omega and C live, and the authority messages agree with it."""
    live = {from_named_values(m).stamp_ns: from_named_values(m).as_dict() for m in cv}
    matched = 0
    for r in offline:
        key = round((r.t + OFFSET) * 1e9)
        if key not in live:
            continue
        got = live[key]
        assert got["Omega"] == pytest.approx(r.state.Omega, abs=1e-6), f"Omega at t = {r.t:.1f}"
        assert got["C"] == pytest.approx(r.state.C, abs=1e-9)
        assert (got["Omega"] >= 0) == (r.authority.value == "HUMAN")
        matched += 1
    missing = [r.t for r in offline if round((r.t + OFFSET) * 1e9) not in live]
    assert matched == len(offline), f"{matched} of {len(offline)} ticks matched; missing {missing}"

    # The published authority follows the model once the graph is up (start-up is fail-safe).
    decisions = [from_diagnostic_array(m) for m in auth]
    assert decisions[0].authority == "ROBOT"
    offline_by_ns = {round((r.t + OFFSET) * 1e9): r.authority.value for r in offline}
    tick_msgs = [
        d for d in decisions if d.stamp_ns in offline_by_ns and d.reason.startswith("model")
    ]
    # Authority is latched with depth 1, so a slow listener may miss a message between two
    # ticks; every one it gets must agree, and the runs of HUMAN / ROBOT must be the same.
    assert len(tick_msgs) >= 0.9 * len(offline)
    assert all(d.authority == offline_by_ns[d.stamp_ns] for d in tick_msgs)
    assert _runs([d.authority for d in tick_msgs]) == _runs([r.authority.value for r in offline])


def _runs(seq: list[str]) -> list[str]:
    return [a for k, a in enumerate(seq) if k == 0 or seq[k - 1] != a]


def _c4_csv_late(path: Path) -> None:
    """C4 samples whose excursion comes later than _c4_csv's (11-15 s)."""
    lines = ["t,path_error,bm,bb"]
    for k in range(50 * 20):
        t = k * 0.02
        e = 0.01 + (0.09 if 11.0 < t < 15.0 else 0.0)
        lines.append(f"{t:.2f},{e:.5f},1,1")
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def side_by_side(
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[str, tuple[list[TickResult], list[JointState], list[DiagnosticArray]]]:
    """Two C4 cells in one graph (namespaces /cell_a, /cell_b, a sim clock each) fed different
    streams, run once: per namespace the offline ticks, the live control values and the live
    authority messages (the collector joins before either cell starts)."""
    tmp_path = tmp_path_factory.mktemp("side_by_side")
    case_study = "config/anbot_role_change.yaml"
    with claim_domain() as domain:  # held for the whole run, released before the tests
        return _run_side_by_side(tmp_path, case_study, subprocess_env(domain, dict(os.environ)))


def _run_side_by_side(
    tmp_path: Path, case_study: str, env: dict[str, str]
) -> dict[str, tuple[list[TickResult], list[JointState], list[DiagnosticArray]]]:
    case = load_case_study(ROOT / case_study)
    runs = {}
    for ns, make in (("/cell_a", _c4_csv), ("/cell_b", _c4_csv_late)):
        csv = tmp_path / f"{ns[1:]}.csv"
        make(csv)
        clock = f"{ns}/clock"  # each simulated cell has its own sim time
        cell, path = load_cell(str(_cell(tmp_path, case_study, ns, clock)))
        offline = evaluate_samples(case, read_signals_csv(csv, Pipeline(case).signals))
        player = ("player", node_command(cell, _player(csv, 1, clock), path.parent))
        runs[ns] = (
            offline,
            Supervisor(cell, path.parent, tmp_path / f"logs{ns}", env=env),
            Supervisor(
                cell.model_copy(update={"nodes": []}),
                path.parent,
                tmp_path / f"logs{ns}",
                extra=[player],
                env=env,
            ),
        )
    with collector(env) as col:
        cvs = {
            ns: col.listen(
                JointState, f"{ns}/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
            )
            for ns in runs
        }
        auths = {
            ns: col.listen(
                DiagnosticArray, f"{ns}/pcrc/authority", qos_profile(topic("pcrc/authority").qos)
            )
            for ns in runs
        }
        ready = ChainReadiness(col.node, list(runs), 1)
        for _, sup, _ in runs.values():
            sup.start()
        try:
            assert col.spin_until(ready.ready, 30.0), ready.pending()
            for _, _, feed in runs.values():
                feed.start()
            last = {ns: round((r[0][-1].t + OFFSET) * 1e9) for ns, r in runs.items()}

            def done() -> bool:
                for _, sup, feed in runs.values():
                    sup.poll()
                    feed.poll()
                return all(
                    cvs[ns] and from_named_values(cvs[ns][-1]).stamp_ns >= last[ns] for ns in runs
                )

            assert col.spin_until(done, 90.0)
        finally:
            for _, sup, feed in runs.values():
                feed.stop()
                sup.stop()
    return {ns: (r[0], cvs[ns], auths[ns]) for ns, r in runs.items()}


def test_live_c4_cell_reproduces_offline_decisions(
    side_by_side: dict[str, tuple[list[TickResult], list[JointState], list[DiagnosticArray]]],
) -> None:
    """Every tick's Omega and authority from the live C4 processes (default executor, one
    process per node: /cell_a of the shared graph) equals pcrc evaluate's."""
    offline, cv, auth = side_by_side["/cell_a"]
    assert {r.authority.value for r in offline} == {"HUMAN", "ROBOT"}, "input must exercise both"
    _assert_live_equals_offline(offline, cv, auth)


def test_two_cells_side_by_side_do_not_mix(
    side_by_side: dict[str, tuple[list[TickResult], list[JointState], list[DiagnosticArray]]],
) -> None:
    """Two C4 cells in one graph (namespaces /cell_a, /cell_b) fed different streams each
    reproduce their own offline decisions."""
    offline_a, offline_b = side_by_side["/cell_a"][0], side_by_side["/cell_b"][0]
    assert _runs([r.authority.value for r in offline_a]) != [] and (
        [c.t for c in summarise(offline_a).changes] != [c.t for c in summarise(offline_b).changes]
    ), "the two streams must lead to different decisions"
    for ns, (offline, cv, _) in side_by_side.items():
        live = {from_named_values(m).stamp_ns: from_named_values(m).as_dict()["Omega"] for m in cv}
        pairs = [
            (live[k], r.state.Omega) for r in offline if (k := round((r.t + OFFSET) * 1e9)) in live
        ]
        assert len(pairs) == len(offline), ns
        assert all(abs(a - b) < 1e-6 for a, b in pairs), ns

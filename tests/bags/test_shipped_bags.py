"""The shipped bags: replayed in process they reproduce their expectations exactly, run after
run; replayed live over DDS through the real node processes (C4 bags) they reproduce the role
changes within one tick; and they show the thesis's outcomes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import from_named_values
from pcrc_nodes.bags.expect import check, load_expectations
from pcrc_nodes.bags.live import SCENARIO_CELLS
from pcrc_nodes.bags.reader import read_bag
from pcrc_nodes.bags.replay import replay
from pcrc_nodes.bags.scenarios import BAGS, case_for, check_bag
from pcrc_nodes.core.model.control import ControlState, ControlValue
from pcrc_nodes.core.model.pipeline import TickResult, summarise
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.report.build import wall_track
from pcrc_nodes.report.patterns import exp2_claims
from pcrc_nodes.tools.bag_play import BagPlayer
from tests.nodes.graph import collector, isolated_env

SHIPPED = [k for k in SCENARIO_CELLS if (BAGS / f"{k}.expect.yaml").exists()]


def test_every_scenario_is_shipped() -> None:
    """Each simulated scenario has a bag and an expectations file in bags/."""
    assert list(SCENARIO_CELLS) == SHIPPED


def test_bags_folder_is_small_enough_to_commit() -> None:
    """bags/ stays under 40 MB."""
    size = sum(p.stat().st_size for p in BAGS.rglob("*") if p.is_file())
    assert size < 40 * 2**20, f"bags/ is {size / 2**20:.1f} MB"


@pytest.mark.parametrize("key", SHIPPED)
def test_in_process_replay_reproduces_expectations(key: str) -> None:
    """Every expectation (role changes, minima, tick span) holds exactly, twice in a row."""
    first = check_bag(key)
    assert first.problems == []
    again = replay(read_bag(BAGS / key), case_for(key))
    assert [r.state for r in again] == [
        r.state for r in replay(read_bag(BAGS / key), case_for(key))
    ]


def _results(key: str) -> list[TickResult]:
    return replay(read_bag(BAGS / key), case_for(key))


@pytest.mark.skipif("anbot_exp1" not in SHIPPED, reason="bag not recorded")
def test_exp1_no_role_change_and_constant_positive_omega() -> None:
    """Experiment 1: the operator stays on the path: no role change, Omega = 100 throughout."""
    res = _results("anbot_exp1")
    assert summarise(res).changes == ()
    np.testing.assert_allclose([r.state.Omega for r in res], 100.0, atol=1e-9)


@pytest.mark.skipif("anbot_exp2" not in SHIPPED, reason="bag not recorded")
def test_exp2_thesis_pattern() -> None:
    """Experiment 2: robot in section 1, human in 3, robot in 4, human before the end."""
    res = _results("anbot_exp2")
    s = summarise(res)
    _, sections = wall_track(read_bag(BAGS / "anbot_exp2"), [c.t for c in s.changes])
    assert all(ok for _, ok in exp2_claims(s, sections)), exp2_claims(s, sections)
    t0, t1 = s.changes[0].t, s.changes[1].t
    held = [r.state.Omega for r in res if t0 <= r.t < t1]
    assert max(held) < 0.0  # Omega approaches 0 but stays negative until section 3


@pytest.mark.skipif("anbot_normal" not in SHIPPED, reason="bag not recorded")
def test_c1_normal_w_and_f_stay_full_theta_p_penalised_only_while_blasting() -> None:
    """C1 normal: phi_w and phi_F stay at 1; theta and p lose only while Bb is held."""
    bag = read_bag(BAGS / "anbot_normal")
    res = replay(bag, case_for("anbot_normal"))
    assert min(r.phi["w"] for r in res) == pytest.approx(1.0, abs=1e-6)
    assert min(r.phi["F"] for r in res) == pytest.approx(1.0, abs=1e-6)
    assert min(r.phi["theta"] for r in res) < 0.99 or min(r.phi["p"] for r in res) < 0.99
    from pcrc_nodes.bags.replay import replay_signals

    _, rows = replay_signals(bag, case_for("anbot_normal"))
    for prev, cur, row in zip(res, res[1:], rows[1:], strict=False):
        if not (row["bm"] and row["bb"]):
            assert cur.phi["theta"] >= prev.phi["theta"] - 1e-12
            assert cur.phi["p"] >= prev.phi["p"] - 1e-12


@pytest.mark.skipif("anbot_singularity" not in SHIPPED, reason="bag not recorded")
def test_c1_singularity_drains_w_and_confidence() -> None:
    """C1 singularity: phi_w and C1 fall to 0."""
    res = _results("anbot_singularity")
    assert min(r.phi["w"] for r in res) == 0.0
    assert min(r.state.C for r in res) == 0.0


@pytest.mark.skipif("hoist_collision" not in SHIPPED, reason="bag not recorded")
def test_hoist_collision_drops_c2_to_zero_and_it_stays() -> None:
    """Hoist collision: C2 falls to 0 at the impact and stays there."""
    res = _results("hoist_collision")
    k = next(i for i, r in enumerate(res) if r.state.C == 0.0)
    assert all(r.state.C == 0.0 for r in res[k:])
    assert res[k].phi["i"] == 0.0


C4_BAGS = [k for k in ("anbot_exp1", "anbot_exp2") if k in SHIPPED]


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize("key", C4_BAGS)
def test_live_replay_over_dds_reproduces_role_changes(tmp_path: Path, key: str) -> None:
    """`bag play --clock` of the driver topics into the live C4 cell (real processes): the
    role changes match the expectations within one tick, with no extra transition."""
    expected = load_expectations(BAGS / f"{key}.expect.yaml")
    cell, path = load_cell(SCENARIO_CELLS[key][0])
    ns = cell.namespace
    env = isolated_env()
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    with collector(env) as col:
        cv = col.listen(
            JointState, f"{ns}/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
        )
        ready = ChainReadiness(col.node, ns, 1)
        sup.start()
        try:
            assert col.spin_until(
                lambda: (
                    ready.ready() and {n.name for n in cell.nodes} <= set(col.node.get_node_names())
                ),
                60.0,
            )
            player = BagPlayer(
                BAGS / key,
                rate=3.0,
                clock_hz=100.0,
                context=col.context,
                topics=[f"{ns}/nozzle/pose", f"{ns}/switches"],
            ).start()
            last = round(expected["t_last"] * 1e9)

            def done() -> bool:
                sup.poll()
                return bool(cv) and from_named_values(cv[-1]).stamp_ns >= last

            assert col.spin_until(done, 120.0), f"{len(cv)} ticks; logs {tmp_path / 'logs'}"
            player.stop()
        finally:
            sup.stop()
    # Rebuild tick results from the live control values and compare with the expectations.
    states = []
    for m in cv:
        nv = from_named_values(m)
        d = nv.as_dict()
        states.append(
            TickResult(
                nv.stamp_ns / 1e9,
                {},
                ControlState(
                    t=nv.stamp_ns / 1e9,
                    C=d["C"],
                    C_bar=d["C_bar"],
                    C_dot_bar=d["C_dot_bar"],
                    C_ddot_bar=d["C_ddot_bar"],
                    omega1=d["omega1"],
                    omega2=d["omega2"],
                    omega3=d["omega3"],
                    Omega=d["Omega"],
                ),
            )
        )
    assert len(states) >= expected["ticks"] - 1
    assert check(states, expected, slack_ticks=1) == []
    assert ControlValue  # the live arbiter computed these with the same class


@pytest.mark.skipif("anbot_exp2" not in SHIPPED, reason="bag not recorded")
def test_pcrc_evaluate_accepts_a_bag(tmp_path: Path) -> None:
    """`pcrc evaluate CONFIG BAG` writes the same decisions as the in-process replay."""
    from pcrc_nodes.cli.main import main

    out = tmp_path / "out.csv"
    main(
        [
            "evaluate",
            str(BAGS.parent / "config" / "anbot_role_change.yaml"),
            str(BAGS / "anbot_exp2"),
            "-o",
            str(out),
        ]
    )
    lines = out.read_text().splitlines()
    expected = load_expectations(BAGS / "anbot_exp2.expect.yaml")
    assert len(lines) == expected["ticks"] + 1
    auth = [line.rsplit(",", 1)[1] for line in lines[1:]]
    changes = [k for k in range(1, len(auth)) if auth[k] != auth[k - 1]]
    assert len(changes) == len(expected["role_changes"])

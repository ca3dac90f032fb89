"""ANBOT simulator: driver streams, geometry, and the thesis's outcomes through the model."""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult, summarise
from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES
from pcrc_nodes.core.sim import anbot
from pcrc_nodes.core.sim.common import Scenario
from tests.core.sim.cache import anbot_scenario

CONFIG = Path(__file__).resolve().parents[3] / "config"
C1 = CONFIG / "anbot_grit_blasting.yaml"
C4 = CONFIG / "anbot_role_change.yaml"


def scenario(name: str, seed: int = 0) -> Scenario:
    """Each scenario is simulated once per test session."""
    return anbot_scenario(name, seed)


@cache
def signals(name: str, seed: int = 0) -> tuple[np.ndarray, list[Mapping[str, float]]]:
    """Model signals of a scenario on the 10 Hz grid."""
    return anbot.anbot_signals(scenario(name, seed))


@cache
def run(name: str, config: Path, seed: int = 0) -> list[TickResult]:
    """A scenario's signals through a case study's pipeline."""
    times, rows = signals(name, seed)
    pipe = Pipeline(load_case_study(config))
    return [pipe.step(float(t), r) for t, r in zip(times, rows, strict=True)]


def column(name: str, key: str, seed: int = 0) -> np.ndarray:
    """One signal of a scenario as an array."""
    return np.array([r[key] for r in signals(name, seed)[1]])


@pytest.mark.parametrize("name", anbot.SCENARIOS)
def test_streams_have_driver_rates_and_shapes(name: str) -> None:
    """joint_states 125 Hz (6 joints), nozzle_pose 50 Hz, wrench 100 Hz, switches 20 Hz."""
    sc = scenario(name)
    tr = sc.tracks
    assert set(tr) == {"joint_states", "nozzle_pose", "handlebar_wrench", "switches"}
    assert tr["joint_states"].rate == pytest.approx(125.0)
    assert tr["nozzle_pose"].rate == pytest.approx(50.0)
    assert tr["handlebar_wrench"].rate == pytest.approx(100.0)
    assert tr["switches"].rate == pytest.approx(20.0)
    assert tr["joint_states"].values["position"].shape[1] == 6
    assert tr["joint_states"].values["velocity"].shape[1] == 6
    assert tr["nozzle_pose"].values["orientation"].shape[1] == 4
    assert sc.metadata["joint_names"] == JOINT_NAMES
    assert set(np.unique(tr["switches"].values["bm"])) <= {0, 1, 2}
    assert 60.0 <= sc.duration <= 120.0


@pytest.mark.parametrize("name", anbot.SCENARIOS)
def test_nozzle_pose_is_the_kinematics_of_the_joint_states(name: str) -> None:
    """The published nozzle pose is FK of the joint state at the same stamp."""
    sc = scenario(name)
    js, pose = sc.tracks["joint_states"], sc.tracks["nozzle_pose"]
    arm = anbot.arm()
    for k in range(0, len(pose), 250):
        j = int(np.argmin(np.abs(js.times - pose.times[k])))
        if abs(js.times[j] - pose.times[k]) < 1e-9:
            T = arm.fk(js.values["position"][j])
            np.testing.assert_allclose(pose.values["position"][k], T[:3, 3], atol=1e-9)
            R = matrix_from_quat_xyzw(pose.values["orientation"][k])
            np.testing.assert_allclose(R, T[:3, :3], atol=1e-9)


@pytest.mark.slow  # every scenario simulated twice
def test_scenarios_are_deterministic_in_the_seed() -> None:
    """Same seed, same streams; another seed, another operator."""
    a, b, c = scenario("exp1"), anbot.simulate("exp1", 0), scenario("exp1", 1)
    for name, tr in a.tracks.items():
        for field, v in tr.values.items():
            np.testing.assert_array_equal(v, b.tracks[name].values[field])
    assert not np.array_equal(
        a.tracks["nozzle_pose"].values["position"][:100],
        c.tracks["nozzle_pose"].values["position"][:100],
    )


def test_unknown_scenario_is_rejected() -> None:
    """A scenario name the cell does not have is a clear error."""
    with pytest.raises(ValueError, match="unknown ANBOT scenario"):
        anbot.simulate("lunch")


def test_normal_blasting_stays_in_the_expected_ranges() -> None:
    """normal: w 0.15..0.25 (mostly), |F| < 50 N, angle mostly 40..80 with a few near 90."""
    bm = column("normal", "bm") > 0
    blasting = bm & (column("normal", "bb") > 0)
    w = column("normal", "manipulability")[bm]
    assert w.min() >= 0.15
    assert np.mean(w <= 0.25) >= 0.85
    assert column("normal", "force").max() < 50.0
    theta = column("normal", "blasting_angle")[blasting]
    assert np.mean((theta >= 40) & (theta <= 80)) >= 0.8
    assert np.any(theta > 85)


def test_nozzle_stand_off() -> None:
    """The nozzle is 0.4..1 m off the wall along its axis while blasting."""
    sc = scenario("normal")
    pose = sc.tracks["nozzle_pose"]
    pts, _ = anbot.wall_track(sc, pose.times)
    along = np.linalg.norm(anbot.WALL.to_world(pts) - pose.values["position"], axis=1)
    assert np.percentile(along, 5) >= 0.4
    assert along.max() <= 1.0


def test_c1_normal_penalises_theta_and_p_during_blasting_only() -> None:
    """C1 normal: phi_w and phi_F stay 1; theta and p are penalised, only while Bm Bb hold."""
    res = run("normal", C1)
    rows = signals("normal")[1]
    assert min(r.phi["w"] for r in res) == 1.0
    assert min(r.phi["F"] for r in res) == 1.0
    assert min(r.phi["theta"] for r in res) < 0.99
    assert min(r.phi["p"] for r in res) < 0.99
    for prev, cur, row in zip(res, res[1:], rows[1:], strict=False):
        if not (row["bm"] and row["bb"]):
            assert cur.phi["theta"] == prev.phi["theta"]
            assert cur.phi["p"] == prev.phi["p"]


def test_singularity_empties_phi_w_and_c1() -> None:
    """singularity: w falls to about 0.05 and phi_w and C1 fall to 0."""
    w = column("singularity", "manipulability")[column("singularity", "bm") > 0]
    assert 0.03 <= w.min() <= 0.06
    res = run("singularity", C1)
    assert min(r.phi["w"] for r in res) == 0.0
    assert min(r.state.C for r in res) == 0.0


def test_exp1_stays_on_the_path_and_keeps_omega_constant() -> None:
    """exp1: within 0.03 m of the expected loop (mostly), no role change, Omega = 100."""
    on = (column("exp1", "bm") > 0) & (column("exp1", "bb") > 0)
    err = column("exp1", "path_error")[on]
    assert np.mean(err <= 0.03) >= 0.9
    assert err.max() < 0.05
    res = run("exp1", C4)
    s = summarise(res)
    assert s.changes == ()
    assert s.initial_authority is Authority.HUMAN
    omega = np.array([r.state.Omega for r in res])
    np.testing.assert_allclose(omega, 100.0, atol=1e-9)


def test_exp2_path_is_3_88_m_long() -> None:
    """The deviating path of experiment 2 is 3.88 m long (thesis ch. 5.3.2)."""
    assert anbot.exp2_path().length == pytest.approx(3.88, abs=1e-3)
    assert anbot.EXPECTED_LOOP.length < anbot.exp2_path().length


def _pattern(seed: int) -> list[tuple[Authority, int]]:
    sc = scenario("exp2", seed)
    s = summarise(run("exp2", C4, seed))
    pts, _ = anbot.wall_track(sc, np.array([c.t for c in s.changes]))
    return [(c.to, anbot.EXPECTED_LOOP.section(p)) for c, p in zip(s.changes, pts, strict=True)]


def test_exp2_role_changes_follow_the_thesis() -> None:
    """exp2: robot takes control in section 1, returns it in 3, takes it in 4, returns it
    just before the end."""
    assert _pattern(0) == [
        (Authority.ROBOT, 1),
        (Authority.HUMAN, 3),
        (Authority.ROBOT, 4),
        (Authority.HUMAN, 4),
    ]
    s = summarise(run("exp2", C4))
    end_of_blasting = max(t for t, r in zip(*signals("exp2"), strict=True) if r["bb"])
    assert end_of_blasting - 8.0 < s.changes[-1].t < end_of_blasting


def test_exp2_omega_stays_negative_while_the_robot_holds_control_in_section_1() -> None:
    """Between the first take-over and the return in section 3 Omega never reaches 0."""
    res = run("exp2", C4)
    s = summarise(res)
    t0, t1 = s.changes[0].t, s.changes[1].t
    assert max(r.state.Omega for r in res if t0 <= r.t < t1) < 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_exp2_pattern_holds_for_other_operators(seed: int) -> None:
    """The role-change pattern is a property of the path, not of one noise draw."""
    assert _pattern(seed) == [
        (Authority.ROBOT, 1),
        (Authority.HUMAN, 3),
        (Authority.ROBOT, 4),
        (Authority.HUMAN, 4),
    ]


@pytest.mark.parametrize("name", anbot.SCENARIOS)
def test_streams_are_finite_and_quaternions_unit(name: str) -> None:
    """Every value is finite (a driver never publishes NaN) and orientations are unit."""
    sc = scenario(name)
    for tr in sc.tracks.values():
        for v in tr.values.values():
            assert np.all(np.isfinite(v))
    q = sc.tracks["nozzle_pose"].values["orientation"]
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)
